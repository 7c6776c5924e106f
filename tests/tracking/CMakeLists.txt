# Tracking tests: the keyframe decision, clause by clause.
attslam_add_test(test_tracking_keyframe_decision SOURCES keyframe_decision_test.cc LIBS attslam::runtime LABEL unit)
