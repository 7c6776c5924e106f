# Pipeline tests: the SPSC queue, the snapshot mailbox and stage threads, each with a two-thread stress test
# (run them under the tsan preset too).
attslam_add_test(test_pipeline_spsc_queue SOURCES spsc_queue_test.cc LIBS attslam::pipeline LABEL unit STRESS)
attslam_add_test(test_pipeline_snapshot_mailbox SOURCES snapshot_mailbox_test.cc LIBS attslam::pipeline
                 LABEL unit STRESS)
attslam_add_test(test_pipeline_stage_thread SOURCES stage_thread_test.cc LIBS attslam::pipeline LABEL unit STRESS)
attslam_add_test(test_pipeline_stage_links SOURCES stage_links_test.cc LIBS attslam::pipeline LABEL unit STRESS)
attslam_add_test(test_pipeline_latest_value SOURCES latest_value_test.cc LIBS attslam::pipeline LABEL unit STRESS)
