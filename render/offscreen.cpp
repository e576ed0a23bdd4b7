// Backend choice, the EGL surfaceless backend and the VTK window that draws into it (see
// offscreen.hpp; the GLX backend is in offscreen_glx.cpp).
#include "render/offscreen.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkObjectFactory.h>
#include <vtkWindowToImageFilter.h>
#include <vtk_glew.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "render/offscreen_backend.hpp"

namespace rbcflow::render {

namespace {

std::string eglFailure(const char* step) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04X", unsigned(eglGetError()));
  return std::string(step) + " failed (EGL error " + code + ")";
}

// A generic VTK window bound to one EGL context. VTK's own initialisation calls glewInit(),
// which loads the GL entry points and then fails on its GLX part because there is no X display;
// VTK would report that and retry on every render. This window does the same initialisation but
// accepts that GLX failure, so VTK's state (Initialized, line-width limit) is set once.
class EglRenderWindow : public vtkGenericOpenGLRenderWindow {
 public:
  static EglRenderWindow* New();
  vtkTypeMacro(EglRenderWindow, vtkGenericOpenGLRenderWindow);

  void bind(EGLDisplay display, EGLContext context) {
    display_ = display;
    context_ = context;
  }

  // The context follows the window: current on the calling thread whenever VTK asks.
  void MakeCurrent() override {
    if (eglGetCurrentContext() != context_)
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_);
  }
  bool IsCurrent() override { return eglGetCurrentContext() == context_; }

  // Load the GL entry points once; GLEW's GLX step has no display to talk to (see above).
  void OpenGLInitContext() override {
    if (!this->Initialized) {
      const GLenum result = glewInit();
      if ((result != GLEW_OK && result != GLEW_ERROR_NO_GLX_DISPLAY) || !GLEW_VERSION_3_2) {
        init_error_ = "GLEW could not load OpenGL 3.2 entry points (" +
                      std::string(reinterpret_cast<const char*>(glewGetErrorString(result))) + ")";
        return;
      }
      this->GlewInitValid = true;
      this->Initialized = true;
      // The hardware line-width limit, as vtkOpenGLRenderWindow queries it.
      GLfloat range[2] = {1, 1};
      glGetFloatv(this->LineSmoothing ? GL_SMOOTH_LINE_WIDTH_RANGE : GL_ALIASED_LINE_WIDTH_RANGE,
                  range);
      this->MaximumHardwareLineWidth = glGetError() == GL_NO_ERROR ? range[1] : 1.0f;
    }
    Superclass::OpenGLInitContext();  // only marks the context creation time now
  }

  const std::string& initError() const { return init_error_; }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string init_error_;
};
vtkStandardNewMacro(EglRenderWindow);

