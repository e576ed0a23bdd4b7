#include "app/interactive/gui/panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "render/frame_renderer.hpp"
#include "solver/base/file_io.hpp"
#include "solver/model/cell_roles.hpp"
#include "solver/scene/derived.hpp"
#include "solver/scene/scene_write.hpp"

namespace fs = std::filesystem;

namespace rbcflow::app {

namespace {

ImU32 cellColor(std::size_t k, float alpha = 1.0f) {
  const auto& c = render::kCellPalette[k % render::kCellPalette.size()];
  return ImGui::ColorConvertFloat4ToU32(ImVec4(float(c[0]), float(c[1]), float(c[2]), alpha));
}

std::string errorsText(const std::vector<SceneError>& errors) {
  std::string out;
  for (const SceneError& e : errors) {
    // The file part names where the scene came from; the key and reason are what matter here.
    out += (out.empty() ? "" : "; ") + (e.key.empty() ? e.reason : e.key + ": " + e.reason);
  }
  return out;
}

// The next free numbered name in `dir`: stem_001.ext, stem_002.ext, ...
fs::path numbered(const fs::path& dir, const std::string& stem, const std::string& ext, int& n) {
  fs::path p;
  do {
    char name[64];
    std::snprintf(name, sizeof name, "%s_%03d%s", stem.c_str(), ++n, ext.c_str());
    p = dir / name;
  } while (fs::exists(p));
  return p;
}

// One curve per cell of `values(k)` against `t`, in the cell colours, with its range labelled.
void plotCells(const char* title, const char* unit, const CellHistory& h,
               const std::vector<double>& (CellHistory::*values)(std::size_t) const, double scale,
               ImVec2 size) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const ImVec2 p1(p0.x + size.x, p0.y + size.y);
  ImGui::InvisibleButton(title, size);
  dl->AddRectFilled(p0, p1, IM_COL32(255, 255, 255, 255));
  dl->AddRect(p0, p1, IM_COL32(160, 160, 160, 255));
  const float pad = ImGui::GetTextLineHeight() + 4;
  char label[96];
  std::snprintf(label, sizeof label, "%s [%s]", title, unit);
  dl->AddText(ImVec2(p0.x + 6, p0.y + 2), IM_COL32(40, 40, 40, 255), label);
  if (h.t().size() < 2) return;
  // The data range, padded so that a flat curve still shows.
  double lo = 1e300, hi = -1e300;
  for (std::size_t k = 0; k < h.cells(); ++k)
    for (double v : (h.*values)(k)) lo = std::min(lo, v * scale), hi = std::max(hi, v * scale);
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) lo -= 0.5, hi += 0.5;
  const double t0 = h.t().front(), t1 = h.t().back();
  const float x0 = p0.x + 8, x1 = p1.x - 8, y0 = p1.y - pad, y1 = p0.y + pad;
  auto at = [&](double t, double v) {
    return ImVec2(float(x0 + (x1 - x0) * (t - t0) / (t1 - t0)),
                  float(y0 + (y1 - y0) * (v * scale - lo) / (hi - lo)));
  };
  for (std::size_t k = 0; k < h.cells(); ++k) {
    const std::vector<double>& v = (h.*values)(k);
    std::vector<ImVec2> pts;
    for (std::size_t i = 0; i < v.size(); ++i) pts.push_back(at(h.t()[i], v[i]));
    dl->AddPolyline(pts.data(), int(pts.size()), cellColor(k), 0, 2.0f);
  }
  std::snprintf(label, sizeof label, "%.4g .. %.4g   t %.1f .. %.1f us", lo, hi, t0 * 1e6,
                t1 * 1e6);
  dl->AddText(ImVec2(p0.x + 6, p1.y - pad + 2), IM_COL32(90, 90, 90, 255), label);
}

}  // namespace

Panel::Panel(SimWorker& worker, ViewRenderer& view, fs::path out)
    : worker_(worker), view_(view), out_(std::move(out)), pub_(worker.latest()) {}

void Panel::update() {
  // Answers of the worker first: a command answered is in the snapshot taken after it.
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->result.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
      ++it;
      continue;
    }
    const CommandResult r = it->result.get();
    if (!r.ok)
      fail(it->what + " refused: " + errorsText(r.errors));
    else if (r.rebuilt)
      note(it->what + ": scene rebuilt, simulated time restarts at 0");
    else if (r.continued)
      note(it->what + ": simulation rebuilt, the run goes on");
    it = pending_.erase(it);
  }
  pub_ = worker_.latest();
  history_.add(pub_->build, pub_->frame);
}

