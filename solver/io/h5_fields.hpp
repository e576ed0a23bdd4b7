// Particle fields per output frame in HDF5 (fields.h5): /frames/frame_<step> groups holding
// position, kind, cell and the chosen fields of every particle, each with its unit; t and step as
// attributes; the resolved scene as the root attribute "scene". Written under a temporary name
// and renamed when closed.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "solver/io/snapshot.hpp"

namespace rbcflow {

class FieldsFile {
 public:
  // A new file, or with `first_new_step` a continuation of an existing complete `path` keeping
  // only its frames before that step (a restarted run). Throws std::runtime_error naming the file.
  FieldsFile(const std::string& path, const std::string& resolved_scene,
             std::vector<std::string> fields, std::optional<std::uint64_t> first_new_step = {});
  ~FieldsFile();
  FieldsFile(const FieldsFile&) = delete;
  FieldsFile& operator=(const FieldsFile&) = delete;

  void append(const FrameSnapshot& s);
  void close(const std::string& status);

  struct Impl;  // opaque: the HDF5 handles

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace rbcflow
