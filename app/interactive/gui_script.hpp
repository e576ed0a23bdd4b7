// Scripted input for `rbcflow gui --script FILE`: the panel's actions as lines of text, for
// demos and for the end-to-end test. Each action goes through the same code as its widget.
//
//   # a comment; blank lines are ignored
//   run | pause | step | reset           the run buttons
//   wait SECONDS                         let the window run this long (wall clock)
//   wait_time T                          until simulated time >= T [s] (fails after 10 min)
//   set KEY=VALUE                        a scene edit, as a slider sends it (cells[1].radius=3e-6)
//   spacing L0 [L1 ...]                  the cells' spacings l1, l2, ... [m] (one per cell)
//   color_by FIELD | color_by phase      the colour-by menu
//   screenshot FILE                      the whole window (panel and view) as a PNG
//   record_start DIR | record_stop       start / stop recording DIR/movie.mp4
//   save_scene FILE                      the current parameters as a scene file
//   diagnostics FILE                     the latest state as JSON (t, step, per-cell K_b, ...)
//   quit                                 close the window (exit 0)
#pragma once

#include <string>
#include <vector>

#include "solver/scene/scene_error.hpp"

namespace rbcflow::app {

// Every action of a script. The window dispatches on it with a switch that has no default, and
// the build treats a missing case as an error (-Werror=switch), so a verb the parser accepts
// cannot be ignored by the window.
enum class ScriptVerb {
  Run, Pause, Step, Reset, Wait, WaitTime, Set, Spacing, ColorBy, Screenshot, RecordStart,
  RecordStop, SaveScene, Diagnostics, Quit
};

// The one table of verbs: the name a script writes, how many words follow it (-1: one or more),
// and whether they are non-negative numbers.
struct ScriptVerbInfo {
  ScriptVerb verb;
  const char* name;
  int words;
  bool numeric;
};
const std::vector<ScriptVerbInfo>& scriptVerbs();

struct ScriptAction {
  ScriptVerb verb = ScriptVerb::Run;
  std::string name;               // the verb as written: "set", "wait", ...
  std::vector<std::string> args;  // the words after it (set: one "KEY=VALUE")
  std::vector<double> numbers;    // wait, wait_time, spacing: the arguments as numbers
  int line = 0;                   // 1-based line in the file
};

// The longest `wait` a script may ask for [s] (its wall-clock waits for the simulation,
// wait_time, are bounded by the window: 600 s).
constexpr double kMaxScriptWaitSeconds = 3600;

struct ScriptResult {
  std::vector<ScriptAction> actions;
  std::vector<SceneError> errors;  // file, line and reason for each bad line
  bool ok() const { return errors.empty(); }
};

// Reads a script; every bad line is reported (unknown verb, wrong argument count, a number that
// is not one), the file and line named.
ScriptResult parseGuiScript(const std::string& path);
ScriptResult parseGuiScriptString(const std::string& text, const std::string& file);

}  // namespace rbcflow::app
