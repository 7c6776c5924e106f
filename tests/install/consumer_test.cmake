# Installs the build tree into a scratch prefix, then configures, builds and runs tests/install/consumer against
# it with find_package(attslam): the exported targets, their dependencies and the installed headers must suffice.
#
#   cmake -DBUILD_DIR=<build tree> -DWORK_DIR=<scratch> -DCONSUMER_DIR=<tests/install/consumer> -P consumer_test.cmake
cmake_minimum_required(VERSION 3.25)
foreach(var BUILD_DIR WORK_DIR CONSUMER_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "consumer_test.cmake: -D${var}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK_DIR}")
function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer test: ${name} failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${name}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()
step(install ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
step(configure ${CMAKE_COMMAND} -S "${CONSUMER_DIR}" -B "${WORK_DIR}/build" -DCMAKE_BUILD_TYPE=Release
     "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix")
step(build ${CMAKE_COMMAND} --build "${WORK_DIR}/build" -j2)
step(run_core "${WORK_DIR}/build/consumer_core")
step(run_runtime "${WORK_DIR}/build/consumer_runtime")
message(STATUS "${step_output}")
