# ORB: the extractor (pyramid, FAST, quadtree, orientation, rBRIEF) and Hamming matching kernels. Every hot loop has
# a scalar reference (*_scalar.cc) and one file per ISA compiled with that ISA's flags only.
target_sources(attslam_kernels PRIVATE
  hamming_scalar.cc
  orb_distribute.cc
  orb_extractor.cc
  orb_kernels.cc
  orb_kernels_scalar.cc
  orb_level.cc
)
if(ATTSLAM_ARCH_X86)
  attslam_isa_sources(attslam_kernels avx2 hamming_avx2.cc orb_kernels_avx2.cc)
elseif(ATTSLAM_ARCH_ARM64)
  attslam_isa_sources(attslam_kernels neon hamming_neon.cc orb_kernels_neon.cc)
endif()
