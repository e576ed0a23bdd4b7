#include "app/interactive/gui/gui_window.hpp"

#define GLFW_INCLUDE_NONE
#include <GL/gl.h>
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <vtkImageData.h>
#include <vtkNew.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>

#include "app/interactive/gui/panel.hpp"
#include "render/frame_renderer.hpp"
#include "render/offscreen.hpp"
#include "solver/scene/scene_params.hpp"

namespace fs = std::filesystem;

namespace rbcflow::app {

namespace {

using Clock = std::chrono::steady_clock;

constexpr float kPanelWidth = 430;         // [px] the control panel on the right
constexpr double kFramePeriod = 1.0 / 60;  // [s] the window's frame cap when vsync does not bind
constexpr double kWaitTimeLimit = 600;     // [s] wall time a script's wait_time may take

std::string g_glfw_error;
void onGlfwError(int code, const char* text) {
  g_glfw_error = std::string(text) + " (GLFW error " + std::to_string(code) + ")";
}

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The window's back buffer as a PNG: what the user sees, panel and view.
std::string writeScreenshot(const fs::path& png, int width, int height) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(width, height, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, image->GetScalarPointer());
  try {
    std::error_code ec;
    if (png.has_parent_path()) fs::create_directories(png.parent_path(), ec);
    render::writePngAtomically(image, png);
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

// A script's actions, one at a time between window frames: each waits for the commands before
// it to be answered, so edits, waits and screenshots happen in the order written.
class ScriptRunner {
 public:
  ScriptRunner(const GuiSession& s, Panel& panel, ViewRenderer& view)
      : s_(s), panel_(panel), view_(view) {}

  // One turn; sets quit() or error() when the script ends the session.
  void tick(std::uint64_t frame) {
    if (quit_ || !error_.empty()) return;
    if (panel_.failures() > failures_) {
      fail(panel_.lastFailure());
      return;
    }
    if (panel_.busy() || Clock::now() < wait_until_) return;
    const Published& pub = *panel_.published();
    if (wait_time_ >= 0) {
      if (pub.frame.t < wait_time_) {
        if (secondsSince(wait_start_) > kWaitTimeLimit)
          fail("simulated time " + formatNumber(wait_time_) + " s not reached within " +
               formatNumber(kWaitTimeLimit) + " s (t = " + formatNumber(pub.frame.t) + " s, " +
               workerStateName(pub.state) + ")");
        return;
      }
      wait_time_ = -1;
    }
    // A screenshot shows the latest state: wait until the view has drawn it and been shown.
    if (!screenshot_.empty()) {
      const auto img = view_.latest();
      if (!img || img->sequence < screenshot_seq_) return;
      if (shown_frame_ == 0) shown_frame_ = frame;
      if (frame < shown_frame_ + 2) return;
      panel_.requestScreenshot(std::exchange(screenshot_, {}));
      shown_frame_ = 0;
      return;
    }
    if (encoding_) {
      const std::string st = view_.recordingStatus();
      if (st.rfind("encoding", 0) == 0) return;
      encoding_ = false;
      if (st.rfind("movie written", 0) != 0) {
        fail(st);
        return;
      }
    }
    if (next_ == s_.script.size()) return;
    run(s_.script[next_++]);
  }

  bool quit() const { return quit_; }
  const std::string& error() const { return error_; }

 private:
  void fail(const std::string& why) {
    const int line = next_ > 0 ? s_.script[next_ - 1].line : 0;
    error_ = s_.script_file + ":" + std::to_string(line) + ": " + why;
  }

  void run(const ScriptAction& a) {
    failures_ = panel_.failures();
    switch (a.verb) {
      case ScriptVerb::Run:
        panel_.run();
        return;
      case ScriptVerb::Pause:
        panel_.pause();
        return;
      case ScriptVerb::Step:
        panel_.step();
        return;
      case ScriptVerb::Reset:
        panel_.reset();
        return;
      case ScriptVerb::Wait:
        wait_until_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(a.numbers[0]));
        return;
      case ScriptVerb::WaitTime:
        wait_time_ = a.numbers[0];
        wait_start_ = Clock::now();
        return;
      case ScriptVerb::Set:
        panel_.set(a.args[0]);
        return;
      case ScriptVerb::Spacing: {
        const std::size_t n = panel_.published()->scene->cells.size();
        if (a.numbers.size() != n)
          fail("spacing needs " + std::to_string(n) + " values (one per cell), got " +
               std::to_string(a.numbers.size()));
        else
          panel_.setSpacings(a.numbers);
        return;
      }
      case ScriptVerb::ColorBy:
        panel_.colorBy(a.args[0]);
        return;
      case ScriptVerb::Screenshot:
        screenshot_ = a.args[0];
        screenshot_seq_ = panel_.published()->sequence;
        return;
      case ScriptVerb::RecordStart:
        panel_.startRecording(a.args[0]);
        return;
      case ScriptVerb::RecordStop:
        panel_.stopRecording();
        encoding_ = true;
        return;
      case ScriptVerb::SaveScene:
        panel_.saveScene(a.args[0]);
        return;
      case ScriptVerb::Diagnostics:
        panel_.writeDiagnostics(a.args[0]);
        return;
      case ScriptVerb::Quit:
        quit_ = true;
        return;
    }
  }

  const GuiSession& s_;
  Panel& panel_;
  ViewRenderer& view_;
  std::size_t next_ = 0;
  int failures_ = 0;
  Clock::time_point wait_until_{};
  double wait_time_ = -1;
  Clock::time_point wait_start_{};
  fs::path screenshot_;
  std::uint64_t screenshot_seq_ = 0, shown_frame_ = 0;
  bool encoding_ = false;
  bool quit_ = false;
  std::string error_;
};

// Keyboard shortcuts of the buttons, taken from GLFW's key callback: ImGui 1.86 only sees keys
// held down at a frame's start, and a quick press and release (xdotool, a fast typist on a slow
// frame) would be lost. The callback runs inside glfwPollEvents on the window's thread.
std::vector<int> g_keys;  // pressed since the last frame, GLFW key codes; ctrl+Q as -1
void onKey(GLFWwindow*, int key, int, int action, int mods) {
  if (action != GLFW_PRESS || ImGui::GetIO().WantTextInput) return;
  g_keys.push_back(key == GLFW_KEY_Q && (mods & GLFW_MOD_CONTROL) ? -1 : key);
}

// Apply the pressed shortcuts; false when the user asked to quit (ctrl+Q).
bool shortcuts(Panel& panel) {
  bool go_on = true;
  for (const int key : std::exchange(g_keys, {})) {
    if (key == -1)
      go_on = false;
    else if (key == GLFW_KEY_SPACE)
      panel.published()->state == WorkerState::Running ? panel.pause() : panel.run();
    else if (key == GLFW_KEY_N)
      panel.step();
    else if (key == GLFW_KEY_R)
      panel.reset();
    else if (key == GLFW_KEY_F12)
      panel.requestScreenshot();
  }
  return go_on;
}

// The session once the window and its GL context exist.
int session(const GuiSession& s, GLFWwindow* window) {
  SimWorkerOptions wo;
  wo.threads = s.threads;
  SimWorker worker(s.scene, wo);
  std::unique_ptr<ViewRenderer> view;
  try {
    view = std::make_unique<ViewRenderer>(worker);
  } catch (const render::OffscreenError& e) {
    std::fprintf(stderr, "rbcflow gui: the view cannot be drawn: %s\n", e.what());
    return 1;
  }
  Panel panel(worker, *view, s.out);
  ScriptRunner script(s, panel, *view);

  GLuint texture = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D, texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  std::shared_ptr<const ViewImage> shown;  // the picture in the texture
  std::uint64_t uploads = 0, frames = 0;
  double render_seconds = 0;  // drawing the pictures shown [s]
  double frame_seconds = 0;   // window frames' work, without the frame cap's sleep [s]
  int tex_w = 0, tex_h = 0;
  const Clock::time_point start = Clock::now();
  int code = 0;

  while (!glfwWindowShouldClose(window)) {
    const Clock::time_point frame_start = Clock::now();
    glfwPollEvents();
    panel.update();
    script.tick(frames);
    if (!script.error().empty()) {
      std::fprintf(stderr, "rbcflow gui: %s\n", script.error().c_str());
      code = 1;
      break;
    }
    if (script.quit()) break;

    // The newest picture of the view into the texture.
    if (auto img = view->latest(); img && img != shown) {
      glBindTexture(GL_TEXTURE_2D, texture);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, img->width, img->height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                   img->rgb.data());
      shown = img;
      render_seconds += img->render_seconds;
      tex_w = img->width;
      tex_h = img->height;
      ++uploads;
    }

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    if (!shortcuts(panel)) break;
    const ImVec2 size = ImGui::GetIO().DisplaySize;

    // The control panel on the right.
    ImGui::SetNextWindowPos(ImVec2(size.x - kPanelWidth, 0));
    ImGui::SetNextWindowSize(ImVec2(kPanelWidth, size.y));
    ImGui::Begin("rbcflow", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    panel.drawControls();
    ImGui::End();

    // The view and, under it, the live plots.
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(size.x - kPanelWidth, size.y));
    // No background of its own: the clear colour is it, and llvmpipe, whose time per frame
    // grows with the pixels it fills, shades each pixel once less.
    ImGui::Begin("view", nullptr,
                 ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                     ImGuiWindowFlags_NoBringToFrontOnFocus | ImGuiWindowFlags_NoBackground);
    const float avail = ImGui::GetContentRegionAvail().x;
    if (tex_w > 0) {
      const float h = avail * float(tex_h) / float(tex_w);
      // Rows come bottom-up from the renderer: flip v.
      ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(texture)),
                   ImVec2(avail, h), ImVec2(0, 1), ImVec2(1, 0));
    } else {
      ImGui::TextUnformatted(view->error().empty() ? "drawing the first frame ..."
                                                   : view->error().c_str());
    }
    const float plot_h = std::max(ImGui::GetContentRegionAvail().y - 8, 120.0f);
    panel.drawPlots(avail, plot_h);
    ImGui::End();
    // Render the view at the width it is shown, once it settles.
    if (ViewStyle st = view->style(); std::abs(st.width - int(avail)) > 16 && avail > 64) {
      st.width = int(avail) / 2 * 2;
      view->setStyle(st);
    }

