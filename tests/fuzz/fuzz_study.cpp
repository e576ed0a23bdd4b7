// libFuzzer target: a study file (assets/studies/*.toml), read as `rbcflow sweep` reads it.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "app/studies/study.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/rbcflow_fuzz_study_" + std::to_string(getpid()) + ".toml";
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  const rbcflow::StudyResult r = rbcflow::parseStudyFile(path);
  for (const rbcflow::SceneError& e : r.errors) (void)e.format();
  return 0;
}
