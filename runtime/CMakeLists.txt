# runtime/: the SLAM system, one static library per layer (cmake/AttslamLayers.cmake). Declared bottom-up: a layer
# may use only layers declared above it, which tests/layers/check_layers.cmake checks against every #include.
#
# Each layer's LAYERS line in its folder's CMakeLists.txt is its list of edges; README.md's Layout section draws the
# whole graph.
#
# attslam::runtime is all of them but apps (the command line), for tests and for other CMake projects.
include(AttslamLayers)
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(pipeline)
add_subdirectory(io)
add_subdirectory(geometry)
add_subdirectory(saliency)
add_subdirectory(eval)
add_subdirectory(synth)
add_subdirectory(frontend)
add_subdirectory(map)
add_subdirectory(matching)
add_subdirectory(tracking)
add_subdirectory(mapping)
add_subdirectory(slam)
add_subdirectory(report)

attslam_layer_targets(ATTSLAM_RUNTIME_LAYERS)
set(ATTSLAM_RUNTIME_LAYERS ${ATTSLAM_RUNTIME_LAYERS} PARENT_SCOPE)  # for the install rules
add_library(attslam_runtime INTERFACE)
add_library(attslam::runtime ALIAS attslam_runtime)
set_target_properties(attslam_runtime PROPERTIES EXPORT_NAME runtime)
target_link_libraries(attslam_runtime INTERFACE ${ATTSLAM_RUNTIME_LAYERS})

add_subdirectory(apps)
attslam_write_layer_graph()
