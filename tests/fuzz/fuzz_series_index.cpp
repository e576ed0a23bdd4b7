// libFuzzer target: a ParaView series index (series.pvd), read as `rbcflow render`, the report
// and a restart read it.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "solver/io/series_index.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)rbcflow::parseSeriesIndex(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
