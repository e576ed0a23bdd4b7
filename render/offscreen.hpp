// An OpenGL context with no window system, for off-screen frames and plots.
//
// Debian's VTK 9.1 is built for X only, so the context is our own: EGL on Mesa's surfaceless
// platform (llvmpipe without a GPU), OpenGL 3.2 compatibility, made current on the thread that
// creates it. A vtkGenericOpenGLRenderWindow draws into it; VTK renders into its own framebuffer
// objects, so no surface is needed. Each OffscreenContext owns one context and one window: make
// and use it on one thread (e.g. the output writer's), and render only there.
#pragma once

#include <vtkSmartPointer.h>

#include <stdexcept>
#include <string>

class vtkImageData;
class vtkRenderWindow;

namespace rbcflow::render {

// No OpenGL context could be made; what() names the EGL step that failed and why.
class OffscreenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class OffscreenContext {
 public:
  // Create the context and its window and make them current on the calling thread.
  // Throws OffscreenError.
  OffscreenContext();
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  // The window drawing into this context; it makes the context current whenever VTK asks.
  vtkRenderWindow* window() const;

  // Render the window and read its picture back as an RGB image.
  vtkSmartPointer<vtkImageData> renderImage();

  // GL_RENDERER of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& rendererName() const { return renderer_; }

 private:
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  vtkSmartPointer<vtkRenderWindow> window_;
  std::string renderer_;
};

}  // namespace rbcflow::render
