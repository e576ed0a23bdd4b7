// The backends behind OffscreenContext (offscreen.hpp). Each makes its context current on the
// calling thread, owns the VTK window drawing into it, and releases both when destroyed.
#pragma once

#include <memory>
#include <string>

class vtkRenderWindow;

namespace rbcflow::render::detail {

class OffscreenBackend {
 public:
  virtual ~OffscreenBackend() = default;
  virtual vtkRenderWindow* window() const = 0;
  // GL_RENDERER, read while the context was current at creation.
  const std::string& renderer() const { return renderer_; }

 protected:
  std::string renderer_;
};

// Each throws OffscreenError naming the step that failed and why (without the common prefix).
std::unique_ptr<OffscreenBackend> makeEglBackend();  // offscreen.cpp
std::unique_ptr<OffscreenBackend> makeGlxBackend();  // offscreen_glx.cpp

}  // namespace rbcflow::render::detail
