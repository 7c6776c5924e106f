# The report in a real browser (issue 17): make two runs of a short built-in flight (the baseline, and SalNavNet
# saliency replayed in real time at 2x), write their report, and open it in headless Chromium with
# browser_check.py: no console error, no failed load, every plot present and drawn, a screenshot saved.
#
#   cmake -DATTSLAM=bin/attslam -DPYTHON=/usr/bin/python3 -DCHECKER=browser_check.py -DOUT=dir -P browser_report.cmake
#
# Without Chromium it prints SKIPPED (ctest marks the test skipped), except under CI=true, where it fails.
cmake_minimum_required(VERSION 3.25)
foreach(var ATTSLAM PYTHON CHECKER OUT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "browser_report.cmake: -D${var}=... is required")
  endif()
endforeach()
find_program(CHROMIUM NAMES chromium chromium-browser)
if(NOT CHROMIUM)
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "browser_report.cmake: Chromium is not installed (CI=true: toolchains/install-deps.sh --browser)")
  endif()
  message("SKIPPED: Chromium is not installed (toolchains/install-deps.sh --browser)")
  return()
endif()

function(run_or_fail what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "browser_report.cmake: ${what} failed (${rc}):\n${ARGN}\n${out}\n${err}")
  endif()
  message("${what}: ${out}")
endfunction()

if(NOT EXISTS "${OUT}/sequence/mav0/cam0/data.csv")
  run_or_fail("rendering 20 s of the built-in flight"
              ${ATTSLAM} synth --realistic --duration 20 --out ${OUT}/sequence --overwrite)
endif()
run_or_fail("the baseline run" ${ATTSLAM} run ${OUT}/sequence --out ${OUT}/baseline --threads 2 --saliency none)
run_or_fail("the attention run, realtime at 2x"
            ${ATTSLAM} run ${OUT}/sequence --out ${OUT}/attention --threads 2 --saliency salnavnet --realtime --rate 2)
run_or_fail("the report" ${ATTSLAM} report ${OUT}/baseline ${OUT}/attention --out ${OUT}/report.html)
set(expect table-compare plot-trajectory plot-ate plot-stages-0 plot-stages-1 plot-histogram plot-cdf plot-keyframes
           plot-map-points plot-realtime-0 saliency-overlays-0)
list(JOIN expect "," expect)
run_or_fail("the browser check" ${PYTHON} ${CHECKER} --chromium ${CHROMIUM} --page ${OUT}/report.html
            --screenshot ${OUT}/report.png --expect ${expect})
