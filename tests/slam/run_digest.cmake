# Result digest of one `attslam run --threads 1` (synchronous, so deterministic): the SHA-256 of trajectory.txt,
# keyframes.txt and stats.json with its timings removed. A refactor must leave all three unchanged; a change of
# behaviour updates the stored digests in tests/slam/CMakeLists.txt in a commit of its own that says why.
#
#   cmake -DATTSLAM=bin/attslam -DOUT=dir [-DSEQUENCE=dir] [-DMAX_FRAMES=N] [-DEXPECTED="t;k;s"] -P run_digest.cmake
#   ... [-DDATA_SEQUENCE=euroc/V1_01_micro -DDATA_DEFAULT=<configured shared data>]
#   ... [-DRENDER_GT=euroc_gt/V1_01_easy.txt -DRENDER_ARGS="--seed;1;--duration-s;30" -DDATA_DEFAULT=...]
#
# DATA_SEQUENCE runs on a sequence of the real data (ATTSLAM_SHARED_DATA in the environment, else DATA_DEFAULT);
# RENDER_GT first renders a sequence along that ground truth with the shared renderer
# (<data>/../tools/render_euroc_like.py, fountain textures, Debian's python3 with numpy and OpenCV) into
# OUT/sequence, once: a second run reuses it. Without the data, the tools or python the case prints SKIPPED (ctest
# marks it skipped), except under CI=true, where missing data is a failure.
#
# Without EXPECTED it prints the three digests (how the stored values were made). stats.json is canonicalised
# by CMake's JSON re-serialisation after removing what depends on the clock or on where the sequence lies:
# tracking_time_ms, stage_time_ms, cpu_s, mapping.total_ms, mapping.ba_ms and sequence (an absolute path).
cmake_minimum_required(VERSION 3.25)
foreach(var ATTSLAM OUT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_digest.cmake: -D${var}=... is required")
  endif()
endforeach()

function(skip_or_fail why)
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "run_digest.cmake: ${why} (CI=true: the real data and tools must be present)")
  endif()
  message("SKIPPED: ${why}")
endfunction()

if(DEFINED DATA_SEQUENCE OR DEFINED RENDER_GT)
  set(data "$ENV{ATTSLAM_SHARED_DATA}")
  if(data STREQUAL "")
    set(data "${DATA_DEFAULT}")
  endif()
  if(NOT IS_DIRECTORY "${data}")
    skip_or_fail("no real data at '${data}' (set ATTSLAM_SHARED_DATA)")
    return()
  endif()
endif()
if(DEFINED DATA_SEQUENCE)
  set(SEQUENCE "${data}/${DATA_SEQUENCE}")
  if(NOT IS_DIRECTORY "${SEQUENCE}")
    skip_or_fail("sequence ${SEQUENCE} not found")
    return()
  endif()
endif()
if(DEFINED RENDER_GT)
  set(renderer "${data}/../tools/render_euroc_like.py")
  set(python /usr/bin/python3)
  if(NOT EXISTS "${renderer}" OR NOT EXISTS "${python}")
    skip_or_fail("the shared renderer ${renderer} or ${python} is missing")
    return()
  endif()
  execute_process(COMMAND ${python} -c "import numpy, cv2" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT rc EQUAL 0)
    skip_or_fail("${python} lacks numpy or OpenCV (Debian: python3-numpy python3-opencv)")
    return()
  endif()
  set(SEQUENCE "${OUT}/sequence")
  if(NOT EXISTS "${SEQUENCE}/done")
    file(REMOVE_RECURSE "${SEQUENCE}")
    execute_process(COMMAND ${python} "${renderer}" --gt "${data}/${RENDER_GT}"
                            --tex-dir "${data}/multiview/fountain-P11/images" --out "${SEQUENCE}" ${RENDER_ARGS}
                            --jobs 2
                    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "run_digest.cmake: rendering failed (${rc})\n${out}\n${err}")
    endif()
    file(TOUCH "${SEQUENCE}/done")
  endif()
endif()

set(command "${ATTSLAM}" run)
if(DEFINED SEQUENCE)
  if(NOT EXISTS "${SEQUENCE}")
    message(FATAL_ERROR "run_digest.cmake: sequence folder ${SEQUENCE} does not exist")
  endif()
  list(APPEND command "${SEQUENCE}")
endif()
list(APPEND command --threads 1 --out "${OUT}")
if(DEFINED MAX_FRAMES)
  list(APPEND command --max-frames ${MAX_FRAMES})
endif()
file(REMOVE_RECURSE "${OUT}/trajectory.txt" "${OUT}/keyframes.txt" "${OUT}/stats.json")
execute_process(COMMAND ${command} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "run_digest.cmake: `${command}` exited with ${rc}\n${out}\n${err}")
endif()

file(SHA256 "${OUT}/trajectory.txt" trajectory)
file(SHA256 "${OUT}/keyframes.txt" keyframes)
file(READ "${OUT}/stats.json" stats)
foreach(key tracking_time_ms stage_time_ms cpu_s sequence)
  string(JSON stats REMOVE "${stats}" ${key})
endforeach()
string(JSON stats REMOVE "${stats}" mapping total_ms)
string(JSON stats REMOVE "${stats}" mapping ba_ms)
# Per loop: memory and time vary from run to run; the counts do not.
string(JSON loops LENGTH "${stats}" loops)
if(loops GREATER 0)
  math(EXPR last "${loops} - 1")
  foreach(i RANGE ${last})
    foreach(field rss_mb peak_rss_mb mean_tracking_ms)
      string(JSON stats REMOVE "${stats}" loops ${i} ${field})
    endforeach()
  endforeach()
endif()
string(SHA256 stats_digest "${stats}")
set(actual "${trajectory};${keyframes};${stats_digest}")
message(STATUS "trajectory.txt ${trajectory}")
message(STATUS "keyframes.txt  ${keyframes}")
message(STATUS "stats.json     ${stats_digest} (timings removed)")

if(DEFINED EXPECTED)
  if(NOT actual STREQUAL EXPECTED)
    message(FATAL_ERROR "run_digest.cmake: the result of `${command}` changed.\n"
                        "  expected ${EXPECTED}\n  actual   ${actual}\n"
                        "A refactor must not change it; an intended change updates the stored digest with its reason.")
  endif()
  message(STATUS "digests equal the stored ones")
endif()
