// Files written under a temporary name: they take their final name only when complete.
#pragma once

#include <filesystem>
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

}  // namespace rbcflow
