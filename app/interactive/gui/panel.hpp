// The interactive window's control panel (Dear ImGui): run controls and status, per-cell
// stiffness, diameter and area ratio, the cell spacings, the inlet pressure, the colouring, live
// plots, and screenshot / recording / save-scene. Every slider's range is the parameter table's
// slider for its key (solver/scene/scene_params.cpp), so it cannot send a value a scene file would
// reject for that key; the whole edited scene then goes through the scene checks in the worker.
// The actions are public so that a script (gui_script.hpp) drives the same code as the widgets.
#pragma once

#include <cstdint>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "app/interactive/gui_model.hpp"
#include "app/interactive/sim_worker.hpp"
#include "app/interactive/view_renderer.hpp"

namespace rbcflow::app {

class Panel {
 public:
  Panel(SimWorker& worker, ViewRenderer& view, std::filesystem::path out);

  // Once per window frame, before drawing: the latest published state, finished commands.
  void update();

  // The panel's widgets, inside the current ImGui window.
  void drawControls();
  // The live plots of DI and mean velocity per cell, in a region of this size [px].
  void drawPlots(float width, float height);

  // Actions, from the widgets or a script.
  void run();
  void pause();
  void step();
  void reset();
  void set(const std::string& assignment);
  void setSpacings(const std::vector<double>& l);  // [m], one per cell
  void colorBy(const std::string& field);          // "" or "phase": phase colours; a bad name fails
  void requestScreenshot(std::filesystem::path png = {});  // {}: the next numbered name
  void startRecording(std::filesystem::path dir = {});     // {}: the next numbered folder
  void stopRecording();
  void saveScene(std::filesystem::path toml = {});  // {}: OUT/<scene name>_edited.toml
  void writeDiagnostics(const std::filesystem::path& json);

  // Commands sent and not yet answered by the worker.
  bool busy() const { return !pending_.empty(); }
  // Refused commands and failed actions so far, with the last one's reason.
  int failures() const { return failures_; }
  const std::string& lastFailure() const { return last_failure_; }
  // The screenshot asked for, handed once to the window after it has drawn a frame.
  std::filesystem::path takeScreenshotRequest();
  // Tell the panel how the screenshot went (shown in the status line).
  void screenshotDone(const std::filesystem::path& png, const std::string& error);

  const std::shared_ptr<const Published>& published() const { return pub_; }

 private:
  struct Pending {
    std::future<CommandResult> result;
    std::string what;  // shown in messages: the key or the button
  };
  void post(std::future<CommandResult> f, std::string what);
  void fail(const std::string& why);
  void note(const std::string& what);
  bool pendingFor(const std::string& what) const;
  // A slider of a table key for one element; `live` keys send while dragging, others on release.
  void paramSlider(const char* label, const std::string& table_key, std::size_t element,
                   double scale, const char* format);
  void drawStatus();
  void drawCells();
  void drawOutput();

  SimWorker& worker_;
  ViewRenderer& view_;
  std::filesystem::path out_;
  std::shared_ptr<const Published> pub_;
  CellHistory history_;
  std::vector<Pending> pending_;
  std::map<std::string, double> local_;  // slider values being edited, by element key
  std::string message_;                  // the status line under the buttons
  std::string last_failure_;
  int failures_ = 0;
  std::filesystem::path screenshot_;  // requested, not yet taken
  int screenshots_ = 0, recordings_ = 0;
  std::string color_by_;
};

}  // namespace rbcflow::app
