// The particle field table and field lists (solver/model/fields.hpp).
#include "solver/model/fields.hpp"

namespace rbcflow {

const std::vector<FieldInfo>& particleFields() {
  static const std::vector<FieldInfo> table = {
      {"kind", "-", 1, "0 plasma, 1 cytoplasm, 2 membrane, 3 wall"},
      {"cell", "-", 1, "cell of a membrane node or cytoplasm particle, -1 otherwise"},
      {"velocity", "m/s", 2, "particle velocity"},
      {"speed", "m/s", 1, "magnitude of the velocity"},
      {"pressure", "Pa", 1, "pressure from the equation of state"},
      {"density", "kg/m^3", 1, "SPH density"},
      {"density_deviation", "-", 1, "rho / rho0 - 1"},
  };
  return table;
}

const FieldInfo* findParticleField(std::string_view name) {
  for (const FieldInfo& f : particleFields())
    if (f.name == name) return &f;
  return nullptr;
}

std::vector<std::string> splitFieldList(std::string_view list) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    std::size_t end = list.find(',', start);
    if (end == std::string_view::npos) end = list.size();
    std::string_view name = list.substr(start, end - start);
    while (!name.empty() && name.front() == ' ') name.remove_prefix(1);
    while (!name.empty() && name.back() == ' ') name.remove_suffix(1);
    if (!name.empty()) out.emplace_back(name);
    start = end + 1;
  }
  return out;
}

}  // namespace rbcflow
