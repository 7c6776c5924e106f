# Install rules and the exported package, so another CMake project can
#   find_package(attslam REQUIRED)
#   target_link_libraries(app PRIVATE attslam::runtime)   # every layer; or one layer (attslam::tracking, ...) or
#                                                         # attslam::kernels alone
include(CMakePackageConfigHelpers)

set(ATTSLAM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/attslam)
set(attslam_export_targets attslam_kernels)
if(NOT ATTSLAM_KERNELS_ONLY)
  list(APPEND attslam_export_targets ${ATTSLAM_RUNTIME_LAYERS} attslam_runtime)
endif()
install(TARGETS ${attslam_export_targets} attslam_warnings EXPORT attslamTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Public headers keep their source paths (#include "kernels/orb/hamming.h", "runtime/core/lie.h").
foreach(dir kernels runtime)
  if(dir STREQUAL "runtime" AND ATTSLAM_KERNELS_ONLY)
    continue()
  endif()
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/attslam/${dir}
    FILES_MATCHING PATTERN "*.h" PATTERN "apps" EXCLUDE PATTERN "internal" EXCLUDE)
endforeach()
install(EXPORT attslamTargets NAMESPACE attslam:: DESTINATION ${ATTSLAM_INSTALL_CMAKEDIR})

get_property(ATTSLAM_HAVE_KERNELS_BA GLOBAL PROPERTY ATTSLAM_HAVE_KERNELS_BA)
if(ATTSLAM_HAVE_KERNELS_BA)
  install(FILES ${PROJECT_SOURCE_DIR}/cmake/FindCHOLMOD.cmake DESTINATION ${ATTSLAM_INSTALL_CMAKEDIR})
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/attslamConfig.cmake.in
  ${PROJECT_BINARY_DIR}/attslamConfig.cmake INSTALL_DESTINATION ${ATTSLAM_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/attslamConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/attslamConfig.cmake ${PROJECT_BINARY_DIR}/attslamConfigVersion.cmake
  DESTINATION ${ATTSLAM_INSTALL_CMAKEDIR})
