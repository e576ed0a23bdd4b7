// rbcflow plot: PNG plots of one or more runs' per-cell diagnostics.
#include <cstdio>
#include <filesystem>

#include "app/cli/commands.hpp"
#include "render/plots.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;

int plotCommand(const PlotOptions& o) {
  // Every named folder must exist; a folder without diagnostics.h5 is a missing file (exit 1).
  std::vector<fs::path> runs;
  for (const std::string& r : o.runs) {
    std::error_code ec;
    if (!fs::is_directory(r, ec)) {
      std::fprintf(stderr, "rbcflow plot: %s: no such output folder\n", r.c_str());
      return kExitBadInput;
    }
    runs.emplace_back(r);
  }
  const fs::path out = o.out.empty() ? runs.front() : fs::path(o.out);
  for (const std::string& note : render::writeRunPlots(runs, out))
    std::fprintf(stderr, "rbcflow plot: %s\n", note.c_str());
  std::fprintf(stderr, "rbcflow plot: plots written to %s\n", (out / "plots").c_str());
  return kExitOk;
}

}  // namespace rbcflow::app
