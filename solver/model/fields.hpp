// The per-particle fields a run can write or colour by: one table of names, units and meanings
// that the scene checker (output.fields, render.color_by), the writers, `--color-by` and the
// window's menu all read.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace rbcflow {

// A per-particle field a writer can export or a renderer can colour by. The table is the single
// source of field names: scene keys (output.fields), `--color-by` and the GUI menu use it.
struct FieldInfo {
  std::string_view name;  // e.g. "pressure"
  std::string_view unit;  // SI unit, "-" for dimensionless
  int components;         // 1 (scalar) or 2 (vector)
  std::string_view doc;
};
const std::vector<FieldInfo>& particleFields();
// The entry called `name`, or nullptr.
const FieldInfo* findParticleField(std::string_view name);
// The names of a comma-separated list ("velocity, pressure"), blanks trimmed, empty names dropped.
std::vector<std::string> splitFieldList(std::string_view list);

}  // namespace rbcflow
