# attslam::runtime — the SLAM system. Each folder adds its sources to this one library; the stages depend on
# core/ and kernels/, not on each other.
add_library(attslam_runtime)
add_library(attslam::runtime ALIAS attslam_runtime)
set_target_properties(attslam_runtime PROPERTIES EXPORT_NAME runtime OUTPUT_NAME attslam_runtime)
target_include_directories(attslam_runtime PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/attslam>)
target_link_libraries(attslam_runtime
  PUBLIC attslam::kernels Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json yaml-cpp attslam_warnings)
target_include_directories(attslam_runtime SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_features(attslam_runtime PUBLIC cxx_std_20)

add_subdirectory(core)
add_subdirectory(pipeline)
add_subdirectory(geometry)
add_subdirectory(io)
add_subdirectory(eval)
add_subdirectory(saliency)
add_subdirectory(synth)
add_subdirectory(frontend)
add_subdirectory(matching)
add_subdirectory(map)
add_subdirectory(tracking)
add_subdirectory(mapping)
add_subdirectory(slam)
add_subdirectory(apps)
