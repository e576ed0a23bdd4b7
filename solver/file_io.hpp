// Files written under a temporary name: they take their final name only when complete.
#pragma once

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

}  // namespace rbcflow
