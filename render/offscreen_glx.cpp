// The GLX backend of OffscreenContext (see offscreen.hpp): VTK's own X window class on the display
// in $DISPLAY (a real X server, or Xvfb), rendering off-screen into VTK's framebuffers. The X
// window is created but never mapped.
#include <GL/glx.h>
#include <vtkObjectFactory.h>
#include <vtkXOpenGLRenderWindow.h>

#include <cstdlib>
#include <string>

#include "render/offscreen.hpp"
#include "render/offscreen_backend.hpp"

namespace rbcflow::render {

namespace {

// VTK's X window, with its "OpenGL initialised" flag readable: a GLEW or version failure is only
// printed by VTK, so the backend checks the flag to turn it into an OffscreenError.
class GlxRenderWindow : public vtkXOpenGLRenderWindow {
 public:
  static GlxRenderWindow* New();
  vtkTypeMacro(GlxRenderWindow, vtkXOpenGLRenderWindow);
  bool initialized() const { return this->Initialized; }
};
vtkStandardNewMacro(GlxRenderWindow);

// Our own connection to the X server, handed to the window: VTK aborts the process when it cannot
// open a display or finds GLX older than 1.3, so both are checked here first.
class GlxBackend : public detail::OffscreenBackend {
 public:
  GlxBackend() {
    const char* name = std::getenv("DISPLAY");
    const std::string where = std::string("DISPLAY=") + (name && *name ? name : "(unset)");
    display_ = XOpenDisplay(nullptr);
    if (!display_) throw OffscreenError("XOpenDisplay failed: no X server at " + where);

    // GLX 1.3 and a double-buffered RGBA8 window config with depth, as VTK asks for.
    int error_base = 0, event_base = 0, major = 0, minor = 0;
    if (!glXQueryExtension(display_, &error_base, &event_base) ||
        !glXQueryVersion(display_, &major, &minor))
      fail("the X server at " + where + " has no GLX extension");
    if (major < 1 || (major == 1 && minor < 3))
      fail("the X server at " + where + " has GLX " + std::to_string(major) + "." +
           std::to_string(minor) + ", 1.3 is needed");
    // clang-format off
    const int attribs[] = {
        GLX_X_RENDERABLE, True, GLX_DRAWABLE_TYPE, GLX_WINDOW_BIT, GLX_RENDER_TYPE, GLX_RGBA_BIT,
        GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE, 8, GLX_DEPTH_SIZE, 24,
        GLX_DOUBLEBUFFER, True,
        None};
    // clang-format on
    int n = 0;
    GLXFBConfig* configs = glXChooseFBConfig(display_, DefaultScreen(display_), attribs, &n);
    if (configs) XFree(configs);
    if (n < 1) fail("glXChooseFBConfig (RGBA8, depth 24, double-buffered) found no config at " + where);

    // VTK creates the X window and its context, loads GL and makes the context current.
    window_ = vtkSmartPointer<GlxRenderWindow>::New();
    window_->SetDisplayId(display_);
    window_->SetOffScreenRendering(true);
    window_->SetMultiSamples(8);
    window_->Initialize();
    if (!window_->initialized())
      fail("VTK could not initialise OpenGL 3.2 on the GLX context at " + where);
    window_->MakeCurrent();
    renderer_ = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  }

  ~GlxBackend() override { release(); }

  vtkRenderWindow* window() const override { return window_; }

 private:
  // The window and its context go first, then our display connection (VTK does not own it).
  void release() {
    if (window_) window_->Finalize();
    window_ = nullptr;
    if (display_) XCloseDisplay(display_);
    display_ = nullptr;
  }
  [[noreturn]] void fail(const std::string& reason) {
    release();
    throw OffscreenError(reason);
  }

  Display* display_ = nullptr;
  vtkSmartPointer<GlxRenderWindow> window_;
};

}  // namespace

namespace detail {
std::unique_ptr<OffscreenBackend> makeGlxBackend() {
  return std::make_unique<GlxBackend>();
}
}  // namespace detail

}  // namespace rbcflow::render
