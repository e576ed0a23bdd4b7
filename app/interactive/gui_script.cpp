#include "app/interactive/gui_script.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "solver/base/file_io.hpp"

namespace rbcflow::app {

const std::vector<ScriptVerbInfo>& scriptVerbs() {
  static const std::vector<ScriptVerbInfo> v = {
      {ScriptVerb::Run, "run", 0, false},
      {ScriptVerb::Pause, "pause", 0, false},
      {ScriptVerb::Step, "step", 0, false},
      {ScriptVerb::Reset, "reset", 0, false},
      {ScriptVerb::Wait, "wait", 1, true},
      {ScriptVerb::WaitTime, "wait_time", 1, true},
      {ScriptVerb::Set, "set", 1, false},
      {ScriptVerb::Spacing, "spacing", -1, true},
      {ScriptVerb::ColorBy, "color_by", 1, false},
      {ScriptVerb::Screenshot, "screenshot", 1, false},
      {ScriptVerb::RecordStart, "record_start", 1, false},
      {ScriptVerb::RecordStop, "record_stop", 0, false},
      {ScriptVerb::SaveScene, "save_scene", 1, false},
      {ScriptVerb::Diagnostics, "diagnostics", 1, false},
      {ScriptVerb::Quit, "quit", 0, false},
  };
  return v;
}

namespace {

const ScriptVerbInfo* findVerb(const std::string& name) {
  for (const ScriptVerbInfo& v : scriptVerbs())
    if (name == v.name) return &v;
  return nullptr;
}

std::string verbList() {
  std::string out;
  for (const ScriptVerbInfo& v : scriptVerbs()) out += (out.empty() ? "" : ", ") + std::string(v.name);
  return out;
}

}  // namespace

ScriptResult parseGuiScriptString(const std::string& text, const std::string& file) {
  ScriptResult r;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  auto bad = [&](const std::string& reason) { r.errors.push_back({file, line, 1, "", reason}); };
  while (std::getline(in, raw)) {
    ++line;
    // Words up to a '#' comment.
    std::istringstream words(raw.substr(0, raw.find('#')));
    ScriptAction a;
    a.line = line;
    if (!(words >> a.name)) continue;
    for (std::string w; words >> w;) a.args.push_back(w);
    const ScriptVerbInfo* v = findVerb(a.name);
    if (!v) {
      bad("unknown action '" + a.name + "'; expected one of " + verbList());
      continue;
    }
    a.verb = v->verb;
    const int n = v->words;
    if ((n >= 0 && int(a.args.size()) != n) || (n < 0 && a.args.empty())) {
      bad(a.name + " takes " + (n < 0 ? std::string("one or more") : std::to_string(n)) +
          " argument" + (n == 1 ? "" : "s") + ", got " + std::to_string(a.args.size()));
      continue;
    }
    if (a.verb == ScriptVerb::Set && a.args[0].find('=') == std::string::npos) {
      bad("set expects KEY=VALUE, got '" + a.args[0] + "'");
      continue;
    }
    // Numeric arguments: finite, and not negative (times and spacings).
    bool numbers_ok = true;
    if (v->numeric) {
      for (const std::string& w : a.args) {
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(w.c_str(), &end);
        if (end == w.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(x) || x < 0) {
          bad(a.name + ": '" + w + "' is not a non-negative number");
          numbers_ok = false;
          break;
        }
        a.numbers.push_back(x);
      }
    }
    // A wait longer than a script may hold the window (1e10 s also overflows the clock).
    if (numbers_ok && a.verb == ScriptVerb::Wait && a.numbers[0] > kMaxScriptWaitSeconds) {
      bad("wait: " + a.args[0] + " s is more than the " + std::to_string(int(kMaxScriptWaitSeconds)) +
          " s a script may wait");
      numbers_ok = false;
    }
    if (numbers_ok) r.actions.push_back(std::move(a));
  }
  return r;
}

ScriptResult parseGuiScript(const std::string& path) {
  // A regular file of a scene file's size at most: /dev/zero, a FIFO or a folder is refused
  // instead of read until memory runs out, waited on, or taken as an empty script.
  std::string text, error;
  if (!readTextFile(path, kMaxTextFileBytes, text, error)) {
    ScriptResult r;
    r.errors.push_back({path, 0, 0, "", "cannot read the script file: " + error});
    return r;
  }
  return parseGuiScriptString(text, path);
}

}  // namespace rbcflow::app
