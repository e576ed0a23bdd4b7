// rbcflow report DIR...: the report page of sweep folders (app/studies/report.hpp).
#include <cstdio>
#include <stdexcept>

#include "app/cli/commands.hpp"

namespace rbcflow::app {

int reportCommand(const ReportOptions& o) {
  try {
    const ReportSummary s = writeReport(o);
    std::fprintf(stderr, "rbcflow report: %d pass, %d fail, %d within spread, %d not run; %s\n",
                 s.pass, s.fail, s.within_spread, s.not_run, s.page.c_str());
    return kExitOk;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "rbcflow report: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rbcflow report: %s\n", e.what());
    return kExitFailure;
  }
}

}  // namespace rbcflow::app
