// libFuzzer target: a checkpoint file (HDF5), read and validated as `rbcflow run --restart` does
// before it builds the scene. Every failure must be a std::runtime_error naming the file.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>

#include "solver/io/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/rbcflow_fuzz_ckpt_" + std::to_string(getpid()) + ".h5";
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  try {
    (void)rbcflow::readCheckpoint(path);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
