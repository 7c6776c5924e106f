# tests for runtime/io. test_io_euroc and test_io_kitti read ../shared/data (label "data"); their
# self-contained cases build fixtures under a temporary folder.
attslam_add_test(test_io_euroc
  SOURCES euroc_test.cc euroc_writer_test.cc image_test.cc sequence_test.cc
  LIBS attslam::runtime LABELS "unit;data")
attslam_add_test(test_io_tum SOURCES tum_test.cc text_file_test.cc LIBS attslam::runtime LABELS "unit")
attslam_add_test(test_io_kitti SOURCES kitti_test.cc LIBS attslam::runtime LABELS "unit;data")
attslam_add_test(test_io_settings SOURCES settings_test.cc LIBS attslam::runtime LABELS "unit")
foreach(t test_io_euroc test_io_settings)
  target_compile_definitions(${t} PRIVATE ATTSLAM_IO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
endforeach()
