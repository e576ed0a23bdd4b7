// Files written under a temporary name: they take their final name only when complete.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace rbcflow {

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
}

}  // namespace rbcflow
