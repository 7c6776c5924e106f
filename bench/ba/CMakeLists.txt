# BA benchmarks. ba_benchmark (Google Benchmark): the local-BA-size problem, one thread, with the Ceres DENSE_SCHUR
# ratio beside it when Ceres is found. bal_vs_ceres: a BAL problem solved by both in the same run (Ceres
# SPARSE_SCHUR), printing both costs and the time ratio. Ceres is a bench-only dependency (Debian libceres-dev;
# toolchains/install-deps.sh --bench).
get_property(attslam_have_ba GLOBAL PROPERTY ATTSLAM_HAVE_KERNELS_BA)
if(NOT attslam_have_ba)
  return()
endif()
find_package(Ceres QUIET)

attslam_add_benchmark(ba_benchmark ba_benchmark.cc)
if(Ceres_FOUND)
  target_sources(ba_benchmark PRIVATE ceres_reference.cc)
  target_compile_definitions(ba_benchmark PRIVATE ATTSLAM_BENCH_HAVE_CERES=1)
  target_link_libraries(ba_benchmark PRIVATE Ceres::ceres)

  add_executable(bal_vs_ceres bal_vs_ceres.cc ceres_reference.cc)
  target_link_libraries(bal_vs_ceres PRIVATE attslam::kernels Ceres::ceres nlohmann_json::nlohmann_json CLI11::CLI11
    attslam_warnings)
else()
  message(STATUS "Ceres not found: bal_vs_ceres is not built and ba_benchmark has no Ceres ratio "
                 "(toolchains/install-deps.sh --bench)")
endif()
