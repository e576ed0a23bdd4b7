// The scene parameter table: one entry per SceneSpec field, with its key path, type, unit, range,
// default, documentation, GUI flags and accessors. The parser, the range checks, the --set
// overrides, the resolved-scene writer and the scene reference in the docs are all driven by it,
// so adding a scene key means adding a SceneSpec field and one entry in scene_params.cpp.
//
// Key paths are dotted: "section.subsection.name", e.g. "domain.dx", "boundary.left.type". A
// section that is a TOML array of tables is written with "[]" in the table ("cells[].radius"), and
// with its element index where a particular element is meant, in positions and errors
// ("cells[2].radius"); the accessors take that element index, which fixed sections ignore.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "solver/scene/scene_spec.hpp"

namespace rbcflow {

// What kind of value a key holds. A Choice is a string from a fixed list (it maps to an enum).
enum class ParamType { Double, Int, Bool, String, Choice, Vec2 };

// A value of any ParamType. Int values are carried as int64 (TOML integers), Choices as strings.
using ParamValue = std::variant<double, std::int64_t, bool, std::string, Vec2>;

// Allowed interval of a Double or Int; a missing bound is unbounded.
struct ParamRange {
  std::optional<double> min;
  std::optional<double> max;
  bool min_inclusive = true;
  bool max_inclusive = true;

  bool contains(double v) const;
  // "> 0", ">= 1", "[1, 2]", "(0, 1]"; empty when unbounded.
  std::string text() const;
};

// Reads the field of element `element` (0 for fixed sections) of a SceneSpec.
using ParamGetter = std::function<ParamValue(const SceneSpec& s, std::size_t element)>;
// Writes it; the value must hold the alternative of the key's type and pass checkParamValue.
using ParamSetter = std::function<void(SceneSpec& s, std::size_t element, const ParamValue& v)>;

// The interactive panel's slider for a key: an interval inside the key's range, linear or
// logarithmic. Keys without one (max <= min) get no slider.
struct ParamSlider {
  double min = 0, max = 0;
  bool log = false;
  bool valid() const { return max > min; }
};

// How a key may change once a simulation exists: the one policy that Simulation's live edits,
// the window's worker and the restart check all read (through sceneDiff).
//   Live:    applied in place at the next step (Simulation::applyLiveParameters).
//   Rebuild: a new Simulation is built from the edited scene and the current state is restored
//            into it, as a restart from a checkpoint does: the run goes on from its time.
//   Fixed:   the particles themselves depend on it (their number, places, masses), so it is
//            fixed for a run: the window starts again from t = 0, and a restart must keep it.
enum class EditPolicy { Live, Rebuild, Fixed };
const char* editPolicyName(EditPolicy e);  // "live", "rebuild", "fixed"

struct ParamInfo {
  std::string key;  // key path, "domain.dx"
  ParamType type = ParamType::Double;
  std::string unit;                  // "m", "m/s", "Pa s", "kg/m^3", "m/s^2", "s", "-" if none
  ParamRange range;                  // Double and Int only
  std::vector<std::string> choices;  // Choice only: the allowed strings, in enum order
  std::string default_text;          // TOML text of the SceneSpec default; "" when required
  bool required = false;        // the scene must set it; the SceneSpec default is a placeholder
  std::string required_reason;  // why it is required, when not obvious
  std::string doc;              // one line for the reference, the writer and the GUI
  EditPolicy edit = EditPolicy::Rebuild;  // how it may change once a simulation exists
  ParamSlider slider;           // the GUI's range for it, inside `range`
  ParamGetter get;
  ParamSetter set;

