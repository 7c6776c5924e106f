# The layer test (check_layers.cmake) on the real tree, and on a fixture with one upward include, which it must
# reject: a checker that passes everything would otherwise go unnoticed.
add_test(NAME layers.graph_is_respected
  COMMAND ${CMAKE_COMMAND} -DGRAPH=${PROJECT_BINARY_DIR}/attslam_layers.cmake -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
add_test(NAME layers.upward_include_is_rejected
  COMMAND ${CMAKE_COMMAND} -DGRAPH=${CMAKE_CURRENT_SOURCE_DIR}/fixture/attslam_layers.cmake
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/fixture -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(layers.graph_is_respected PROPERTIES LABELS unit)
# The fixture's three planted violations, each named with its file and line.
set_tests_properties(layers.upward_include_is_rejected PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "3 violation\\(s\\).*runtime/map/bad.h:4: `#include \"runtime/tracking/tracker.h\"`: its layer does not link layer 'tracking'.*runtime/stray/.*: not a declared layer.*kernels/k.h:2: .*kernels/ may not include runtime/")
