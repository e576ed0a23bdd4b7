// An OpenGL context for off-screen frames and plots, from one of two backends:
//
//   egl  EGL on Mesa's surfaceless platform (llvmpipe; no X server, no GPU), OpenGL 3.2
//        compatibility, wrapped by a vtkGenericOpenGLRenderWindow. Debian's VTK 9.1 is built for
//        X only, so this context is our own.
//   glx  VTK's own X window class (vtkXOpenGLRenderWindow) on the X display in $DISPLAY (a real
//        X server, or Xvfb / xvfb-run), never mapped.
//
// Either way VTK renders into its own framebuffer objects. RBCFLOW_GL=auto|egl|glx chooses
// (auto, the default: egl, then glx if $DISPLAY is set). Each OffscreenContext owns one context
// and one window: make and use it on one thread (e.g. the output writer's), and render only there.
#pragma once

#include <vtkSmartPointer.h>

#include <memory>
#include <stdexcept>
#include <string>

class vtkImageData;
class vtkRenderWindow;

namespace rbcflow::render {

namespace detail {
class OffscreenBackend;  // one backend's context and window (offscreen_backend.hpp)
}

// No OpenGL context could be made; what() names every backend tried, the step that failed and why.
class OffscreenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class GlChoice { Auto, Egl, Glx };

// RBCFLOW_GL: unset or empty is auto. Throws OffscreenError naming the variable and its value.
GlChoice glChoiceFromEnvironment();

class OffscreenContext {
 public:
  // Create the context and its window and make them current on the calling thread.
  // Throws OffscreenError.
  explicit OffscreenContext(GlChoice choice = glChoiceFromEnvironment());
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  // The window drawing into this context; it makes the context current whenever VTK asks.
  vtkRenderWindow* window() const;

  // Render the window and read its picture back as an RGB image.
  vtkSmartPointer<vtkImageData> renderImage();

  // The backend that made the context: "egl" or "glx".
  const std::string& backend() const { return backend_; }
  // GL_RENDERER of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& rendererName() const { return renderer_; }
  // Both, for logs: "egl, llvmpipe (LLVM 15.0.6, 256 bits)".
  std::string describe() const { return backend_ + ", " + renderer_; }


 private:
  std::unique_ptr<detail::OffscreenBackend> impl_;
  std::string backend_;
  std::string renderer_;
};

}  // namespace rbcflow::render