  // "boundary.left" and "type" for "boundary.left.type"; "cells[]" and "radius" for
  // "cells[].radius".
  std::string section() const;
  std::string name() const;
  // The array of tables the key belongs to ("cells" for "cells[].radius"), "" for a fixed key.
  std::string array() const;
  // The key path of one element, "cells[2].radius"; the key itself for a fixed key.
  std::string elementKey(std::size_t element) const;
};

// A section that is a TOML array of tables ([[cells]]): its name and its vector in SceneSpec. The
// accessors of its keys read an element past the end as the element's default, and grow the
// vector to reach an element past the end.
struct SceneArray {
  std::string name;  // "cells"
  std::function<std::size_t(const SceneSpec& s)> size;
  std::function<void(SceneSpec& s, std::size_t n)> resize;
};

// The arrays of tables, in table order.
const std::vector<SceneArray>& sceneArrays();

// The array with this name ("cells"), or nullptr.
const SceneArray* findSceneArray(std::string_view name);

// How many values `p` has in `s`: the size of its array, or 1 for a fixed key.
std::size_t paramElements(const ParamInfo& p, const SceneSpec& s);

// A key path with its element index taken out: "cells[2].radius" is the table key
// "cells[].radius" of element 2. Paths without an index come back unchanged, with no index.
struct ElementPath {
  std::string key;                   // "cells[].radius"
  std::optional<std::size_t> index;  // 2
};
ElementPath splitElementPath(std::string_view path);

// The table, in the order sections and keys appear in a written scene and in the docs.
const std::vector<ParamInfo>& sceneParams();

// Every section path, parents included ("boundary" before "boundary.left"), in table order; an
// array of tables by its name ("cells").
const std::vector<std::string>& sceneSections();

// False for a key that has no meaning in this scene: the velocity of a periodic side, the
// body force of an inlet-band drive, the pressure drop and band width of a uniform drive, the
// length and centre of an absent stenosis. The checks reject such keys unless they hold their
// default, and the resolved scene leaves them out when they do.
bool paramApplies(const ParamInfo& p, const SceneSpec& s);

// One key that differs between two scenes: its element path ("cells[1].radius", or the array's
// name when the number of elements differs), its policy and both values as TOML text.
struct SceneChange {
  std::string key;
  EditPolicy edit = EditPolicy::Rebuild;
  std::string from, to;
};

// Every difference from scene `a` to scene `b`, in table order.
struct SceneDiff {
  std::vector<SceneChange> changes;
  bool empty() const { return changes.empty(); }
  // The strictest policy among the changes (Live when there are none).
  EditPolicy strictest() const;
  // The first change with at least policy `e`, or nullptr.
  const SceneChange* firstAtLeast(EditPolicy e) const;
  // The changed keys, comma-separated.
  std::string keys() const;
};
SceneDiff sceneDiff(const SceneSpec& a, const SceneSpec& b);

// The entry with exactly this key path ("domain.dx", "cells[].radius"), or nullptr.
const ParamInfo* findSceneParam(std::string_view key);

// True for a known section path such as "fluid", "fluid.plasma" or "cells".
bool isSceneSection(std::string_view path);

// The known key or section path closest to an unknown `path`, for "did you mean": a sibling
// within edit distance 2, else the same name in another section, else a path within distance 2.
// An element index in `path` is kept ("cells[1].raduis" -> "cells[1].radius"). Empty when
// nothing is close.
std::string suggestScenePath(std::string_view path);

// What a value of `p` must look like, for "expected ..." messages: "a number (m)".
std::string expectedText(const ParamInfo& p);

// Why `v` is not acceptable for `p` (not finite, out of range, not an allowed choice), or
// nothing when it is. `v` must already hold the alternative of p.type.
std::optional<std::string> checkParamValue(const ParamInfo& p, const ParamValue& v);

// A double in the shortest form that reads back to the same bits: 1e-06, 0.00025, 2.
std::string formatNumber(double v);

// A value as TOML source text that re-parses to the same value bit for bit: doubles always look
// like floats (2.0, 1e-06), strings are quoted and escaped, vectors are [x, y].
std::string formatTomlValue(const ParamValue& v);

}  // namespace rbcflow
