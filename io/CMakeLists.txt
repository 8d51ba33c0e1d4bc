# Every use of OpenImageIO is in this plugin, loaded on first need
# (oiio_module.h): linking it would cost every process ~260 shared libraries.
add_library(thirdeye_oiio MODULE oiio_module.cc)
target_include_directories(thirdeye_oiio PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(thirdeye_oiio PRIVATE OpenImageIO::OpenImageIO opencv_core thirdeye_warnings)
set_target_properties(thirdeye_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

thirdeye_add_library(io
  SOURCES image_io.cc middlebury.cc native_codecs.cc oiio_loader.cc rig_io.cc synthetic.cc
          param_config.cc triplet.cc visualize.cc yaml_config.cc
  DEPS thirdeye_core yaml-cpp
  PRIVATE_DEPS PNG::PNG ${CMAKE_DL_LIBS})
add_dependencies(thirdeye_io thirdeye_oiio)
install(TARGETS thirdeye_oiio LIBRARY DESTINATION lib)

thirdeye_add_test(io_test
  SOURCES image_io_test.cc param_config_test.cc rig_io_test.cc yaml_config_test.cc triplet_test.cc
          middlebury_test.cc synthetic_test.cc
  DEPS thirdeye_io)
