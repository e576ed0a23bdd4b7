// The record of a sweep folder, DIR/sweep.json, read into types: the one reader that the
// coordinator (resuming a sweep), the sensitivity bench and the report use. Every field it knows
// is checked for its type, and every name that becomes a path (study, variation, dir) for being
// one path component (or a relative path inside DIR); a mismatch is an error that names the
// file and the field. What a variation's object holds besides is kept in `raw`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rbcflow::app {

struct SweepRecord {
  struct Study {
    std::string file;      // the study file, as the sweep read it
    std::string name;      // its stem: DIR/<name>/ holds its runs
    std::string title;
    std::string findings;  // the paper section whose findings it decides ("3.1", ...)
    nlohmann::json raw;
  };
  struct Variation {
    std::string study, variation;  // names (one path component each)
    int replica = -1;              // -1: one run
    std::string dir;               // its run folder, relative to DIR
    std::string scene;
    std::vector<std::string> set;  // --set overrides
    std::string status;            // pending, running, complete, failed, interrupted
    std::string cause;             // why it failed
    std::string same_as;           // the run whose folder it shares
    std::string version;           // the binary that ran its last attempt
    std::optional<double> t;       // simulated time reached [s]
    std::optional<std::uint64_t> steps;
    std::optional<double> wall_seconds;  // of its last attempt
    double cpu_seconds = 0;              // of all its attempts
    std::string host;                    // where its last attempt ran
    std::optional<int> rank;
    std::vector<std::string> starts;     // how each attempt started ("fresh", "resumed at ...")
    std::vector<std::string> versions;   // the binary of each start ("" where not recorded)
    nlohmann::json raw;  // the whole object, also the fields above
  };
  std::string version, out, updated;
  int ranks = 1, threads_per_run = 0;
  double wall_seconds = 0, cpu_seconds = 0;
  std::vector<Study> studies;
  std::vector<Variation> variations;
};

// The largest sweep.json read (the paper's, of 200 runs, is well under 1 MB).
constexpr std::size_t kMaxSweepRecordBytes = std::size_t(64) << 20;

// Read `file`. Throws std::invalid_argument "FILE: FIELD: reason" on anything that is not a
// sweep record: not JSON, a known field of another type, a name that is not one path
// component, a dir outside the sweep folder.
SweepRecord readSweepRecord(const std::filesystem::path& file);

// The same for a record already parsed (`file` only names it in errors).
SweepRecord parseSweepRecord(const nlohmann::json& j, const std::filesystem::path& file);

// The variations of `file` by name, for a plan of one run per name (bench --sensitivity,
// --convergence). Throws as readSweepRecord does.
std::map<std::string, SweepRecord::Variation> variationsByName(const std::filesystem::path& file);

// A study or variation name that can be one path component: not empty, not "." or "..", no
// '/' or NUL, at most kMaxNameLength bytes. Empty string when it is one, else the reason.
constexpr std::size_t kMaxNameLength = 200;
std::string pathComponentProblem(const std::string& name);

}  // namespace rbcflow::app
