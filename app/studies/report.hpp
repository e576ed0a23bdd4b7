// The report of sweeps (app/studies/report.cpp): one HTML page for the studies of one or several
// sweep folders, with the paper-style figures, snapshot frames, every finding checked
// (app/studies/findings.hpp) and the runs' records; the findings also go to REPORT.json.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace rbcflow::app {

struct ReportOptions {
  std::vector<std::string> dirs;  // sweep folders holding sweep.json
  std::string out;                // the page; empty: DIRS[0]/report.html
};

struct ReportSummary {
  std::filesystem::path page;
  int pass = 0, fail = 0, within_spread = 0, not_run = 0;  // the findings' verdicts
};

// Write the page and its figures. Throws std::invalid_argument for a folder that is not a
// sweep's (or a sweep.json that is not a sweep record), std::runtime_error when the page or a
// figure cannot be written.
ReportSummary writeReport(const ReportOptions& o);

}  // namespace rbcflow::app
