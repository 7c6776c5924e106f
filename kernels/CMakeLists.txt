# attslam::kernels — hot compute with no knowledge of the SLAM map, no OpenCV and nothing from runtime/.
# Each SIMD family: a scalar reference plus one file per ISA, compiled with that ISA's flags only
# (attslam_isa_sources) and picked at run time (kernels/common/isa.h). Each folder adds its own sources.
add_library(attslam_kernels)
add_library(attslam::kernels ALIAS attslam_kernels)
set_target_properties(attslam_kernels PROPERTIES EXPORT_NAME kernels OUTPUT_NAME attslam_kernels)
target_include_directories(attslam_kernels PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/attslam>)
target_link_libraries(attslam_kernels PUBLIC Eigen3::Eigen PRIVATE attslam_warnings)
target_compile_features(attslam_kernels PUBLIC cxx_std_20)

add_subdirectory(common)
add_subdirectory(orb)
foreach(dir ba cnn)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
