# GoogleTest from the system package, or built from Debian's /usr/src/googletest for cross builds (the
# aarch64 build has no arm64 libgtest to link against, but the sources build for any target).
if(ATTSLAM_GTEST_FROM_SOURCE)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/_googletest EXCLUDE_FROM_ALL SYSTEM)
  # googletest's own CMake defines the GTest:: aliases.
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

# attslam_add_test(<name> SOURCES <files...> LIBS <targets...> [LABEL unit|data|integration] [STRESS])
# One executable per test file group; each TEST() becomes its own CTest case. One label per test (GoogleTest's
# discovery flattens list-valued properties); a folder adds its own with set_property(DIRECTORY PROPERTY LABELS).
# STRESS adds the label "stress" to every case of the executable: tests that touch threads, timing or allocation
# counts, whose flakiness check is `ctest --preset release -L stress --repeat until-fail:50`. It is set after
# discovery by a test include file of our own, because a list passed through gtest_discover_tests is split.
# Tests find the real data through ATTSLAM_SHARED_DATA (environment overrides the configured path) and skip, or fail under CI=true, without it.
function(attslam_add_test name)
  cmake_parse_arguments(ARG "STRESS" "LABEL" "SOURCES;LIBS;LABELS" ${ARGN})
  # LABELS "unit;data" is accepted too: the most specific of its entries becomes the label.
  foreach(candidate integration data unit)
    if(NOT ARG_LABEL AND candidate IN_LIST ARG_LABELS)
      set(ARG_LABEL ${candidate})
    endif()
  endforeach()
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  if(NOT ARG_LABEL MATCHES "^(unit|data|integration)$")
    message(FATAL_ERROR "attslam_add_test(${name}): LABEL must be unit, data or integration, got '${ARG_LABEL}'")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} attslam_test_support GTest::gtest_main attslam_warnings)
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS ${ARG_LABEL} ENVIRONMENT "ATTSLAM_SHARED_DATA_DEFAULT=${ATTSLAM_SHARED_DATA}")
  if(ARG_STRESS)
    # Runs after GoogleTest's own include file (added above), which defines ${name}_TESTS.
    set(include_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_stress_label.cmake)
    file(WRITE ${include_file} "foreach(case IN LISTS ${name}_TESTS)\n"
      "  set_tests_properties(\"\${case}\" PROPERTIES LABELS \"${ARG_LABEL};stress\")\nendforeach()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${include_file})
  endif()
endfunction()