void Panel::post(std::future<CommandResult> f, std::string what) {
  pending_.push_back({std::move(f), std::move(what)});
}

void Panel::fail(const std::string& why) {
  ++failures_;
  last_failure_ = why;
  message_ = why;
}

void Panel::note(const std::string& what) {
  message_ = what;
}

bool Panel::pendingFor(const std::string& what) const {
  return std::any_of(pending_.begin(), pending_.end(),
                     [&](const Pending& p) { return p.what == what; });
}

void Panel::run() {
  post(worker_.run(), "run");
}
void Panel::pause() {
  post(worker_.pause(), "pause");
}
void Panel::step() {
  post(worker_.step(), "step");
}
void Panel::reset() {
  post(worker_.reset(), "reset");
}

void Panel::set(const std::string& assignment) {
  post(worker_.set(assignment), assignment.substr(0, assignment.find('=')));
}

void Panel::setSpacings(const std::vector<double>& l) {
  std::vector<std::string> a = spacingAssignments(*pub_->scene, l);
  if (a.empty()) return;
  post(worker_.set(std::move(a)), "spacing");
}

void Panel::colorBy(const std::string& field) {
  const std::string name = field == "phase" ? "" : field;
  if (!name.empty()) {
    if (std::string why = render::checkColorBy(name); !why.empty()) {
      fail("color_by " + field + ": " + why);
      return;
    }
  }
  color_by_ = name;
  ViewStyle s = view_.style();
  s.color_by = name;
  view_.setStyle(s);
}

void Panel::requestScreenshot(fs::path png) {
  std::error_code ec;
  fs::create_directories(out_, ec);
  screenshot_ = png.empty() ? numbered(out_, "screenshot", ".png", screenshots_) : png;
}

fs::path Panel::takeScreenshotRequest() {
  return std::exchange(screenshot_, {});
}

void Panel::screenshotDone(const fs::path& png, const std::string& error) {
  if (error.empty())
    note("screenshot " + png.string());
  else
    fail("screenshot " + png.string() + " not written: " + error);
}

void Panel::startRecording(fs::path dir) {
  if (view_.recording()) return;
  view_.startRecording(dir.empty() ? numbered(out_, "recording", "", recordings_) : dir);
}

void Panel::stopRecording() {
  view_.stopRecording(pub_->scene->render_fps);
}

void Panel::saveScene(fs::path toml) {
  if (toml.empty()) toml = out_ / (pub_->scene->name + "_edited.toml");
  try {
    std::error_code ec;
    if (toml.has_parent_path()) fs::create_directories(toml.parent_path(), ec);
    writeTextAtomically(toml, writeSceneToml(*pub_->scene));
    note("scene saved: " + toml.string() + " (rbcflow run " + toml.string() + ")");
  } catch (const std::exception& e) {
    fail(std::string("scene not saved: ") + e.what());
  }
}

// The latest published state as JSON: what the solver steps with, for scripts and tests.
void Panel::writeDiagnostics(const fs::path& json) {
  nlohmann::json j;
  const Published& p = *pub_;
  j["sequence"] = p.sequence;
  j["build"] = p.build;
  j["state"] = workerStateName(p.state);
  j["t"] = p.frame.t;
  j["step"] = p.frame.step;
  j["dt"] = p.dt;
  j["dt_limit"] = dtLimitName(p.dt_limit);
  j["steps_per_second"] = p.steps_per_second;
  j["max_density_deviation"] = p.frame.global.max_density_deviation;
  j["leaks"] = p.frame.global.leaks;
  j["event"] = p.event;
  j["color_by"] = color_by_.empty() ? "phase" : color_by_;
  j["spacings"] = cellSpacings(*p.scene);
  j["pressure_drop"] = p.scene->pressure_drop;
  for (std::size_t k = 0; k < p.frame.cells.size(); ++k) {
    const CellDiagnostics& c = p.frame.cells[k];
    const CellSpec& spec = p.scene->cells[k];
    j["cells"].push_back({
        {"bending_stiffness", p.cell_params[k].k_b},
        {"stretching_stiffness", p.cell_params[k].k_l},
        {"area_stiffness", p.cell_params[k].k_s},
        {"radius", spec.radius},
        {"area_ratio", spec.area_ratio},
        {"center", {spec.center.x(), spec.center.y()}},
        {"centroid", {c.centroid.x(), c.centroid.y()}},
        {"velocity", {c.velocity.x(), c.velocity.y()}},
        {"di", c.di},
        {"area_drift", c.area_drift},
    });
  }
  try {
    writeTextAtomically(json, j.dump(2) + "\n");
  } catch (const std::exception& e) {
    fail(std::string("diagnostics not written: ") + e.what());
  }
}

