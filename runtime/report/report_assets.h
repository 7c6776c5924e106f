// The page's script and style (report.js, report.css), embedded at build time (report_assets.cc.in), so that
// `attslam report` needs no file beside the binary and the page none beside itself.
#pragma once

namespace attslam::report {

extern const char* const kReportJs;
extern const char* const kReportCss;

}  // namespace attslam::report
