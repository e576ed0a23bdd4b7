// rbcflow gui SCENE: the interactive window (app/interactive/gui/), when the build has it.
#include <omp.h>

#include <cstdio>
#include <cstdlib>

#include "app/cli/commands.hpp"
#include "app/interactive/gui_script.hpp"
#ifdef RBCFLOW_HAVE_GUI
#include "app/interactive/gui/gui_window.hpp"
#endif

namespace rbcflow::app {

int guiCommand(const GuiOptions& o) {
  // Bad input first, with or without a display.
  std::optional<SceneSpec> spec = loadScene(o.scene, o.overrides);
  if (!spec) return kExitBadInput;
  ScriptResult script;
  if (!o.script.empty()) {
    script = parseGuiScript(o.script);
    for (const SceneError& e : script.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    if (!script.ok()) return kExitBadInput;
  }
#ifndef RBCFLOW_HAVE_GUI
  std::fprintf(stderr,
               "rbcflow gui: this rbcflow was built without the GUI. Install libglfw3-dev and "
               "libimgui-dev and configure with cmake -DRBCFLOW_GUI=ON.\n");
  return kExitFailure;
#else
  // GLFW 3.3 on Debian talks to X11 only: say what to do when there is no X server to talk to.
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) {
    std::fprintf(stderr,
                 "rbcflow gui: no display (DISPLAY is not set). The window needs an X server; "
                 "without a screen, run it under Xvfb:\n"
                 "  xvfb-run -a -s '-screen 0 %dx%dx24' rbcflow gui %s\n",
                 o.width, o.height, o.scene.c_str());
    return kExitFailure;
  }
  GuiSession s;
  s.scene = std::move(*spec);
  s.script = std::move(script.actions);
  s.script_file = o.script;
  s.out = o.out.empty() ? std::filesystem::path("out") / "gui" / s.scene.name
                        : std::filesystem::path(o.out);
  // One core is left to the window and the view unless asked otherwise.
  s.threads = o.threads > 0 ? o.threads : std::max(1, omp_get_num_procs() - 1);
  s.width = o.width;
  s.height = o.height;
  return runGui(s);
#endif
}

}  // namespace rbcflow::app