// A slider over a key's table range, showing `scale` x the SI value (e.g. 1e6 for um).
void Panel::paramSlider(const char* label, const std::string& table_key, std::size_t element,
                        double scale, const char* format) {
  const ParamInfo* p = findSceneParam(table_key);
  const SceneSpec& scene = *pub_->scene;
  const std::string key = p->elementKey(element);
  const double now = std::get<double>(p->get(scene, element));
  auto [it, fresh] = local_.try_emplace(key, now);
  double shown = it->second * scale;
  double lo = p->slider.min * scale, hi = p->slider.max * scale;
  const ImGuiSliderFlags flags =
      ImGuiSliderFlags_AlwaysClamp | (p->slider.log ? ImGuiSliderFlags_Logarithmic : 0);
  const bool changed =
      ImGui::SliderScalar(label, ImGuiDataType_Double, &shown, &lo, &hi, format, flags);
  if (changed) it->second = std::clamp(shown / scale, p->slider.min, p->slider.max);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("%s\n%s [%s]; %s", key.c_str(), p->doc.c_str(), p->unit.c_str(),
                      p->edit == EditPolicy::Live      ? "applies in place while running"
                      : p->edit == EditPolicy::Rebuild ? "rebuilds on release; the run goes on"
                                                       : "rebuilds the scene on release; simulated time restarts");
  // Live keys follow the drag; the others wait for the release, one rebuild per edit.
  const bool send = p->edit == EditPolicy::Live ? changed : ImGui::IsItemDeactivatedAfterEdit();
  if (send)
    set(assignment(key, it->second));
  else if (!ImGui::IsItemActive() && !pendingFor(key))
    it->second = now;  // not being edited: show what the solver has
}

void Panel::drawControls() {
  ImGui::PushItemWidth(190);  // room for the label and a value beside each slider
  drawStatus();
  drawCells();
  drawOutput();
  ImGui::PopItemWidth();
}

void Panel::drawStatus() {
  const Published& p = *pub_;
  const bool running = p.state == WorkerState::Running;
  if (ImGui::Button(running ? "Pause (space)" : "Run (space)", ImVec2(120, 0)))
    running ? pause() : run();
  ImGui::SameLine();
  if (ImGui::Button("Step (N)")) step();
  ImGui::SameLine();
  if (ImGui::Button("Reset (R)")) reset();
  ImGui::SameLine();
  ImGui::TextDisabled("ctrl+Q quits");

  ImGui::Text("%s   t = %.3f us   step %llu", workerStateName(p.state), p.frame.t * 1e6,
              static_cast<unsigned long long>(p.frame.step));
  ImGui::Text("%.0f steps/s   dt = %.3g s (%s limit)", p.steps_per_second, p.dt,
              dtLimitName(p.dt_limit));
  ImGui::Text("max density dev %.2f %%   leaks %zu   %.0f frames/s",
              100 * p.frame.global.max_density_deviation, p.frame.global.leaks,
              ImGui::GetIO().Framerate);
  if (p.failure) {
    ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(190, 20, 20, 255));
    ImGui::TextWrapped(
        "Diverged: %s. The last good state is kept; Reset or change a parameter "
        "to continue.",
        p.failure->message().c_str());
    ImGui::PopStyleColor();
  }
  if (!p.event.empty()) ImGui::TextWrapped("%s", p.event.c_str());
  if (!message_.empty()) ImGui::TextWrapped("> %s", message_.c_str());
}

