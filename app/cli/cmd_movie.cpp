// rbcflow movie: encode a run folder's PNG frames into movie.mp4.
#include <cstdio>
#include <filesystem>

#include "app/cli/commands.hpp"
#include "app/run/movie.hpp"
#include "solver/scene/scene_parse.hpp"

namespace rbcflow::app {

int movieCommand(const MovieOptions& o) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(o.dir)) {
    std::fprintf(stderr, "rbcflow: %s: no such output folder\n", o.dir.c_str());
    return kExitBadInput;
  }
  // Frames per second: the option, else the run's render.fps, else the default.
  int fps = o.fps;
  if (fps <= 0) {
    const ParseResult r = parseSceneFile((fs::path(o.dir) / "scene.resolved.toml").string());
    fps = r.spec ? r.spec->render_fps : SceneSpec{}.render_fps;
  }
  const fs::path movie = encodeMovie(o.dir, fps);
  std::fprintf(stderr, "rbcflow: wrote %s (%d frames/s)\n", movie.c_str(), fps);
  return kExitOk;
}

}  // namespace rbcflow::app
