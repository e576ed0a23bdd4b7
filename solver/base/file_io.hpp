// Files written under a temporary name: they take their final name only when complete.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace rbcflow {

// The largest scene or study file read (a scene is a few kB): /dev/zero or a wrong file is refused
// instead of read until memory runs out.
constexpr std::size_t kMaxTextFileBytes = 4 << 20;

// Read a regular file of at most `max_bytes` into `text`; false with the reason in `error`.
inline bool readTextFile(const std::filesystem::path& path, std::size_t max_bytes, std::string& text,
                         std::string& error) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    error = std::generic_category().message(ENOENT);
    return false;
  }
  if (!std::filesystem::is_regular_file(status)) {
    error = std::filesystem::is_directory(status) ? std::generic_category().message(EISDIR)
                                                   : "not a regular file (a device or a pipe?)";
    return false;
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > max_bytes) {
    error = ec ? ec.message() : "larger than " + std::to_string(max_bytes >> 20) + " MB";
    return false;
  }
  std::ifstream f(path, std::ios::binary);
  text.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  if (f.bad()) {
    error = "read error";
    return false;
  }
  return true;
}

// Rename the complete `part` to `path`; throws std::runtime_error naming `path` when it cannot.
inline void renameIntoPlace(const std::filesystem::path& part, const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::rename(part, path, ec);
  if (ec)
    throw std::runtime_error(path.string() + ": cannot rename from .part (" + ec.message() + ")");
}

// Write `text` to `path` via `path`.part and a rename; throws std::runtime_error naming the file.
inline void writeTextAtomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path part = path.string() + ".part";
  {
    std::ofstream f(part);
    f << text;
    if (!f) throw std::runtime_error(part.string() + ": cannot write");
  }
  renameIntoPlace(part, path);
}

// Copy `from` to `to` via `to`.part, fsync it, then rename it into place, so that `to` is either
// the previous copy or the complete new one, also after a power cut. Throws std::runtime_error.
inline void copyFileDurably(const std::filesystem::path& from, const std::filesystem::path& to) {
  const std::filesystem::path part = to.string() + ".part";
  std::error_code ec;
  std::filesystem::copy_file(from, part, std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) throw std::runtime_error(part.string() + ": cannot copy " + from.string() + " (" +
                                   ec.message() + ")");
  const int fd = ::open(part.c_str(), O_RDONLY);
  const bool synced = fd >= 0 && ::fsync(fd) == 0;
  if (fd >= 0) ::close(fd);
  if (!synced) throw std::runtime_error(part.string() + ": cannot sync to disk");
  renameIntoPlace(part, to);
  // The rename itself is durable once the folder is synced.
  const std::filesystem::path dir = to.has_parent_path() ? to.parent_path() : ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace rbcflow