void Panel::drawCells() {
  const SceneSpec& scene = *pub_->scene;
  if (scene.cells.empty()) return;
  ImGui::Separator();
  std::vector<double> x0;
  for (const CellSpec& c : scene.cells) x0.push_back(c.center.x());
  const std::vector<std::string> roles = cellRoles(x0);
  for (std::size_t k = 0; k < scene.cells.size(); ++k) {
    ImGui::PushID(int(k));
    // The cell's colour in the view, then its sliders.
    const ImVec2 c = ImGui::GetCursorScreenPos();
    const float s = ImGui::GetTextLineHeight();
    ImGui::GetWindowDrawList()->AddRectFilled(c, ImVec2(c.x + s, c.y + s), cellColor(k));
    ImGui::Dummy(ImVec2(s, s));
    ImGui::SameLine();
    ImGui::Text("cell %zu (%s)   DI %.3f   u %.4f m/s", k, roles[k].c_str(), pub_->frame.cells[k].di,
                pub_->frame.cells[k].velocity.x());
    // K_b in units of the healthy value: ImGui's log slider treats values below its format's
    // precision as zero, so it cannot slide over 5e-13..2.5e-8 J/m directly.
    paramSlider("K_b / healthy", "cells[].bending_stiffness", k, 1 / kHealthyBendingStiffness,
                "x%.4g");
    ImGui::SameLine();
    ImGui::TextDisabled("%.2e J/m", scene.cells[k].k_b);
    paramSlider("r_c [um]", "cells[].radius", k, 1e6, "%.3f");
    paramSlider("s* [-]", "cells[].area_ratio", k, 1.0, "%.3f");
    ImGui::PopID();
  }

  // The spacings l1, l2, ... between the cells (rebuild on release).
  ImGui::Separator();
  const std::vector<double> l = cellSpacings(scene);
  for (std::size_t k = 0; k < l.size(); ++k) {
    const std::string key = "spacing[" + std::to_string(k) + "]";
    auto [it, fresh] = local_.try_emplace(key, l[k]);
    double shown = it->second * 1e6, lo = 0, hi = maxSpacing(scene) * 1e6;
    const std::string label = "l" + std::to_string(k + 1) + " [um]";
    if (ImGui::SliderScalar(label.c_str(), ImGuiDataType_Double, &shown, &lo, &hi, "%.2f",
                            ImGuiSliderFlags_AlwaysClamp))
      it->second = shown * 1e-6;
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(k == 0 ? "x of cell 0's centre from the inlet; rebuilds on release"
                               : "centre distance from the previous cell; rebuilds on release");
    if (ImGui::IsItemDeactivatedAfterEdit()) {
      std::vector<double> want = l;
      want[k] = it->second;
      setSpacings(want);
    } else if (!ImGui::IsItemActive() && !pendingFor("spacing")) {
      it->second = l[k];
    }
  }

  // The drive that applies to this scene.
  const ParamInfo* dp = findSceneParam("drive.pressure_drop");
  if (paramApplies(*dp, scene)) paramSlider("inlet dP [Pa]", "drive.pressure_drop", 0, 1.0, "%.1f");
}

void Panel::drawOutput() {
  ImGui::Separator();
  // Colour-by: the phases, or a field of the field table that can colour a frame.
  const std::string current = color_by_.empty() ? "phase" : color_by_;
  if (ImGui::BeginCombo("colour by", current.c_str())) {
    std::vector<std::string> names = {"phase"};
    for (const FieldInfo& f : particleFields())
      if (render::checkColorBy(std::string(f.name)).empty()) names.emplace_back(f.name);
    for (const std::string& n : names)
      if (ImGui::Selectable(n.c_str(), n == current)) colorBy(n);
    ImGui::EndCombo();
  }
  if (ImGui::Button("Screenshot (F12)")) requestScreenshot();
  ImGui::SameLine();
  if (!view_.recording()) {
    if (ImGui::Button("Record")) startRecording();
  } else if (ImGui::Button("Stop recording")) {
    stopRecording();
  }
  ImGui::SameLine();
  if (ImGui::Button("Save scene")) saveScene();
  if (const std::string s = view_.recordingStatus(); !s.empty())
    ImGui::TextWrapped("%s", s.c_str());
  ImGui::TextDisabled("output folder: %s", out_.c_str());
}

void Panel::drawPlots(float width, float height) {
  const ImVec2 size((width - ImGui::GetStyle().ItemSpacing.x) / 2, height);
  plotCells("DI", "-", history_, &CellHistory::di, 1.0, size);
  ImGui::SameLine();
  plotCells("mean velocity u", "mm/s", history_, &CellHistory::u, 1e3, size);
}

}  // namespace rbcflow::app
