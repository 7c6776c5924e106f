# SalNavNet CNN kernels: the fp32 reference graph, the int8 graph and its kernels. Every int8 conv has a scalar
# reference (qu8_conv_scalar.cc) and one file per ISA variant compiled with that variant's flags only; the variant
# is picked at run time from CpuFeatures (VNNI over AVX2, dotprod over NEON).
target_sources(attslam_kernels PRIVATE
  cnn_f32.cc
  model_file.cc
  qu8_conv_scalar.cc
  safetensors.cc
  salnavnet.cc
  salnavnet_q8.cc
)
if(ATTSLAM_ARCH_X86)
  attslam_isa_sources(attslam_kernels avx2 qu8_conv_avx2.cc)
  attslam_isa_sources(attslam_kernels avxvnni qu8_conv_avxvnni.cc)
  attslam_isa_sources(attslam_kernels avx512vnni qu8_conv_avx512vnni.cc)
elseif(ATTSLAM_ARCH_ARM64)
  attslam_isa_sources(attslam_kernels neon qu8_conv_neon.cc)
  attslam_isa_sources(attslam_kernels neon_dotprod qu8_conv_neondot.cc)
endif()
