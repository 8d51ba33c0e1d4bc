# Every matcher family is one .cc (plus optional header) in this folder; the
# sources are collected so adding a matcher touches only its own files and
# one line in builtin.cc. Pieces several matchers share (sub-pixel fits,
# pixel dissimilarities, winner-take-all) are headers in blocks/. Tests are
# the *_test.cc files.
file(GLOB MATCHER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/blocks/*.cc)
file(GLOB MATCHER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/blocks/*_test.cc)
list(REMOVE_ITEM MATCHER_SOURCES ${MATCHER_TESTS})

set(MATCHER_DEPS thirdeye_core ${OpenCV_LIBS} PkgConfig::MAXFLOW)
thirdeye_add_library(matchers SOURCES ${MATCHER_SOURCES} DEPS ${MATCHER_DEPS}
                      PRIVATE_DEPS thirdeye_native)

if(MATCHER_TESTS)
  thirdeye_add_test(matchers_test SOURCES ${MATCHER_TESTS} DEPS thirdeye_matchers thirdeye_io thirdeye_eval)
endif()
