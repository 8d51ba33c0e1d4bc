# Experiments: configs, job plans, the isolated job runner and the report.
set(THIRDEYE_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/experiments/version_info.h)
add_custom_target(thirdeye_version_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${THIRDEYE_VERSION_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/WriteVersionInfo.cmake
  BYPRODUCTS ${THIRDEYE_VERSION_HEADER}
  COMMENT "thirdeye commit for result metadata")

set(EXPERIMENT_DEPS thirdeye_core thirdeye_io thirdeye_eval thirdeye_matchers
    nlohmann_json::nlohmann_json)
if(TARGET thirdeye_renderer)
  list(APPEND EXPERIMENT_DEPS thirdeye_renderer)
endif()
thirdeye_add_library(experiments
  SOURCES config.cc plan.cc job.cc runner.cc report.cc report_parts.cc report_gather.cc
    report_statistics.cc report_tables.cc report_files.cc report_plots.cc report_html.cc
    report_validation.cc report_disagreement.cc cost_model.cc calibration.cc
  DEPS ${EXPERIMENT_DEPS})
add_dependencies(thirdeye_experiments thirdeye_version_info)
target_include_directories(thirdeye_experiments PRIVATE ${CMAKE_BINARY_DIR}/generated)
if(TARGET thirdeye_renderer)
  target_compile_definitions(thirdeye_experiments PRIVATE THIRDEYE_HAVE_RENDERER=1)
endif()
# The report's plotting script sits where it is looked up at run time,
# relative to the executable: share/thirdeye/ beside bin/ in the build tree
# and in an install (experiments/report_parts.h, FindPlotScript).
configure_file(${CMAKE_SOURCE_DIR}/scripts/plot_report.py
               ${CMAKE_BINARY_DIR}/share/thirdeye/plot_report.py COPYONLY)
install(FILES ${CMAKE_SOURCE_DIR}/scripts/plot_report.py DESTINATION share/thirdeye)

thirdeye_add_test(experiments_test
  SOURCES config_test.cc plan_test.cc report_test.cc report_pieces_test.cc report_validation_test.cc
    cost_model_test.cc
  DEPS thirdeye_experiments)
if(TARGET experiments_test)
  target_compile_definitions(experiments_test PRIVATE THIRDEYE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
