# Geometry tests: triangulation helpers and the two-view initialisation on synthetic scenes with known poses.
attslam_add_test(test_geometry_triangulation SOURCES triangulation_test.cc LIBS attslam::runtime LABEL unit)
attslam_add_test(test_geometry_two_view SOURCES two_view_test.cc LIBS attslam::runtime LABEL unit)
