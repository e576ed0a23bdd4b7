// rbcflow movie: PNG frames into an H.264 .mp4 through ffmpeg (output issue, item 5).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <vtkImageData.h>
#include <vtkPNGWriter.h>
#include <vtkSmartPointer.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const std::string kBin = RBCFLOW_BINARY;

// `rbcflow args` with its stderr in `log`; the exit code.
int run(const std::string& args, const fs::path& log, const std::string& env = "") {
  const int status = std::system((env + " " + kBin + " " + args + " 2>" + log.string() + " >/dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string text(const fs::path& file) {
  std::ifstream f(file);
  return {std::istreambuf_iterator<char>(f), {}};
}

// A run folder with `n` 65 x 33 frames (odd sizes: the encoder must pad them).
fs::path folderWithFrames(const std::string& name, int n) {
  const fs::path dir = fs::temp_directory_path() / ("rbcflow_movie_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir / "frames");
  for (int k = 0; k < n; ++k) {
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(65, 33, 1);
    image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    auto* p = static_cast<unsigned char*>(image->GetScalarPointer());
    for (int i = 0; i < 65 * 33 * 3; ++i) p[i] = static_cast<unsigned char>((i + 20 * k) % 256);
    char name_k[32];
    std::snprintf(name_k, sizeof name_k, "frame_%06d.png", k);
    auto writer = vtkSmartPointer<vtkPNGWriter>::New();
    writer->SetInputData(image);
    writer->SetFileName((dir / "frames" / name_k).c_str());
    writer->Write();
  }
  return dir;
}

}  // namespace

TEST(Movie, EncodesTheFramesIntoAnMp4) {
  const fs::path dir = folderWithFrames("ok", 6);
  ASSERT_EQ(run("movie " + dir.string() + " --fps 12", dir / "log"), 0) << text(dir / "log");
  ASSERT_TRUE(fs::exists(dir / "movie.mp4"));
  EXPECT_FALSE(fs::exists(dir / "movie.mp4.part"));
  // An ISO media file: the 'ftyp' box opens it.
  EXPECT_EQ(text(dir / "movie.mp4").substr(4, 4), "ftyp");
}

TEST(Movie, MissingFfmpegIsAClearError) {
  const fs::path dir = folderWithFrames("noffmpeg", 2);
  EXPECT_EQ(run("movie " + dir.string(), dir / "log", "PATH=/nonexistent"), 1);
  EXPECT_NE(text(dir / "log").find("ffmpeg: not found"), std::string::npos) << text(dir / "log");
  EXPECT_FALSE(fs::exists(dir / "movie.mp4"));
}

TEST(Movie, AFolderWithoutFramesIsNamed) {
  const fs::path dir = folderWithFrames("empty", 0);
  EXPECT_EQ(run("movie " + dir.string(), dir / "log"), 1);
  EXPECT_NE(text(dir / "log").find((dir / "frames").string() + ": no frames"), std::string::npos)
      << text(dir / "log");
  EXPECT_EQ(run("movie /nonexistent/run", dir / "log2"), 2);
}

// A gap in the frame numbers (ffmpeg would end the movie there without a word) is an error that
// names the missing frame and how many would be lost; nothing is written.
TEST(Movie, AGapInTheFramesIsNamedNotSkipped) {
  const fs::path dir = folderWithFrames("gap", 6);
  fs::remove(dir / "frames" / "frame_000003.png");
  EXPECT_EQ(run("movie " + dir.string(), dir / "log"), 1);
  EXPECT_NE(text(dir / "log").find((dir / "frames" / "frame_000003.png").string() +
                                   ": missing, and 2 frame(s) after it"),
            std::string::npos) << text(dir / "log");
  EXPECT_FALSE(fs::exists(dir / "movie.mp4"));
}
