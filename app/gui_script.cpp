#include "app/gui_script.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

namespace rbcflow::app {

namespace {

// Each verb and how many words follow it; -1: one or more.
const std::map<std::string, int>& verbs() {
  static const std::map<std::string, int> v = {
      {"run", 0},        {"pause", 0},       {"step", 0},         {"reset", 0},
      {"wait", 1},       {"wait_time", 1},   {"set", 1},          {"spacing", -1},
      {"color_by", 1},   {"screenshot", 1},  {"record_start", 1}, {"record_stop", 0},
      {"save_scene", 1}, {"diagnostics", 1}, {"quit", 0},
  };
  return v;
}

bool isNumeric(const std::string& verb) {
  return verb == "wait" || verb == "wait_time" || verb == "spacing";
}

std::string verbList() {
  std::string out;
  for (const auto& [name, n] : verbs()) out += (out.empty() ? "" : ", ") + name;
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
    if (!(words >> a.verb)) continue;
    for (std::string w; words >> w;) a.args.push_back(w);
    const auto v = verbs().find(a.verb);
    if (v == verbs().end()) {
      bad("unknown action '" + a.verb + "'; expected one of " + verbList());
      continue;
    }
    const int n = v->second;
    if ((n >= 0 && int(a.args.size()) != n) || (n < 0 && a.args.empty())) {
      bad(a.verb + " takes " + (n < 0 ? std::string("one or more") : std::to_string(n)) +
          " argument" + (n == 1 ? "" : "s") + ", got " + std::to_string(a.args.size()));
      continue;
    }
    if (a.verb == "set" && a.args[0].find('=') == std::string::npos) {
      bad("set expects KEY=VALUE, got '" + a.args[0] + "'");
      continue;
    }
    // Numeric arguments: finite, and not negative (times and spacings).
    bool numbers_ok = true;
    if (isNumeric(a.verb)) {
      for (const std::string& w : a.args) {
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(w.c_str(), &end);
        if (end == w.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(x) || x < 0) {
          bad(a.verb + ": '" + w + "' is not a non-negative number");
          numbers_ok = false;
          break;
        }
        a.numbers.push_back(x);
      }
    }
    if (numbers_ok) r.actions.push_back(std::move(a));
  }
  return r;
}

ScriptResult parseGuiScript(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    ScriptResult r;
    r.errors.push_back({path, 0, 0, "", "cannot read the script file"});
    return r;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parseGuiScriptString(text.str(), path);
}

}  // namespace rbcflow::app
