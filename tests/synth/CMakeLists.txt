attslam_add_test(test_synth SOURCES synth_test.cc realistic_test.cc LIBS attslam::runtime)
attslam_add_test(test_synth_realism SOURCES realism_test.cc LIBS attslam::runtime LABEL data)
