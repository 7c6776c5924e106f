# SalNavNet CNN kernels: the fp32 reference graph, the int8 graph and its kernels. Every int8 kernel (convs in
# qu8_conv_*.cc, pool / upsample / lambda / EMA in qu8_ops_*.cc) has a scalar reference (qu8_conv_scalar.cc) and one
# file per ISA variant compiled with that variant's flags only; the variant is picked at run time from CpuFeatures
# (VNNI over AVX2, dotprod over NEON).
target_sources(attslam_kernels PRIVATE
  cnn_f32.cc
  model_file.cc
  qu8_conv_scalar.cc
  safetensors.cc
  salnavnet.cc
  salnavnet_q8.cc
)
set(_cnn_ops_sources qu8_conv_scalar.cc)
if(ATTSLAM_ARCH_X86)
  attslam_isa_sources(attslam_kernels avx2 qu8_conv_avx2.cc qu8_ops_avx2.cc)
  attslam_isa_sources(attslam_kernels avxvnni qu8_conv_avxvnni.cc qu8_ops_avxvnni.cc)
  attslam_isa_sources(attslam_kernels avx512vnni qu8_conv_avx512vnni.cc qu8_ops_avx512vnni.cc)
  list(APPEND _cnn_ops_sources qu8_ops_avx2.cc qu8_ops_avxvnni.cc qu8_ops_avx512vnni.cc)
elseif(ATTSLAM_ARCH_ARM64)
  attslam_isa_sources(attslam_kernels neon qu8_conv_neon.cc qu8_ops_neon.cc)
  attslam_isa_sources(attslam_kernels neon_dotprod qu8_conv_neondot.cc qu8_ops_neondot.cc)
  list(APPEND _cnn_ops_sources qu8_ops_neon.cc qu8_ops_neondot.cc)
endif()
# The EMA and lambda float math must be the same IEEE operation sequence on every path: no multiply-add
# contraction in any file holding one of them (GCC contracts by default in C++ even with -std=c++20, and the
# AVX2 flags include -mfma; aarch64 has FMA in the baseline).
set_property(SOURCE ${_cnn_ops_sources} TARGET_DIRECTORY attslam_kernels APPEND PROPERTY COMPILE_OPTIONS
  -ffp-contract=off)
# safetensors headers are JSON, read and written with nlohmann_json (header-only, arch-independent under
# /usr/include, so the aarch64 cross build finds it too). BUILD_INTERFACE: it is an implementation detail of
# safetensors.cc, so the installed package does not ask consumers for it.
target_link_libraries(attslam_kernels PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
