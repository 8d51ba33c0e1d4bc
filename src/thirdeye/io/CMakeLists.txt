thirdeye_add_library(io
  SOURCES image_io.cc middlebury.cc rig_io.cc synthetic.cc triplet.cc visualize.cc yaml_config.cc
  DEPS thirdeye_core yaml-cpp OpenImageIO::OpenImageIO)

thirdeye_add_test(io_test
  SOURCES image_io_test.cc rig_io_test.cc yaml_config_test.cc triplet_test.cc middlebury_test.cc
          synthetic_test.cc
  DEPS thirdeye_io)