// The EGL context on Mesa's surfaceless platform, current with no surface, and its window.
class EglBackend : public detail::OffscreenBackend {
 public:
  EglBackend() {
    // Mesa's surfaceless platform: rendering with no window system and no GPU (llvmpipe).
    auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_display) throw OffscreenError("EGL has no eglGetPlatformDisplayEXT");
    EGLDisplay display = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor))
      throw OffscreenError(eglFailure("eglInitialize on EGL_PLATFORM_SURFACELESS_MESA") +
                           "; is Mesa's EGL (libegl-mesa0) installed?");

    // An RGBA8 pbuffer-capable config with depth, for the desktop OpenGL API.
    // clang-format off
    const EGLint config_attribs[] = {
        EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
        EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
        EGL_DEPTH_SIZE, 24,
        EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
        EGL_NONE};
    // clang-format on
    EGLConfig config;
    EGLint n = 0;
    if (!eglChooseConfig(display, config_attribs, &config, 1, &n) || n < 1)
      throw OffscreenError(eglFailure("eglChooseConfig (RGBA8, depth 24, OpenGL)"));
    if (!eglBindAPI(EGL_OPENGL_API)) throw OffscreenError(eglFailure("eglBindAPI(OpenGL)"));

    // OpenGL 3.2 compatibility profile, what VTK 9.1's shaders need; current with no surface.
    // clang-format off
    const EGLint context_attribs[] = {
        EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 2,
        EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT,
        EGL_NONE};
    // clang-format on
    EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
    if (context == EGL_NO_CONTEXT)
      throw OffscreenError(eglFailure("eglCreateContext (OpenGL 3.2 compatibility)"));
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      const std::string msg = eglFailure("eglMakeCurrent without a surface");
      eglDestroyContext(display, context);
      throw OffscreenError(msg);
    }
    display_ = display;
    context_ = context;

    // The VTK window: it never creates a context of its own and renders into VTK's framebuffers.
    auto window = vtkSmartPointer<EglRenderWindow>::New();
    window->bind(display, context);
    window->SetOwnContext(false);
    window->SetOffScreenRendering(true);
    window->SetReadyForRendering(true);
    window->SetMultiSamples(8);
    window->InitializeFromCurrentContext();
    if (const std::string error = window->initError(); !error.empty()) {
      window = nullptr;
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
      throw OffscreenError(error);
    }
    renderer_ = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    window_ = window;
  }

  ~EglBackend() override {
    // VTK frees its GL resources while the context is still current, then the context goes.
    window_->Finalize();
    window_ = nullptr;
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    // The display stays initialised: EGL shares it between every context of the process.
  }

  vtkRenderWindow* window() const override { return window_; }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  vtkSmartPointer<EglRenderWindow> window_;
};

const char* choiceName(GlChoice c) {
  switch (c) {
    case GlChoice::Egl: return "egl";
    case GlChoice::Glx: return "glx";
    default: return "auto";
  }
}

}  // namespace

namespace detail {
std::unique_ptr<OffscreenBackend> makeEglBackend() {
  return std::make_unique<EglBackend>();
}
}  // namespace detail

GlChoice glChoiceFromEnvironment() {
  const char* v = std::getenv("RBCFLOW_GL");
  const std::string value = v ? v : "";
  if (value.empty() || value == "auto") return GlChoice::Auto;
  if (value == "egl") return GlChoice::Egl;
  if (value == "glx") return GlChoice::Glx;
  throw OffscreenError("RBCFLOW_GL=" + value + ": unknown OpenGL backend; use auto, egl or glx");
}

OffscreenContext::OffscreenContext(GlChoice choice) {
  // Each backend the choice allows, in order, until one makes a context; every failure is kept
  // for the message. auto tries glx only where an X display is named.
  std::vector<std::string> failures;
  const char* x_display = std::getenv("DISPLAY");
  const bool has_display = x_display && *x_display;
  if (choice != GlChoice::Glx) try {
      impl_ = detail::makeEglBackend();
      backend_ = "egl";
    } catch (const OffscreenError& e) {
      failures.push_back(std::string("egl: ") + e.what());
    }
  if (!impl_ && choice != GlChoice::Egl) {
    if (choice == GlChoice::Auto && !has_display) {
      failures.push_back("glx: not tried, $DISPLAY is not set");
    } else try {
        impl_ = detail::makeGlxBackend();
        backend_ = "glx";
      } catch (const OffscreenError& e) {
        failures.push_back(std::string("glx: ") + e.what());
      }
  }
  if (!impl_) {
    std::string msg = std::string("no off-screen OpenGL context (RBCFLOW_GL=") +
                      choiceName(choice) + "):";
    for (const std::string& f : failures) msg += " " + f + ";";
    msg += " without a GPU or X server, run under Xvfb: RBCFLOW_GL=glx xvfb-run -a rbcflow ...";
    throw OffscreenError(msg);
  }
  renderer_ = impl_->renderer();
}

OffscreenContext::~OffscreenContext() = default;

vtkRenderWindow* OffscreenContext::window() const {
  return impl_->window();
}

vtkSmartPointer<vtkImageData> OffscreenContext::renderImage() {
  vtkRenderWindow* window = impl_->window();
  window->Render();
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->DeepCopy(grab->GetOutput());
  return image;
}

}  // namespace rbcflow::render