    ImGui::Render();
    int fb_w = 0, fb_h = 0;
    glfwGetFramebufferSize(window, &fb_w, &fb_h);
    glViewport(0, 0, fb_w, fb_h);
    glClearColor(0.94f, 0.94f, 0.94f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (const fs::path png = panel.takeScreenshotRequest(); !png.empty())
      panel.screenshotDone(png, writeScreenshot(png, fb_w, fb_h));
    glfwSwapBuffers(window);
    ++frames;

    // At most 60 frames/s, so that the window leaves the cores to the solver.
    const double spent = secondsSince(frame_start);
    frame_seconds += spent;
    if (spent < kFramePeriod)
      std::this_thread::sleep_for(std::chrono::duration<double>(kFramePeriod - spent));
  }

  const double wall = secondsSince(start);
  const Published& last = *worker.latest();
  // What the session cost, for the frame-rate figures of docs/gui.md.
  const auto per = [](double total, std::uint64_t n) {
    return 1e3 * total / std::max<double>(n, 1);
  };
  std::fprintf(stderr,
               "rbcflow gui: %llu window frames in %.1f s (%.1f frames/s, %.1f ms of work each), "
               "%llu view updates (%.1f/s, %.0f ms each to draw), t = %.3g s, step %llu\n",
               static_cast<unsigned long long>(frames), wall, frames / std::max(wall, 1e-9),
               per(frame_seconds, frames), static_cast<unsigned long long>(uploads),
               uploads / std::max(wall, 1e-9), per(render_seconds, uploads), last.frame.t,
               static_cast<unsigned long long>(last.frame.step));
  glDeleteTextures(1, &texture);
  return code;
}

}  // namespace

int runGui(const GuiSession& s) {
  glfwSetErrorCallback(onGlfwError);
  if (!glfwInit()) {
    std::fprintf(stderr,
                 "rbcflow gui: cannot open a window: %s\n"
                 "Without a screen, run it under a virtual X server:\n"
                 "  xvfb-run -a -s '-screen 0 %dx%dx24' rbcflow gui SCENE\n",
                 g_glfw_error.c_str(), s.width, s.height);
    return 1;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  const std::string title = "rbcflow gui: " + s.scene.name;
  GLFWwindow* window = glfwCreateWindow(s.width, s.height, title.c_str(), nullptr, nullptr);
  if (!window) {
    std::fprintf(stderr, "rbcflow gui: cannot create an OpenGL 3.3 window: %s\n",
                 g_glfw_error.c_str());
    glfwTerminate();
    return 1;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the user's folder
  ImGui::StyleColorsLight();
  glfwSetKeyCallback(window, onKey);  // before ImGui's, which calls it after its own
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  int code = 1;
  try {
    code = session(s, window);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rbcflow gui: error: %s\n", e.what());
  }

  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return code;
}

}  // namespace rbcflow::app
