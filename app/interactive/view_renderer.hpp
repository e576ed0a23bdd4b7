// ViewRenderer: the interactive window's picture of the simulation, drawn on a thread of its own.
//
// It follows a SimWorker's mailbox: each new snapshot is turned into polydata and rendered with
// the fixed look of the off-screen frames (render/frame_renderer.hpp, its own EGL context), and
// the RGB image is published into a mailbox of its own for the window to upload as a texture.
// The window never waits for a render and the worker never waits for either. While recording,
// every new image is also written as a PNG frame; stopping encodes them into a movie (ffmpeg).
// Without a GUI toolkit it is tested like the worker.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "app/interactive/sim_worker.hpp"

namespace rbcflow::app {

// What the view looks like: the image width (its height follows the domain) and the colouring.
struct ViewStyle {
  int width = 960;       // [px]
  std::string color_by;  // "": phase colours; else a field of particleFields()
  bool operator==(const ViewStyle&) const = default;
};

// One rendered picture: rows bottom-up (OpenGL order), 3 bytes per pixel.
struct ViewImage {
  std::uint64_t sequence = 0;  // the worker's Published it shows
  std::uint64_t build = 0;
  double t = 0;               // its simulated time [s]
  int width = 0, height = 0;  // [px]
  std::vector<unsigned char> rgb;
  double render_seconds = 0;  // what drawing it cost [s]
};

class ViewRenderer {
 public:
  // Starts the thread, which makes its GL context and renders the worker's latest snapshot.
  // Throws render::OffscreenError (from the thread) when no context can be made.
  explicit ViewRenderer(const SimWorker& worker, ViewStyle style = {});
  ~ViewRenderer();
  ViewRenderer(const ViewRenderer&) = delete;
  ViewRenderer& operator=(const ViewRenderer&) = delete;

  // A new look; the latest snapshot is drawn again with it.
  void setStyle(const ViewStyle& style);
  ViewStyle style() const;

  // The newest image (null until the first one), and the count of images drawn so far.
  std::shared_ptr<const ViewImage> latest() const;
  std::uint64_t rendered() const { return rendered_.load(); }
  // Why the last render failed ("" when it did not); the thread keeps following the worker.
  std::string error() const;

  // Recording: from now on every new image also goes to DIR/frames/frame_NNNNNN.png (the
  // folder's old frames are removed first). stopRecording() encodes DIR/movie.mp4 at `fps` on
  // the render thread; recordingStatus() then tells where it went or why it failed.
  void startRecording(const std::filesystem::path& dir);
  void stopRecording(int fps);
  bool recording() const;
  std::string recordingStatus() const;

 private:
  void loop();
  void record(const ViewImage& img);

  const SimWorker& worker_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  ViewStyle style_;
  bool style_changed_ = true;
  bool stop_ = false;
  std::shared_ptr<const ViewImage> image_;
  std::string error_;
  std::atomic<std::uint64_t> rendered_{0};

  // Recording state (under m_): the folder, frames written, an encode pending, its outcome.
  std::filesystem::path record_dir_;
  bool recording_ = false;
  int record_frames_ = 0;
  int encode_fps_ = 0;  // > 0: encode at the next turn of the loop
  std::string record_status_;

  std::thread thread_;
};

}  // namespace rbcflow::app
