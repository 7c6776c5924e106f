target_sources(attslam_kernels PRIVATE status.cc isa.cc)
