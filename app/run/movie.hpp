// Movies: PNG frames of a run folder encoded into an H.264 .mp4 by ffmpeg.
#pragma once

#include <filesystem>

namespace rbcflow::app {

// Encode DIR/frames/frame_NNNNNN.png (NNNNNN from 000000, consecutive) into DIR/movie.mp4 at
// `fps` frames per second, through a temporary name. Throws std::runtime_error naming the folder
// or the program when there are no frames, ffmpeg is missing, or it fails.
std::filesystem::path encodeMovie(const std::filesystem::path& dir, int fps);

}  // namespace rbcflow::app
