#include "app/run/movie.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/base/file_io.hpp"

extern char** environ;

namespace rbcflow::app {

namespace fs = std::filesystem;

namespace {
std::string frameName(std::size_t k) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06zu.png", k);
  return name;
}
}  // namespace

fs::path encodeMovie(const fs::path& dir, int fps) {
  const fs::path frames = dir / "frames";
  if (!fs::exists(frames / "frame_000000.png"))
    throw std::runtime_error(frames.string() + ": no frames (frame_000000.png missing); render "
                             "them with rbcflow run --frames or rbcflow render " + dir.string());
  // ffmpeg reads frame_%06d.png up to the first missing number and ends the movie there without
  // a word: a gap (a frame deleted or never rendered) is an error that names it.
  std::size_t contiguous = 0, numbered = 0;
  std::error_code ec;
  while (fs::exists(frames / frameName(contiguous), ec)) ++contiguous;
  for (const auto& e : fs::directory_iterator(frames, ec)) {
    const std::string n = e.path().filename().string();
    numbered += n.size() == 16 && n.rfind("frame_", 0) == 0 && n.substr(12) == ".png" &&
                n.find_first_not_of("0123456789", 6) == 12;
  }
  if (numbered > contiguous)
    throw std::runtime_error((frames / frameName(contiguous)).string() + ": missing, and " +
                             std::to_string(numbered - contiguous) + " frame(s) after it would be "
                             "left out of the movie; render every frame again with rbcflow "
                             "render " + dir.string());
  const fs::path movie = dir / "movie.mp4";
  const std::string part = movie.string() + ".part";
  // H.264 in yuv420p (what every player takes) needs even frame sizes: pad by one pixel if odd.
  std::vector<std::string> args = {
      "ffmpeg", "-nostdin", "-y", "-loglevel", "error", "-framerate", std::to_string(fps),
      "-i", (frames / "frame_%06d.png").string(), "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
      "-c:v", "libx264", "-pix_fmt", "yuv420p", "-f", "mp4", part};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int err = posix_spawnp(&pid, "ffmpeg", nullptr, nullptr, argv.data(), environ);
  if (err == ENOENT)
    throw std::runtime_error("ffmpeg: not found on PATH; install it (apt-get install ffmpeg) to "
                             "encode " + movie.string());
  if (err != 0) throw std::runtime_error(std::string("ffmpeg: cannot start (") + std::strerror(err) + ")");
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::error_code ec;
    fs::remove(part, ec);
    throw std::runtime_error("ffmpeg: failed to encode " + movie.string() + " from " +
                             frames.string() + " (exit status " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
  renameIntoPlace(part, movie);
  return movie;
}

}  // namespace rbcflow::app
