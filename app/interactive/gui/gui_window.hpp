// The interactive window of `rbcflow gui`: GLFW, Dear ImGui, the live view and the panel.
#pragma once

#include <filesystem>
#include <vector>

#include "app/interactive/gui_script.hpp"
#include "solver/scene/scene_spec.hpp"

namespace rbcflow::app {

struct GuiSession {
  SceneSpec scene;                   // checked
  std::vector<ScriptAction> script;  // run in order once the window is up; empty: none
  std::string script_file;           // for messages
  std::filesystem::path out;         // screenshots, recordings, saved scenes
  int threads = 1;                   // solver threads
  int width = 1600, height = 900;    // window size [px]
};

// Opens the window and runs until it is closed or the script quits. Exit 0, or 1 when no window
// can be opened (no display) or a script action fails (its line named).
int runGui(const GuiSession& s);

}  // namespace rbcflow::app
