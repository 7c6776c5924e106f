# `attslam report`: reading run folders and building the page (unit), and the page in headless Chromium (browser).
attslam_add_test(test_report SOURCES report_test.cc LIBS attslam::report LABEL unit)

find_program(ATTSLAM_PYTHON3 NAMES python3)
if(ATTSLAM_PYTHON3)
  set(checker ${CMAKE_CURRENT_SOURCE_DIR}/browser_check.py)
  add_test(NAME report.browser.page
    COMMAND ${CMAKE_COMMAND} -DATTSLAM=$<TARGET_FILE:attslam> -DPYTHON=${ATTSLAM_PYTHON3} -DCHECKER=${checker}
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/browser_report -P ${CMAKE_CURRENT_SOURCE_DIR}/browser_report.cmake)
  set_tests_properties(report.browser.page PROPERTIES LABELS browser SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 600)
  # The check itself must fail on a broken page, or a pass above would mean nothing.
  add_test(NAME report.browser.catches_errors
    COMMAND ${ATTSLAM_PYTHON3} ${checker} --page ${CMAKE_CURRENT_SOURCE_DIR}/data/broken_page.html
      --screenshot ${CMAKE_CURRENT_BINARY_DIR}/broken_page.png --expect plot-anything --timeout 5
      "--expect-errors=did not finish drawing,console.error,uncaught exception,ERR_FILE_NOT_FOUND,Content Security Policy,#plot-anything,did not load")
  set_tests_properties(report.browser.catches_errors PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
