# runtime/report: `attslam report`, one self-contained HTML page of one or more run folders. The page's script and
# style are ours (report.js, report.css) and are embedded into the library here, at configure time.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report.js ATTSLAM_REPORT_JS)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report.css ATTSLAM_REPORT_CSS)
configure_file(report_assets.cc.in ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS report.js report.css)
attslam_add_layer(report
  SOURCES run_folder.cc html_report.cc ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cc
  LAYERS core eval io slam
  PUBLIC_LIBS nlohmann_json::nlohmann_json)
