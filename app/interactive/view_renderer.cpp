#include "app/interactive/view_renderer.hpp"

#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkRenderWindow.h>
#include <vtkUnsignedCharArray.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <future>
#include <optional>

#include "app/run/movie.hpp"
#include "render/frame_renderer.hpp"
#include "render/offscreen.hpp"
#include "render/polydata.hpp"

namespace fs = std::filesystem;

namespace rbcflow::app {

namespace {

// How long the thread waits for a new snapshot before it looks at its own requests again.
constexpr std::chrono::milliseconds kPoll{20};

// The RGB bytes of a rendered picture, rows bottom-up as VTK keeps them.
ViewImage toViewImage(vtkImageData* image) {
  ViewImage out;
  int dims[3];
  image->GetDimensions(dims);
  out.width = dims[0];
  out.height = dims[1];
  auto* scalars = vtkUnsignedCharArray::SafeDownCast(image->GetPointData()->GetScalars());
  if (!scalars || scalars->GetNumberOfComponents() != 3)
    throw std::runtime_error("the renderer gave no RGB picture");
  out.rgb.resize(std::size_t(out.width) * out.height * 3);
  std::memcpy(out.rgb.data(), scalars->GetPointer(0), out.rgb.size());
  return out;
}

}  // namespace

ViewRenderer::ViewRenderer(const SimWorker& worker, ViewStyle style)
    : worker_(worker), style_(std::move(style)) {
  // The context is made on the thread that renders; its failure reaches the caller here.
  std::promise<void> ready;
  std::future<void> made = ready.get_future();
  thread_ = std::thread([this, &ready] {
    std::unique_ptr<render::OffscreenContext> context;
    std::unique_ptr<render::FrameRenderer> renderer;
    try {
      context = std::make_unique<render::OffscreenContext>();
      // Without multisampling: llvmpipe draws a frame about 4x faster (~50 instead of ~200 ms
      // at 1150 px for the default scene), which is what a live view needs; the saved frames
      // keep their 8 samples.
      context->window()->SetMultiSamples(0);
      renderer = std::make_unique<render::FrameRenderer>(*context);
    } catch (...) {
      ready.set_exception(std::current_exception());
      return;
    }
    ready.set_value();
    std::uint64_t shown = 0;     // the sequence of the last picture drawn
    std::uint64_t recorded = 0;  // and of the last one written as a frame
    for (;;) {
      // Our own requests first: stop, a new look, a movie to encode.
      ViewStyle style;
      bool redraw = false;
      int encode_fps = 0;
      fs::path encode_dir;
      {
        std::lock_guard lock(m_);
        if (stop_) return;
        style = style_;
        redraw = style_changed_;
        style_changed_ = false;
        std::swap(encode_fps, encode_fps_);
        encode_dir = record_dir_;
      }
      if (encode_fps > 0) {
        std::string status;
        try {
          status = "movie written: " + encodeMovie(encode_dir, encode_fps).string();
        } catch (const std::exception& e) {
          status = std::string("movie not written: ") + e.what();
        }
        std::lock_guard lock(m_);
        record_status_ = status;
      }

      // Then the worker's newest snapshot, waiting a little for one we have not drawn.
      const std::shared_ptr<const Published> pub =
          worker_.waitUntil([shown](const Published& p) { return p.sequence > shown; }, kPoll);
      if (pub->sequence == shown && !redraw) continue;

      // Draw it with the fixed look of the off-screen frames.
      try {
        const auto t0 = std::chrono::steady_clock::now();
        std::vector<std::string> fields;
        if (!style.color_by.empty()) fields.push_back(style.color_by);
        const vtkSmartPointer<vtkPolyData> pd = render::toPolyData(pub->frame, fields);
        render::FrameStyle look;
        look.width = style.width;
        look.color_by = style.color_by;
        const vtkSmartPointer<vtkImageData> image = renderer->render(pd, look);
        auto img = std::make_shared<ViewImage>(toViewImage(image));
        img->sequence = pub->sequence;
        img->build = pub->build;
        img->t = pub->frame.t;
        img->render_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        shown = pub->sequence;
        // A recording gets each snapshot once, however often it is redrawn.
        std::optional<fs::path> frame_png;
        {
          std::lock_guard lock(m_);
          image_ = img;
          error_.clear();
          if (recording_ && pub->sequence != recorded) {
            char name[32];
            std::snprintf(name, sizeof name, "frame_%06d.png", record_frames_++);
            frame_png = record_dir_ / "frames" / name;
          }
        }
        ++rendered_;
        if (frame_png) {
          recorded = pub->sequence;
          render::writePngAtomically(image, *frame_png);
        }
      } catch (const std::exception& e) {
        shown = pub->sequence;  // not retried until something changes
        std::lock_guard lock(m_);
        error_ = e.what();
        if (recording_) {
          recording_ = false;
          record_status_ = std::string("recording stopped: ") + e.what();
        }
      }
    }
  });
  try {
    made.get();
  } catch (...) {
    thread_.join();
    throw;
  }
}

ViewRenderer::~ViewRenderer() {
  {
    std::lock_guard lock(m_);
    stop_ = true;
  }
  thread_.join();
}

void ViewRenderer::setStyle(const ViewStyle& style) {
  std::lock_guard lock(m_);
  if (style == style_) return;
  style_ = style;
  style_changed_ = true;
}

ViewStyle ViewRenderer::style() const {
  std::lock_guard lock(m_);
  return style_;
}

std::shared_ptr<const ViewImage> ViewRenderer::latest() const {
  std::lock_guard lock(m_);
  return image_;
}

std::string ViewRenderer::error() const {
  std::lock_guard lock(m_);
  return error_;
}

void ViewRenderer::startRecording(const fs::path& dir) {
  // A fresh frames folder, so that the movie holds this recording only.
  std::error_code ec;
  fs::remove_all(dir / "frames", ec);
  fs::create_directories(dir / "frames", ec);
  std::lock_guard lock(m_);
  if (ec) {
    record_status_ =
        "recording not started: cannot create " + (dir / "frames").string() + ": " + ec.message();
    return;
  }
  record_dir_ = dir;
  record_frames_ = 0;
  recording_ = true;
  record_status_ = "recording into " + (dir / "frames").string();
}

void ViewRenderer::stopRecording(int fps) {
  std::lock_guard lock(m_);
  if (!recording_) return;
  recording_ = false;
  encode_fps_ = fps;
  record_status_ = "encoding " + std::to_string(record_frames_) + " frames ...";
}

bool ViewRenderer::recording() const {
  std::lock_guard lock(m_);
  return recording_;
}

std::string ViewRenderer::recordingStatus() const {
  std::lock_guard lock(m_);
  return record_status_;
}

}  // namespace rbcflow::app
