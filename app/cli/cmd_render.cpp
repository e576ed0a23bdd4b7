// rbcflow render: PNG frames re-rendered from a run's saved .vtp series.
#include <vtkPolyData.h>

#include <cstdio>
#include <filesystem>

#include "app/cli/commands.hpp"
#include "render/frame_renderer.hpp"
#include "render/offscreen.hpp"
#include "render/vtp_series.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;

int renderCommand(const RenderOptions& o) {
  // Arguments first, so a wrong command line fails before anything is read or created.
  render::FrameStyle style;
  style.width = o.width;
  style.height = o.height;
  style.color_by = o.color_by;
  if (!o.color_by.empty())
    if (const std::string e = render::checkColorBy(o.color_by); !e.empty()) {
      std::fprintf(stderr, "rbcflow render: --color-by: %s\n", e.c_str());
      return kExitBadInput;
    }
  const fs::path out = o.out;
  std::error_code ec;
  if (!fs::is_directory(out, ec)) {
    std::fprintf(stderr, "rbcflow render: %s: no such output folder\n", out.c_str());
    return kExitBadInput;
  }

  // The series index and the frames to draw: all, or the one --frame names.
  const fs::path index = out / "series.pvd";
  const auto entries = render::readSeriesIndex(index);
  if (!entries) {
    std::fprintf(stderr, "rbcflow render: %s: cannot open the series index (no .vtp output?)\n",
                 index.c_str());
    return kExitFailure;
  }
  if (entries->empty()) {
    std::fprintf(stderr, "rbcflow render: %s: lists no frames (empty or damaged)\n", index.c_str());
    return kExitFailure;
  }
  std::size_t first = 0, last = entries->size();
  if (o.frame >= 0) {
    if (std::size_t(o.frame) >= entries->size()) {
      std::fprintf(stderr, "rbcflow render: --frame %d out of range: %s lists frames 0..%zu\n",
                   o.frame, index.c_str(), entries->size() - 1);
      return kExitBadInput;
    }
    first = std::size_t(o.frame);
    last = first + 1;
  }
  const fs::path frames = out / "frames";
  fs::create_directories(frames, ec);
  if (ec) {
    std::fprintf(stderr, "rbcflow render: %s: cannot create folder (%s)\n", frames.c_str(),
                 ec.message().c_str());
    return kExitFailure;
  }

  // One context and renderer for every frame; each PNG is named after its index in the series.
  render::OffscreenContext context;
  render::FrameRenderer renderer(context);
  for (std::size_t k = first; k < last; ++k) {
    const fs::path vtp = out / (*entries)[k].file;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06zu.png", k);
    vtkSmartPointer<vtkPolyData> frame = render::readFrameFile(vtp);
    try {
      renderer.writePng(frame, style, frames / name);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "rbcflow render: %s: %s\n", vtp.c_str(), e.what());
      return kExitBadInput;
    }
  }
  std::fprintf(stderr, "rbcflow render: %zu frame%s written to %s (OpenGL %s)\n", last - first,
               last - first == 1 ? "" : "s", frames.c_str(), context.describe().c_str());
  return kExitOk;
}

}  // namespace rbcflow::app
