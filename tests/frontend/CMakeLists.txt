# Frontend tests: the OpenCV adapters of kernels/orb, and extraction quality against cv::ORB on real images.
attslam_add_test(test_frontend_orb SOURCES orb_adapter_test.cc LIBS attslam::runtime LABEL unit)
attslam_add_test(test_frontend_orb_quality SOURCES orb_quality_test.cc LIBS attslam::runtime LABEL data)
attslam_add_test(test_frontend_frame_features SOURCES frame_features_test.cc LIBS attslam::runtime LABEL unit)
