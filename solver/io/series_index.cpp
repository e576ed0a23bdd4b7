#include "solver/io/series_index.hpp"

#include <cmath>
#include <cstdlib>
#include <regex>

#include "solver/base/file_io.hpp"

namespace rbcflow {

std::vector<SeriesEntry> parseSeriesIndex(std::string_view text) {
  static const std::regex entry(R"re(<DataSet timestep="([^"]+)" part="0" file="([^"]+)"/>)re");
  std::vector<SeriesEntry> entries;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string line(text.substr(begin, end - begin));
    begin = end + 1;
    std::smatch m;
    if (!std::regex_search(line, m, entry)) continue;
    const std::string t = m[1].str();
    char* stop = nullptr;
    const double te = std::strtod(t.c_str(), &stop);
    if (stop && *stop == '\0' && std::isfinite(te)) entries.push_back({te, m[2].str()});
  }
  return entries;
}

std::optional<std::vector<SeriesEntry>> readSeriesIndex(const std::filesystem::path& index) {
  std::string text, error;
  if (!readTextFile(index, std::size_t(64) << 20, text, error)) return std::nullopt;
  return parseSeriesIndex(text);
}

}  // namespace rbcflow
