# kernels/ba: Schur-complement sparse weighted bundle adjustment (LM), pose-only optimisation, covariance, BAL.
# Needs TBB (parallel Schur complement) and CHOLMOD (large reduced systems). Where either is missing for the target
# (the aarch64 cross build has neither for arm64) the folder is skipped, and so are its tests, bench and CLI
# command: they check the global property ATTSLAM_HAVE_KERNELS_BA.
find_package(CHOLMOD QUIET)
if(CHOLMOD_FOUND AND NOT TBB_FOUND)
  find_package(TBB QUIET)
endif()
if(TBB_FOUND AND CMAKE_CROSSCOMPILING)
  # A cross build may see the host's TBBConfig.cmake (package search is not confined to the sysroot):
  # accept TBB only when its library exists in the sysroot.
  find_library(ATTSLAM_TBB_TARGET_LIBRARY NAMES tbb)
  if(NOT ATTSLAM_TBB_TARGET_LIBRARY)
    set(TBB_FOUND FALSE)
  endif()
endif()
if(NOT TBB_FOUND OR NOT CHOLMOD_FOUND)
  set(attslam_ba_missing "")
  if(NOT CHOLMOD_FOUND)
    list(APPEND attslam_ba_missing CHOLMOD)
  endif()
  if(CHOLMOD_FOUND AND NOT TBB_FOUND)  # TBB is only looked for once CHOLMOD is there
    list(APPEND attslam_ba_missing TBB)
  endif()
  message(STATUS "kernels/ba skipped (with its tests, bench and CLI command): ${attslam_ba_missing} not found for "
                 "${CMAKE_SYSTEM_PROCESSOR}")
  set_property(GLOBAL PROPERTY ATTSLAM_HAVE_KERNELS_BA OFF)
  return()
endif()
set_property(GLOBAL PROPERTY ATTSLAM_HAVE_KERNELS_BA ON)

target_sources(attslam_kernels PRIVATE
  bal_reader.cc
  bundle_adjuster.cc
  pose_optimizer.cc
  problem.cc
  solver_options.cc
  synthetic_problem.cc
  internal/block_problem.cc
  internal/block_problem_evaluate.cc
  internal/cholmod_factor.cc
  internal/linearize_kernel_scalar.cc
  internal/lm_loop.cc
  internal/reduced_system.cc
  internal/schur_kernel_scalar.cc
  internal/structure.cc)
if(ATTSLAM_ARCH_X86)
  attslam_isa_sources(attslam_kernels avx2 internal/schur_kernel_avx2.cc internal/linearize_kernel_avx2.cc)
endif()
# Neither TBB nor CHOLMOD appears in a public header of kernels/ba.
target_link_libraries(attslam_kernels PRIVATE TBB::tbb CHOLMOD::CHOLMOD)
