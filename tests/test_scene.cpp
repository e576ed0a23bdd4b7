// Tests of the scene model: parameter table, parser, semantic checks, writer and reference docs.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "solver/model/membrane.hpp"
#include "solver/scene/derived.hpp"
#include "solver/scene/scene_check.hpp"
#include "solver/scene/scene_error.hpp"
#include "solver/scene/scene_params.hpp"
#include "solver/scene/scene_parse.hpp"
#include "solver/scene/scene_reference.hpp"
#include "solver/scene/scene_write.hpp"

namespace rbcflow {
namespace {

const std::string kScenes = RBCFLOW_SOURCE_DIR "/assets/scenes";

// The smallest valid scene: only the required keys (line numbers matter to the tests).
const std::string kMinimal =
    "[domain]\n"                 // 1
    "length = 2.5e-4\n"          // 2
    "height = 1e-3\n"            // 3
    "dx = 2.5e-5\n"              // 4
    "[sph]\n"                    // 5
    "expected_speed = 2.5e-5\n"  // 6
    "[time]\n"                   // 7
    "end = 1.5\n";               // 8

// The paper's capillary (model.md §5) with two upright cells, in as few lines as the tests need.
const std::string kCapillary =
    "[domain]\n"                  // 1
    "length = 5e-5\n"             // 2
    "height = 9.6e-6\n"           // 3
    "dx = 2e-7\n"                 // 4
    "[sph]\n"                     // 5
    "expected_speed = 0.05\n"     // 6
    "[time]\n"                    // 7
    "end = 4e-4\n"                // 8
    "dt = 1e-9\n"                 // 9
    "[drive]\n"                   // 10
    "mode = \"inlet_band\"\n"     // 11
    "pressure_drop = 512.5\n"     // 12
    "band_width = 1e-6\n"         // 13
    "[[cells]]\n"                 // 14
    "center = [3e-6, 4.8e-6]\n"   // 15
    "[[cells]]\n"                 // 16
    "center = [8e-6, 4.8e-6]\n";  // 17

// `text` with `line` (1-based) replaced by `replacement`.
std::string withLine(const std::string& text, int line, const std::string& replacement) {
  std::istringstream in(text);
  std::string out, l;
  for (int n = 1; std::getline(in, l); ++n) out += (n == line ? replacement : l) + "\n";
  return out;
}

// The first `n` lines of `text`.
std::string firstLines(const std::string& text, int n) {
  std::size_t end = 0;
  for (int i = 0; i < n && end != std::string::npos; ++i) end = text.find('\n', end) + 1;
  return text.substr(0, end);
}

// kMinimal with `line` (1-based) replaced by `text`.
std::string minimalWith(int line, const std::string& text) {
  return withLine(kMinimal, line, text);
}

std::string formatAll(const std::vector<SceneError>& errors) {
  std::string out;
  for (const SceneError& e : errors) out += e.format() + "\n";
  return out;
}

// A parse expected to fail with exactly one error.
SceneError onlyError(const ParseResult& r) {
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.errors.size(), 1u) << formatAll(r.errors);
  return r.errors.empty() ? SceneError{} : r.errors.front();
}

// A spec that parsed and checked clean from kMinimal plus `extra` lines.
SceneSpec parsedSpec(const std::string& extra = "") {
  const ParseResult r = parseSceneString(kMinimal + extra, "test.toml");
  EXPECT_TRUE(r.ok()) << formatAll(r.errors);
  return r.spec.value_or(SceneSpec{});
}

// Errors of checkScene on kMinimal plus `extra` lines, which must parse.
std::vector<SceneError> checkErrors(const std::string& extra) {
  return checkScene(parsedSpec(extra));
}

// Errors of checkScene on `text`, which must parse.
std::vector<SceneError> checkText(const std::string& text) {
  const ParseResult r = parseSceneString(text, "test.toml");
  EXPECT_TRUE(r.ok()) << formatAll(r.errors);
  return r.ok() ? checkScene(*r.spec) : std::vector<SceneError>{};
}

// A check expected to find exactly one error.
SceneError onlyCheckError(const std::vector<SceneError>& errors) {
  EXPECT_EQ(errors.size(), 1u) << formatAll(errors);
  return errors.empty() ? SceneError{} : errors.front();
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Two parameter values equal bit for bit (so 0.0 and -0.0 differ, and NaN equals itself).
bool bitsEqual(const ParamValue& a, const ParamValue& b) {
  if (a.index() != b.index()) return false;
  if (const double* x = std::get_if<double>(&a))
    return std::bit_cast<std::uint64_t>(*x) == std::bit_cast<std::uint64_t>(std::get<double>(b));
  if (const Vec2* x = std::get_if<Vec2>(&a)) {
    const Vec2& y = std::get<Vec2>(b);
    return std::bit_cast<std::uint64_t>(x->x()) == std::bit_cast<std::uint64_t>(y.x()) &&
           std::bit_cast<std::uint64_t>(x->y()) == std::bit_cast<std::uint64_t>(y.y());
  }
  return a == b;
}

// Every field of the table equal bit for bit, in every element of the arrays.
void expectSameSpec(const SceneSpec& a, const SceneSpec& b) {
  ASSERT_EQ(a.cells.size(), b.cells.size());
  for (const ParamInfo& p : sceneParams())
    for (std::size_t i = 0; i < paramElements(p, a); ++i)
      EXPECT_TRUE(bitsEqual(p.get(a, i), p.get(b, i)))
          << p.elementKey(i) << ": " << formatTomlValue(p.get(a, i)) << " vs "
          << formatTomlValue(p.get(b, i));
}

// write -> parse, which must succeed.
SceneSpec roundTrip(const SceneSpec& s) {
  const std::string text = writeSceneToml(s);
  const ParseResult r = parseSceneString(text, "written.toml");
  EXPECT_TRUE(r.ok()) << formatAll(r.errors) << text;
  return r.spec.value_or(SceneSpec{});
}

// ---- SceneError format -------------------------------------------------------------------------

TEST(SceneError, FormatIsFileLineColumnKeyReason) {
  EXPECT_EQ((SceneError{"a.toml", 3, 5, "domain.dx", "bad"}).format(),
            "a.toml:3:5: domain.dx: bad");
}

TEST(SceneError, FormatDropsLineAndColumnForDefaultedKeys) {
  EXPECT_EQ((SceneError{"a.toml", 0, 0, "time.dt", "bad"}).format(), "a.toml: time.dt: bad");
}

TEST(SceneError, FormatDropsKeyWhenErrorIsNotAboutAKey) {
  EXPECT_EQ((SceneError{"a.toml", 2, 1, "", "bad"}).format(), "a.toml:2:1: bad");
}

// ---- Parameter table ---------------------------------------------------------------------------

TEST(SceneParams, DefaultTextMatchesWhatADefaultSceneSpecWrites) {
  const SceneSpec defaults;
  for (const ParamInfo& p : sceneParams()) {
    if (p.required)
      EXPECT_EQ(p.default_text, "") << p.key << " is required, so it has no default";
    else
      EXPECT_EQ(p.default_text, formatTomlValue(p.get(defaults, 0))) << p.key;
  }
}

TEST(SceneParams, KeysAreUniqueAndEveryAccessorReachesItsOwnField) {
  std::set<std::string> keys;
  for (const ParamInfo& p : sceneParams()) {
    EXPECT_TRUE(keys.insert(p.key).second) << "duplicate key " << p.key;
    // Set a value different from the default through this entry only.
    SceneSpec s;
    ParamValue v = p.get(s, 0);
    switch (p.type) {
      case ParamType::Double:
        v = std::get<double>(v) + 0.5;
        break;
      case ParamType::Int:
        v = std::get<std::int64_t>(v) + 3;
        break;
      case ParamType::Bool:
        v = !std::get<bool>(v);
        break;
      case ParamType::String:
        v = std::string("changed");
        break;
      case ParamType::Choice:
        v = p.choices.back() == std::get<std::string>(v) ? p.choices.front() : p.choices.back();
        break;
      case ParamType::Vec2:
        v = Vec2(0.25, -0.5);
        break;
    }
    p.set(s, 0, v);
    EXPECT_TRUE(bitsEqual(p.get(s, 0), v)) << p.key;
    // Every other entry still reads its default.
    const SceneSpec defaults;
    for (const ParamInfo& q : sceneParams()) {
      if (q.key == p.key) continue;
      EXPECT_TRUE(bitsEqual(q.get(s, 0), q.get(defaults, 0))) << p.key << " changed " << q.key;
    }
  }
}

TEST(SceneParams, EditPolicyMarksViscosityAndBodyForceLiveAndGeometryFixed) {
  for (const char* key :
       {"fluid.plasma.viscosity", "fluid.cytoplasm.viscosity", "drive.body_force"})
    EXPECT_TRUE(findSceneParam(key)->edit == EditPolicy::Live) << key;
  for (const char* key : {"domain.length", "domain.height", "domain.dx", "boundary.top.type"})
    EXPECT_TRUE(findSceneParam(key)->edit == EditPolicy::Fixed) << key;
}

TEST(SceneParams, CellStiffnessIsLiveAndCellGeometryFixed) {
  // All three ring stiffnesses apply in place (Simulation::applyLiveParameters); none is
  // geometry.
  for (const char* key : {"cells[].bending_stiffness", "cells[].stretching_stiffness",
                          "cells[].area_stiffness"}) {
    EXPECT_TRUE(findSceneParam(key)->edit == EditPolicy::Live) << key;
    EXPECT_FALSE(findSceneParam(key)->edit == EditPolicy::Fixed) << key;
  }
  for (const char* key : {"cells[].center", "cells[].radius", "cells[].area_ratio",
                          "cells[].orientation", "stenosis.throat", "fluid.membrane.density"})
    EXPECT_TRUE(findSceneParam(key)->edit == EditPolicy::Fixed) << key;
  EXPECT_TRUE(findSceneParam("fluid.membrane.viscosity")->edit == EditPolicy::Live);
  EXPECT_TRUE(findSceneParam("drive.pressure_drop")->edit == EditPolicy::Live);
}

// One difference function for the three places that decide (Simulation's live edits, the
// window's worker, the restart check): each change named with its element, policy and values;
// an added cell is one fixed change of the array.
TEST(SceneParams, SceneDiffNamesEveryChangeWithItsPolicyAndValues) {
  const SceneSpec a = *parseSceneString(kCapillary, "test.toml").spec;
  SceneSpec b = a;
  EXPECT_TRUE(sceneDiff(a, b).empty());
  EXPECT_EQ(sceneDiff(a, b).strictest(), EditPolicy::Live);
  b.cells[1].k_b = 1e-9;
  EXPECT_EQ(sceneDiff(a, b).strictest(), EditPolicy::Live);
  b.sound_speed_factor = 80;
  b.end_time = 5e-4;
  const SceneDiff d = sceneDiff(a, b);
  EXPECT_EQ(d.strictest(), EditPolicy::Rebuild);
  EXPECT_EQ(d.keys(), "cells[1].bending_stiffness, sph.sound_speed_factor, time.end");
  ASSERT_NE(d.firstAtLeast(EditPolicy::Rebuild), nullptr);
  EXPECT_EQ(d.firstAtLeast(EditPolicy::Rebuild)->key, "sph.sound_speed_factor");
  EXPECT_EQ(d.firstAtLeast(EditPolicy::Rebuild)->to, "80.0");
  EXPECT_EQ(d.firstAtLeast(EditPolicy::Fixed), nullptr);
  b.repulsion_range = 1.5e-7;  // the lattice keeps 0.9 r0 clear of membranes: fixed
  EXPECT_EQ(sceneDiff(a, b).firstAtLeast(EditPolicy::Fixed)->key, "repulsion.range");
  SceneSpec c = a;
  c.cells.push_back(c.cells[0]);
  const SceneDiff added = sceneDiff(a, c);
  ASSERT_EQ(added.changes.size(), 1u) << added.keys();
  EXPECT_EQ(added.changes[0].key, "cells");
  EXPECT_EQ(added.changes[0].edit, EditPolicy::Fixed);
  EXPECT_EQ(added.changes[0].from + " -> " + added.changes[0].to, "2 elements -> 3 elements");
}

TEST(SceneParams, NewKeysCarryTheirUnitsRangesAndDefaults) {
  struct Row {
    const char* key;
    const char* unit;
    const char* range;
    const char* default_text;
  };
  for (const Row& row : std::vector<Row>{{"fluid.membrane.density", "kg/m^3", "> 0", "1098.0"},
                                         {"fluid.membrane.viscosity", "Pa s", ">= 0", "0.001"},
                                         {"drive.mode", "-", "", "\"uniform\""},
                                         {"drive.pressure_drop", "Pa", ">= 0", "0.0"},
                                         {"drive.band_width", "m", "> 0", "1e-06"},
                                         {"repulsion.strength", "m^2/s^2", ">= 0", "0.0"},
                                         {"repulsion.range", "m", ">= 0", "0.0"},
                                         {"stenosis.throat", "m", ">= 0", "0.0"},
                                         {"stenosis.length", "m", ">= 0", "0.0"},
                                         {"stenosis.center", "m", "", "0.0"},
                                         {"cells[].center", "m", "", ""},
                                         {"cells[].orientation", "deg", "", "90.0"},
                                         {"cells[].radius", "m", "> 0", "2.8e-06"},
                                         {"cells[].area_ratio", "-", "(0.3, 1]", "0.54"},
                                         {"cells[].bending_stiffness", "J/m", "> 0", "5e-10"},
                                         {"cells[].stretching_stiffness", "J/m", "> 0", "5e-08"},
                                         {"cells[].area_stiffness", "J/m", "> 0", "1e-05"}}) {
    const ParamInfo* p = findSceneParam(row.key);
    ASSERT_NE(p, nullptr) << row.key;
    EXPECT_EQ(p->unit, row.unit) << row.key;
    EXPECT_EQ(p->range.text(), row.range) << row.key;
    EXPECT_EQ(p->default_text, row.default_text) << row.key;
  }
  EXPECT_TRUE(findSceneParam("cells[].center")->required);
  EXPECT_EQ(findSceneParam("drive.mode")->choices,
            (std::vector<std::string>{"uniform", "inlet_band"}));
}

TEST(SceneParams, ElementPathsSplitIntoTableKeyAndIndex) {
  const ElementPath e = splitElementPath("cells[12].radius");
  EXPECT_EQ(e.key, "cells[].radius");
  EXPECT_EQ(e.index, std::optional<std::size_t>(12));
  EXPECT_FALSE(splitElementPath("domain.dx").index);
  EXPECT_FALSE(splitElementPath("cells[].radius").index);
  EXPECT_FALSE(splitElementPath("cells[x].radius").index);
  EXPECT_EQ(findSceneParam("cells[].radius")->elementKey(2), "cells[2].radius");
  EXPECT_EQ(findSceneParam("cells[].radius")->array(), "cells");
  EXPECT_EQ(findSceneParam("domain.dx")->elementKey(2), "domain.dx");
  EXPECT_TRUE(isSceneSection("cells"));
}

TEST(SceneParams, ElementAccessorsReadDefaultsPastTheEndAndGrowTheArrayOnWrite) {
  SceneSpec s;
  const ParamInfo& radius = *findSceneParam("cells[].radius");
  EXPECT_EQ(std::get<double>(radius.get(s, 3)), CellSpec{}.radius);
  EXPECT_TRUE(s.cells.empty());
  radius.set(s, 1, 3.3e-6);
  ASSERT_EQ(s.cells.size(), 2u);
  EXPECT_EQ(s.cells[1].radius, 3.3e-6);
  EXPECT_EQ(s.cells[0].radius, CellSpec{}.radius);
  EXPECT_EQ(paramElements(radius, s), 2u);
  EXPECT_EQ(paramElements(*findSceneParam("domain.dx"), s), 1u);
}

TEST(SceneParams, RangeTextUsesComparisonsAndIntervals) {
  EXPECT_EQ(findSceneParam("domain.dx")->range.text(), "> 0");
  EXPECT_EQ(findSceneParam("time.dt")->range.text(), ">= 0");
  EXPECT_EQ(findSceneParam("sph.h_factor")->range.text(), "[1, 2]");
  EXPECT_EQ(findSceneParam("time.cfl")->range.text(), "(0, 1]");
  EXPECT_EQ(findSceneParam("health.max_density_deviation")->range.text(), "(0, 1)");
}

// ---- Parsing: clean input ----------------------------------------------------------------------

TEST(SceneParse, MinimalSceneParsesWithDefaultsFilledIn) {
  const SceneSpec s = parsedSpec();
  EXPECT_EQ(s.dx, 2.5e-5);
  EXPECT_EQ(s.end_time, 1.5);
  EXPECT_EQ(s.h_factor, 1.2);
  EXPECT_EQ(s.left.type, SideType::Periodic);
  EXPECT_EQ(s.top.type, SideType::Wall);
  EXPECT_EQ(s.source_file, "test.toml");
}

TEST(SceneParse, RecordsWhereEachKeyWasWritten) {
  const SceneSpec s = parsedSpec();
  ASSERT_TRUE(s.positions.count("domain.dx"));
  EXPECT_EQ(s.positions.at("domain.dx").line, 4);
  EXPECT_EQ(s.positions.at("domain.dx").column, 1);
  EXPECT_EQ(s.positions.at("time.end").line, 8);
  EXPECT_FALSE(s.positions.count("time.dt")) << "a defaulted key has no position";
}

TEST(SceneParse, IntegersAreAcceptedWhereNumbersAreExpected) {
  const ParseResult r = parseSceneString(minimalWith(8, "end = 2"), "test.toml");
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  EXPECT_EQ(r.spec->end_time, 2.0);
}

TEST(SceneParse, ChoicesBooleansVectorsAndIntegersAreRead) {
  const SceneSpec s = parsedSpec(
      "[boundary.top]\n"
      "type = \"wall\"\n"
      "velocity = [2e-5, 0]\n"
      "[health]\n"
      "check_interval = 7\n"
      "[drive]\n"
      "body_force = [1, 2.5]\n");
  EXPECT_EQ(s.top.velocity, Vec2(2e-5, 0.0));
  EXPECT_EQ(s.check_interval, 7);
  EXPECT_EQ(s.body_force, Vec2(1.0, 2.5));
  const ParseResult r =
      parseSceneString(minimalWith(6, "expected_speed = 2.5e-5\nviscous_correction = false"), "t");
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  EXPECT_FALSE(r.spec->viscous_correction);
}

// ---- Parsing: one test per error message --------------------------------------------------------

TEST(SceneParse, UnknownKeySuggestsTheClosestKnownKey) {
  const SceneError e =
      onlyError(parseSceneString(kMinimal + "[output]\nintervall = 0.1\n", "s.toml"));
  EXPECT_EQ(e.format(),
            "s.toml:10:1: output.intervall: unknown key; did you mean 'output.interval'?");
}

TEST(SceneParse, UnknownKeyInTheWrongSectionSuggestsItsSection) {
  const SceneError e =
      onlyError(parseSceneString(minimalWith(4, "dx = 2.5e-5\nh_factor = 1.3"), "s.toml"));
  EXPECT_EQ(e.key, "domain.h_factor");
  EXPECT_EQ(e.reason, "unknown key; did you mean 'sph.h_factor'?");
  EXPECT_EQ(e.line, 5);
}

TEST(SceneParse, UnknownSectionSuggestsTheClosestKnownSection) {
  const SceneError e =
      onlyError(parseSceneString(kMinimal + "[boundary.lfet]\ntype = \"wall\"\n", "s.toml"));
  EXPECT_EQ(e.format(),
            "s.toml:9:1: boundary.lfet: unknown section; did you mean 'boundary.left'?");
}

TEST(SceneParse, UnknownKeyFarFromAnyKnownKeyHasNoSuggestion) {
  const SceneError e = onlyError(parseSceneString(kMinimal + "[output]\nzzzzzz = 1\n", "s.toml"));
  EXPECT_EQ(e.reason, "unknown key");
}

TEST(SceneParse, QuotedKeyWithADotIsNotTakenForASceneKey) {
  const SceneError e =
      onlyError(parseSceneString("\"output.interval\" = 1\n" + kMinimal, "s.toml"));
  EXPECT_EQ(e.key, "\"output.interval\"");
  EXPECT_EQ(e.reason.rfind("unknown key", 0), 0u) << e.reason;
}

TEST(SceneParse, WrongTypeNamesTheExpectedTypeAndUnit) {
  const SceneError e = onlyError(parseSceneString(minimalWith(4, "dx = \"fine\""), "s.toml"));
  EXPECT_EQ(e.format(), "s.toml:4:1: domain.dx: expected a number (m), got string");
}

TEST(SceneParse, WrongTypeForAnIntegerKeyRejectsFloats) {
  const SceneError e =
      onlyError(parseSceneString(kMinimal + "[health]\ncheck_interval = 2.5\n", "s.toml"));
  EXPECT_EQ(e.reason, "expected an integer (steps), got float");
}

TEST(SceneParse, VectorOfTheWrongElementTypeNamesItWithItsArticle) {
  const SceneError e =
      onlyError(parseSceneString(kMinimal + "[drive]\nbody_force = [1, \"x\"]\n", "s.toml"));
  EXPECT_EQ(e.reason, "expected an array of two numbers (m/s^2), got an array containing a string");
  const SceneError b =
      onlyError(parseSceneString(kMinimal + "[drive]\nbody_force = [true, 1]\n", "s.toml"));
  EXPECT_EQ(b.reason,
            "expected an array of two numbers (m/s^2), got an array containing a boolean");
}

TEST(SceneParse, WrongVectorLengthIsReported) {
  const SceneError e =
      onlyError(parseSceneString(kMinimal + "[drive]\nbody_force = [1, 2, 3]\n", "s.toml"));
  EXPECT_EQ(e.reason, "expected an array of two numbers (m/s^2), got an array of 3 values");
}

TEST(SceneParse, SectionGivenAsAValueIsReported) {
  const SceneError e = onlyError(parseSceneString("output = 3\n" + kMinimal, "s.toml"));
  EXPECT_EQ(e.format(), "s.toml:1:1: output: expected a table [output], got integer");
}

TEST(SceneParse, OutOfRangeNamesTheRangeAndUnit) {
  const SceneError e = onlyError(parseSceneString(minimalWith(4, "dx = -2.5e-5"), "s.toml"));
  EXPECT_EQ(e.format(), "s.toml:4:1: domain.dx: out of range: got -2.5e-05 m, allowed > 0 m");
  const SceneError h =
      onlyError(parseSceneString(minimalWith(6, "expected_speed = 1\nh_factor = 2.5"), "s.toml"));
  EXPECT_EQ(h.reason, "out of range: got 2.5, allowed [1, 2]");
}

TEST(SceneParse, NonFiniteNumberIsRejected) {
  const SceneError e = onlyError(parseSceneString(minimalWith(8, "end = inf"), "s.toml"));
  EXPECT_EQ(e.reason, "expected a finite number (s), got inf");
}

TEST(SceneParse, UnknownChoiceListsTheAllowedValues) {
  const SceneError e =
      onlyError(parseSceneString(kMinimal + "[boundary.left]\ntype = \"perodic\"\n", "s.toml"));
  EXPECT_EQ(e.format(),
            "s.toml:10:1: boundary.left.type: unknown value \"perodic\"; allowed: \"periodic\", "
            "\"wall\"");
}

TEST(SceneParse, MissingRequiredKeyPointsAtItsSection) {
  const SceneError e = onlyError(parseSceneString(minimalWith(4, "# no dx"), "s.toml"));
  EXPECT_EQ(e.format(), "s.toml:1:1: domain.dx: missing required key");
}

TEST(SceneParse, MissingExpectedSpeedSaysItSetsTheSoundSpeed) {
  const SceneError e = onlyError(parseSceneString(minimalWith(6, "h_factor = 1.2"), "s.toml"));
  EXPECT_EQ(e.format(),
            "s.toml:5:1: sph.expected_speed: missing required key (needed to set the sound speed)");
}

TEST(SceneParse, MissingRequiredSectionNamesTheKeysItMustSet) {
  const std::string no_domain = kMinimal.substr(kMinimal.find("[sph]"));
  const SceneError e = onlyError(parseSceneString(no_domain, "s.toml"));
  EXPECT_EQ(e.format(),
            "s.toml: domain: missing required section [domain], which must set length, height, dx");
}

TEST(SceneParse, MalformedTomlReportsLineAndColumn) {
  const SceneError e = onlyError(parseSceneString(minimalWith(3, "height = [1e-3,"), "s.toml"));
  EXPECT_EQ(e.file, "s.toml");
  EXPECT_EQ(e.line, 4);
  EXPECT_GT(e.column, 0);
  EXPECT_EQ(e.key, "");
  EXPECT_FALSE(e.reason.empty());
  EXPECT_EQ(e.format().rfind("s.toml:4:", 0), 0u) << e.format();
}

TEST(SceneParse, UnreadableFileNamesTheFileAndTheOsReason) {
  const std::string path = kScenes + "/does-not-exist.toml";
  const SceneError e = onlyError(parseSceneFile(path));
  EXPECT_EQ(e.format(), path + ": cannot read the scene file: No such file or directory");
}

TEST(SceneParse, DirectoryIsAnUnreadableFile) {
  const SceneError e = onlyError(parseSceneFile(kScenes));
  EXPECT_EQ(e.reason, "cannot read the scene file: Is a directory");
}

TEST(SceneParse, AllErrorsAreCollectedInLineOrder) {
  const std::string text =
      "[domain]\n"
      "length = \"long\"\n"  // 2: wrong type
      "height = -1\n"        // 3: out of range
      "dx = 2.5e-5\n"
      "[sph]\n"
      "expected_speed = 2.5e-5\n"
      "h_factr = 1.2\n"  // 7: unknown key
      "[boundary.top]\n"
      "type = \"slip\"\n";  // 9: bad choice; [time] is missing
  const ParseResult r = parseSceneString(text, "m.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_FALSE(r.spec.has_value());
  EXPECT_EQ(formatAll(r.errors),
            "m.toml:2:1: domain.length: expected a number (m), got string\n"
            "m.toml:3:1: domain.height: out of range: got -1 m, allowed > 0 m\n"
            "m.toml:7:1: sph.h_factr: unknown key; did you mean 'sph.h_factor'?\n"
            "m.toml:9:1: boundary.top.type: unknown value \"slip\"; allowed: \"periodic\", "
            "\"wall\"\n"
            "m.toml: time: missing required section [time], which must set end\n");
}

// ---- Parsing: [[cells]] and the new sections -------------------------------------------------

TEST(SceneParse, CellsAreReadAsAnArrayOfTablesWithPositionsPerElement) {
  const ParseResult r = parseSceneString(kCapillary +
                                             "radius = 3.3e-6\n"              // 18
                                             "[[cells]]\n"                    // 19
                                             "center = [13e-6, 4.8e-6]\n"     // 20
                                             "orientation = 0\n"              // 21
                                             "area_ratio = 0.6\n"             // 22
                                             "bending_stiffness = 2.5e-8\n"   // 23
                                             "stretching_stiffness = 6e-8\n"  // 24
                                             "area_stiffness = 2e-5\n",       // 25
                                         "c.toml");
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  const SceneSpec& s = *r.spec;
  ASSERT_EQ(s.cells.size(), 3u);
  EXPECT_EQ(s.cells[0].center, Vec2(3e-6, 4.8e-6));
  EXPECT_EQ(s.cells[0].radius, 2.8e-6);
  EXPECT_EQ(s.cells[1].radius, 3.3e-6);
  EXPECT_EQ(s.cells[2].orientation, 0.0);
  EXPECT_EQ(s.cells[2].area_ratio, 0.6);
  EXPECT_EQ(s.cells[2].k_b, 2.5e-8);
  EXPECT_EQ(s.cells[2].k_l, 6e-8);
  EXPECT_EQ(s.cells[2].k_s, 2e-5);
  EXPECT_EQ(s.drive_mode, DriveMode::InletBand);
  EXPECT_EQ(s.pressure_drop, 512.5);
  ASSERT_TRUE(s.positions.count("cells[2].area_ratio"));
  EXPECT_EQ(s.positions.at("cells[2].area_ratio").line, 22);
  EXPECT_EQ(s.positions.at("cells[1].radius").line, 18);
  ASSERT_TRUE(s.positions.count("cells[1]"));
  EXPECT_EQ(s.positions.at("cells[1]").line, 16);
  EXPECT_FALSE(s.positions.count("cells[0].radius")) << "a defaulted key has no position";
}

TEST(SceneParse, NoCellsBlockMeansNoCells) {
  EXPECT_TRUE(parsedSpec().cells.empty());
}

TEST(SceneParse, NewSectionsAreRead) {
  const SceneSpec s = parsedSpec(
      "[fluid.membrane]\ndensity = 1100\nviscosity = 2e-3\n"
      "[repulsion]\nstrength = 1e-4\nrange = 1e-5\n"
      "[stenosis]\nthroat = 5e-4\nlength = 1e-4\ncenter = 1.25e-4\n");
  EXPECT_EQ(s.membrane.density, 1100.0);
  EXPECT_EQ(s.membrane.viscosity, 2e-3);
  EXPECT_EQ(s.repulsion_strength, 1e-4);
  EXPECT_EQ(s.repulsion_range, 1e-5);
  EXPECT_EQ(s.stenosis_throat, 5e-4);
  EXPECT_EQ(s.stenosis_length, 1e-4);
  EXPECT_EQ(s.stenosis_center, 1.25e-4);
}

TEST(SceneParse, ErrorInACellNamesTheElement) {
  const SceneError e = onlyError(parseSceneString(kCapillary + "radius = -1\n", "s.toml"));
  EXPECT_EQ(e.format(), "s.toml:18:1: cells[1].radius: out of range: got -1 m, allowed > 0 m");
}

TEST(SceneParse, WrongTypeInACellNamesTheElement) {
  const SceneError e =
      onlyError(parseSceneString(withLine(kCapillary, 15, "center = 3e-6"), "s.toml"));
  EXPECT_EQ(e.format(),
            "s.toml:15:1: cells[0].center: expected an array of two numbers (m), got float");
}

TEST(SceneParse, UnknownKeyInACellSuggestsTheKeyOfTheSameElement) {
  const SceneError e = onlyError(parseSceneString(kCapillary + "raduis = 3e-6\n", "s.toml"));
  EXPECT_EQ(e.format(),
            "s.toml:18:1: cells[1].raduis: unknown key; did you mean 'cells[1].radius'?");
}

TEST(SceneParse, CellsWrittenAsATableIsRejected) {
  const SceneError e =
      onlyError(parseSceneString(kMinimal + "[cells]\ncenter = [1e-4, 5e-4]\n", "s.toml"));
  EXPECT_EQ(e.format(),
            "s.toml:9:1: cells: expected [[cells]] blocks (an array of tables), got a table "
            "[cells]; write [[cells]], not [cells], once per element");
}

TEST(SceneParse, CellsGivenAsAValueIsRejected) {
  const SceneError e = onlyError(parseSceneString("cells = [1, 2]\n" + kMinimal, "s.toml"));
  EXPECT_EQ(e.format(),
            "s.toml:1:9: cells: expected [[cells]] blocks (an array of tables), got an array "
            "containing an integer");
}

TEST(SceneParse, MisspeltCellsBlockSuggestsCells) {
  const SceneError e =
      onlyError(parseSceneString(kMinimal + "[[cell]]\ncenter = [1e-4, 5e-4]\n", "s.toml"));
  EXPECT_EQ(e.format(), "s.toml:9:1: cell: unknown section; did you mean 'cells'?");
}

TEST(SceneParse, CellWithoutACenterPointsAtItsBlock) {
  const SceneError e =
      onlyError(parseSceneString(withLine(kCapillary, 17, "radius = 2.8e-6"), "s.toml"));
  EXPECT_EQ(e.format(),
            "s.toml:16:1: cells[1].center: missing required key (where the cell starts)");
}

TEST(SceneParse, UnknownDriveModeListsTheModes) {
  const SceneError e =
      onlyError(parseSceneString(withLine(kCapillary, 11, "mode = \"pressure\""), "s.toml"));
  EXPECT_EQ(e.format(),
            "s.toml:11:1: drive.mode: unknown value \"pressure\"; allowed: \"uniform\", "
            "\"inlet_band\"");
}

// ---- --set overrides ---------------------------------------------------------------------------

TEST(SceneOverride, ChangesOneKeyOfOneCell) {
  const ParseResult r =
      parseSceneString(kCapillary, "s.toml", {"cells[0].bending_stiffness=2.5e-8"});
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  EXPECT_EQ(r.spec->cells[0].k_b, 2.5e-8);
  EXPECT_EQ(r.spec->cells[1].k_b, CellSpec{}.k_b);
}

TEST(SceneOverride, CellIndexPastTheEndNamesTheCount) {
  const SceneError e = onlyError(parseSceneString(kCapillary, "s.toml", {"cells[2].radius=3e-6"}));
  EXPECT_EQ(e.format(),
            "--set: cells[2].radius: no element 2: the scene has 2 [[cells]] blocks (cells[0] to "
            "cells[1]); --set changes an element, it does not add one");
  const SceneError none = onlyError(parseSceneString(kMinimal, "s.toml", {"cells[0].radius=3e-6"}));
  EXPECT_EQ(none.reason,
            "no element 0: the scene has no [[cells]] blocks; --set changes an element, it does "
            "not add one");
}

TEST(SceneOverride, CellKeyWithoutAnIndexIsRejected) {
  const SceneError e = onlyError(parseSceneString(kCapillary, "s.toml", {"cells[].radius=3e-6"}));
  EXPECT_EQ(e.format(),
            "--set: cells[].radius: a key of every [[cells]] block; name one element, such as "
            "'cells[0].radius'");
}

TEST(SceneOverride, BadCellValueIsAnErrorFromSetNamingTheElement) {
  const SceneError e =
      onlyError(parseSceneString(kCapillary, "s.toml", {"cells[1].area_ratio=0.2"}));
  EXPECT_EQ(e.format(), "--set: cells[1].area_ratio: out of range: got 0.2, allowed (0.3, 1]");
}

TEST(SceneOverride, WholeCellsArrayIsNotAKey) {
  const SceneError e = onlyError(parseSceneString(kCapillary, "s.toml", {"cells=1"}));
  EXPECT_EQ(e.format(),
            "--set: cells: an array of tables, not a key; set a key of one element, such as "
            "'cells[0].center'");
}

TEST(SceneOverride, MisspeltCellKeySuggestsTheSameElement) {
  const SceneError e =
      onlyError(parseSceneString(kCapillary, "s.toml", {"cells[1].bending_stifness=1e-9"}));
  EXPECT_EQ(e.format(),
            "--set: cells[1].bending_stifness: unknown key; did you mean "
            "'cells[1].bending_stiffness'?");
}

TEST(SceneOverride, ReplacesAValueFromTheFile) {
  const ParseResult r = parseSceneString(kMinimal, "s.toml", {"time.end=3", "domain.dx = 5e-5"});
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  EXPECT_EQ(r.spec->end_time, 3.0);
  EXPECT_EQ(r.spec->dx, 5e-5);
  EXPECT_FALSE(r.spec->positions.count("time.end")) << "the value no longer comes from the file";
}

TEST(SceneOverride, CreatesSectionsTheFileDoesNotHave) {
  const ParseResult r =
      parseSceneString(kMinimal, "s.toml",
                       {"output.interval=0.5", "drive.body_force=[2e-4, 0]",
                        "fluid.cytoplasm.viscosity=6e-3", "sph.viscous_correction=false"});
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  EXPECT_EQ(r.spec->output_interval, 0.5);
  EXPECT_EQ(r.spec->body_force, Vec2(2e-4, 0.0));
  EXPECT_EQ(r.spec->cytoplasm.viscosity, 6e-3);
  EXPECT_FALSE(r.spec->viscous_correction);
}

TEST(SceneOverride, BareWordIsTakenAsAString) {
  const ParseResult r = parseSceneString(
      kMinimal, "s.toml",
      {"boundary.left.type=wall", "boundary.right.type=\"wall\"", "scene.name=my run"});
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  EXPECT_EQ(r.spec->left.type, SideType::Wall);
  EXPECT_EQ(r.spec->right.type, SideType::Wall);
  EXPECT_EQ(r.spec->name, "my run");
}

TEST(SceneOverride, IsAppliedBeforeRangeChecks) {
  const ParseResult r = parseSceneString(minimalWith(4, "dx = -1"), "s.toml", {"domain.dx=2.5e-5"});
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  EXPECT_EQ(r.spec->dx, 2.5e-5);
}

TEST(SceneOverride, UnknownKeyIsAnErrorFromSet) {
  const SceneError e = onlyError(parseSceneString(kMinimal, "s.toml", {"domain.lenght=1"}));
  EXPECT_EQ(e.format(), "--set: domain.lenght: unknown key; did you mean 'domain.length'?");
}

TEST(SceneOverride, BadValueIsAnErrorFromSet) {
  const SceneError e = onlyError(parseSceneString(kMinimal, "s.toml", {"time.dt=fast"}));
  EXPECT_EQ(e.format(), "--set: time.dt: expected a number (s), got string");
  const SceneError r = onlyError(parseSceneString(kMinimal, "s.toml", {"time.cfl=2"}));
  EXPECT_EQ(r.format(), "--set: time.cfl: out of range: got 2, allowed (0, 1]");
}

TEST(SceneOverride, SectionOrMissingEqualsIsAnErrorFromSet) {
  const SceneError s = onlyError(parseSceneString(kMinimal, "s.toml", {"domain=1"}));
  EXPECT_EQ(s.format(),
            "--set: domain: a section, not a key; set one of its keys, such as "
            "'domain.length'");
  const SceneError e = onlyError(parseSceneString(kMinimal, "s.toml", {"time.dt"}));
  EXPECT_EQ(e.format(), "--set: expected key.path=value, got 'time.dt'");
}

TEST(SceneOverride, CanSupplyARequiredKey) {
  const ParseResult r =
      parseSceneString(minimalWith(6, "h_factor = 1.2"), "s.toml", {"sph.expected_speed=1e-4"});
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  EXPECT_EQ(r.spec->expected_speed, 1e-4);
}

// ---- Semantic checks ---------------------------------------------------------------------------

TEST(SceneCheck, ShippedScenesParseAndCheckClean) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(kScenes))
    if (entry.path().extension() == ".toml") names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  for (const char* expected :
       {"capillary_one_cell.toml", "capillary_three_cells.toml", "capillary_two_cells.toml",
        "couette.toml", "poiseuille.toml", "shear_s06.toml", "stenosis_one_cell_l1_3.toml",
        "stenosis_one_cell_l1_8.toml", "stenosis_two_cells.toml"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  for (const std::string& name : names) {
    const ParseResult r = parseSceneFile(kScenes + "/" + name);
    ASSERT_TRUE(r.ok()) << name << "\n" << formatAll(r.errors);
    EXPECT_TRUE(checkScene(*r.spec).empty()) << name << "\n" << formatAll(checkScene(*r.spec));
  }
}

TEST(SceneCheck, CapillaryScenesAreThePapersSection31SetUp) {
  for (const auto& [name, xs] : std::vector<std::pair<std::string, std::vector<double>>>{
           {"capillary_one_cell.toml", {3e-6}},
           {"capillary_two_cells.toml", {3e-6, 8e-6}},
           {"capillary_three_cells.toml", {3e-6, 8e-6, 13e-6}}}) {
    const ParseResult r = parseSceneFile(kScenes + "/" + name);
    ASSERT_TRUE(r.ok()) << name << "\n" << formatAll(r.errors);
    const SceneSpec& s = *r.spec;
    EXPECT_EQ(s.length, 5e-5) << name;
    EXPECT_EQ(s.height, 9.6e-6) << name;
    EXPECT_EQ(s.dx, 2e-7) << name;
    EXPECT_EQ(s.plasma.density, 1025.0) << name;
    EXPECT_EQ(s.cytoplasm.density, 1050.0) << name;
    EXPECT_EQ(s.membrane.density, 1098.0) << name;
    for (const PhaseSpec* p : {&s.plasma, &s.cytoplasm, &s.membrane})
      EXPECT_EQ(p->viscosity, 1e-3) << name;
    EXPECT_EQ(s.drive_mode, DriveMode::InletBand) << name;
    EXPECT_EQ(s.pressure_drop, 512.5) << name;
    EXPECT_EQ(s.band_width, 1e-6) << name;
    EXPECT_EQ(s.expected_speed, 0.05) << name;
    // The stiffer fluid (c0 = 28.3 m/s) keeps the density deviation below 1 %; its acoustic
    // limit 0.35 h / (c0 + |v|max) is 2.965e-9 s at rest, just above the springs' 2.963e-9 s, and
    // binds once the flow exceeds 0.07 m/s (the runs reach 0.11 m/s).
    EXPECT_EQ(s.sound_speed_factor, 40.0) << name;
    EXPECT_EQ(dtLimits(s, derive(s), 0.0).binding(), DtLimit::Membrane) << name;
    EXPECT_EQ(dtLimits(s, derive(s), 0.11).binding(), DtLimit::Acoustic) << name;
    EXPECT_EQ(s.end_time, 4e-4) << name;
    // Adaptive step (~2.96e-9 s); the paper's fixed 1e-9 s is a --set away.
    EXPECT_EQ(s.dt, 0.0) << name;
    EXPECT_EQ(s.output_interval, 1e-5) << name;
    EXPECT_EQ(s.left.type, SideType::Periodic) << name;
    EXPECT_EQ(s.bottom.type, SideType::Wall) << name;
    ASSERT_EQ(s.cells.size(), xs.size()) << name;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      EXPECT_EQ(s.cells[i].center, Vec2(xs[i], 4.8e-6)) << name << " cell " << i;
      EXPECT_EQ(s.cells[i].orientation, 90.0) << name;
      EXPECT_EQ(s.cells[i].radius, 2.8e-6) << name;
      EXPECT_EQ(s.cells[i].area_ratio, 0.54) << name;
    }
  }
}

TEST(SceneCheck, StenosisAndShearScenesAreTheIssuesSetUps) {
  const ParseResult st = parseSceneFile(kScenes + "/stenosis_two_cells.toml");
  ASSERT_TRUE(st.ok()) << formatAll(st.errors);
  EXPECT_EQ(st.spec->length, 6e-5);
  EXPECT_EQ(st.spec->height, 9.6e-6);
  EXPECT_EQ(st.spec->stenosis_throat, 5.6e-6);
  EXPECT_EQ(st.spec->stenosis_length, 1e-5);
  EXPECT_EQ(st.spec->stenosis_center, 3e-5);
  EXPECT_EQ(st.spec->pressure_drop, 615.0);
  ASSERT_EQ(st.spec->cells.size(), 2u);
  EXPECT_EQ(st.spec->cells[0].center.x(), 3e-6);
  EXPECT_EQ(st.spec->cells[1].center.x(), 8e-6);
  // The step of all three: adaptive, with the membrane in sub-steps, so that the acoustic limit
  // (3.86e-9 s at rest) sets it, with 2 sub-steps of the springs' 2.96e-9 s; the paper's fixed
  // 1e-9 s is a --set away (docs/results/speed.md, "The stenosis at the adaptive step").
  auto expectSubsteppedStep = [](const SceneSpec& s, const char* file) {
    EXPECT_EQ(s.dt, 0.0) << file;
    EXPECT_EQ(s.membrane_substeps, 0) << file;
    const DtLimits l = dtLimits(s, derive(s), 0.0);
    EXPECT_EQ(l.binding(), DtLimit::Acoustic) << file;
    EXPECT_EQ(l.membrane_substeps, 2) << file;
  };
  expectSubsteppedStep(*st.spec, "stenosis_two_cells.toml");
  // The single-cell cases of Fig. 26: the same capillary, one cell at l1 = 8 um and at 3 um.
  for (const auto& [file, l1] : {std::pair{"stenosis_one_cell_l1_8.toml", 8e-6},
                                 std::pair{"stenosis_one_cell_l1_3.toml", 3e-6}}) {
    const ParseResult one = parseSceneFile(kScenes + "/" + file);
    ASSERT_TRUE(one.ok()) << formatAll(one.errors);
    EXPECT_EQ(one.spec->stenosis_throat, 5.6e-6) << file;
    EXPECT_EQ(one.spec->pressure_drop, 615.0) << file;
    ASSERT_EQ(one.spec->cells.size(), 1u) << file;
    EXPECT_EQ(one.spec->cells[0].center.x(), l1) << file;
    expectSubsteppedStep(*one.spec, file);
  }

  const ParseResult sh = parseSceneFile(kScenes + "/shear_s06.toml");
  ASSERT_TRUE(sh.ok()) << formatAll(sh.errors);
  EXPECT_EQ(sh.spec->top.velocity, Vec2(0.05, 0.0));
  EXPECT_EQ(sh.spec->bottom.velocity, Vec2(-0.05, 0.0));
  EXPECT_EQ(sh.spec->left.type, SideType::Periodic);
  EXPECT_EQ(sh.spec->length, 3e-5);
  EXPECT_EQ(sh.spec->height, 1.4e-5);
  EXPECT_LE(2 * kHealthyRadius / sh.spec->height, 0.4 + 1e-12);  // confinement 2 R0 / W
  // The issue allows walls faster than the paper's 2e-3 m/s while Re = rho gamma_dot R0^2 / mu
  // stays below 0.1, and asks for a strain gamma_dot t of 20.
  const double shear_rate =
      (sh.spec->top.velocity.x() - sh.spec->bottom.velocity.x()) / sh.spec->height;
  const double r0 = kHealthyRadius;
  EXPECT_LT(sh.spec->plasma.density * shear_rate * r0 * r0 / sh.spec->plasma.viscosity, 0.1);
  EXPECT_NEAR(shear_rate * sh.spec->end_time, 20.0, 1e-9);  // rounding of the decimal inputs
  ASSERT_EQ(sh.spec->cells.size(), 1u);
  EXPECT_EQ(sh.spec->cells[0].center, Vec2(1.5e-5, 7e-6));
  EXPECT_EQ(sh.spec->cells[0].orientation, 0.0);
  EXPECT_EQ(sh.spec->cells[0].area_ratio, 0.6);
}

TEST(SceneCheck, ShippedScenesAreTheMorrisSetUp) {
  const ParseResult p = parseSceneFile(kScenes + "/poiseuille.toml");
  const ParseResult c = parseSceneFile(kScenes + "/couette.toml");
  ASSERT_TRUE(p.ok() && c.ok());
  for (const SceneSpec* s : {&*p.spec, &*c.spec}) {
    EXPECT_EQ(s->height, 1e-3);
    EXPECT_EQ(s->length, 2.5e-4);
    EXPECT_EQ(s->dx, 2.5e-5);
    EXPECT_EQ(s->plasma.density, 1000.0);
    EXPECT_EQ(s->plasma.viscosity, 1e-3);
    EXPECT_EQ(s->expected_speed, 2.5e-5);
    EXPECT_EQ(s->end_time, 1.5);
    EXPECT_EQ(s->output_interval, 0.0225);
    EXPECT_EQ(s->left.type, SideType::Periodic);
    EXPECT_EQ(s->bottom.type, SideType::Wall);
    EXPECT_EQ(s->top.type, SideType::Wall);
  }
  EXPECT_EQ(p.spec->body_force, Vec2(2e-4, 0.0));
  EXPECT_EQ(p.spec->top.velocity, Vec2::Zero());
  EXPECT_EQ(c.spec->body_force, Vec2::Zero());
  EXPECT_EQ(c.spec->top.velocity, Vec2(2.5e-5, 0.0));
}

TEST(SceneCheck, PeriodicAndWallOnTheSameAxisIsRejected) {
  const auto errors = checkErrors("[boundary.left]\ntype = \"wall\"\n");
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  EXPECT_EQ(errors[0].format(),
            "test.toml:10:1: boundary.left.type: periodic and walled on the same axis: "
            "boundary.left is a wall but boundary.right is periodic; make both periodic or both "
            "walls");
}

TEST(SceneCheck, VelocityOnAPeriodicSideIsRejected) {
  const auto errors = checkErrors("[boundary.right]\nvelocity = [0, 0]\n");
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  EXPECT_EQ(errors[0].format(),
            "test.toml:10:1: boundary.right.velocity: a velocity is given for a periodic side; "
            "only walls have a velocity");
}

TEST(SceneCheck, WallVelocityNormalToTheWallIsRejected) {
  const auto errors = checkErrors("[boundary.top]\nvelocity = [1e-5, 1e-6]\n");
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  EXPECT_EQ(errors[0].key, "boundary.top.velocity");
  EXPECT_EQ(errors[0].reason,
            "a wall velocity must be tangential: the top wall may only have vx, but vy = 1e-06 m/s "
            "(walls do not move normally)");
}

TEST(SceneCheck, WallFasterThanTheExpectedSpeedIsRejected) {
  const auto errors = checkErrors("[boundary.bottom]\nvelocity = [-1e-4, 0]\n");
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  EXPECT_EQ(errors[0].reason,
            "wall speed 1e-04 m/s exceeds sph.expected_speed = 2.5e-05 m/s; raise "
            "sph.expected_speed so that the sound speed covers it");
}

TEST(SceneCheck, DxNotDividingTheDomainIsRejected) {
  const ParseResult r = parseSceneString(minimalWith(2, "length = 2.6e-4"), "test.toml");
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  const auto errors = checkScene(*r.spec);
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  EXPECT_EQ(errors[0].format(),
            "test.toml:4:1: domain.dx: dx does not divide the domain: length / dx = 10.4 is not a "
            "whole number");
}

TEST(SceneCheck, DecimalSpacingsThatDivideWithinRoundingAreAccepted) {
  // 0.7 / 0.1 and 0.6 / 0.1 are whole only to within rounding in binary (6.999999999999999).
  SceneSpec s = parsedSpec();
  s.length = 0.7;
  s.height = 0.6;
  s.dx = 0.1;
  s.expected_speed = 1.0;
  s.end_time = 10;
  EXPECT_TRUE(checkScene(s).empty()) << formatAll(checkScene(s));
}

TEST(SceneCheck, UnresolvedChannelIsRejected) {
  const ParseResult r =
      parseSceneString(minimalWith(3, "height = 7.5e-5"), "test.toml");  // 3 particles across
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  const auto errors = checkScene(*r.spec);
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  EXPECT_EQ(errors[0].format(),
            "test.toml:4:1: domain.dx: channel not resolved: 3 particles across the height between "
            "the walls, at least 4 needed; reduce dx");
}

TEST(SceneCheck, PeriodicStripShorterThanTwiceTheReachIsRejected) {
  // 2 (2h + skin dx) = 2 (2.4 + 0.3) dx = 5.4 dx; 5 dx is too short.
  const ParseResult r = parseSceneString(minimalWith(2, "length = 1.25e-4"), "test.toml");
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  const auto errors = checkScene(*r.spec);
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  EXPECT_EQ(errors[0].key, "domain.length");
  EXPECT_EQ(errors[0].line, 2);
  EXPECT_EQ(errors[0].reason,
            "periodic length 0.000125 m is shorter than 2 (2h + skin dx) = 0.000135 m, so the "
            "minimum image is not unique; lengthen the domain or reduce dx");
}

TEST(SceneCheck, DtAboveTheStabilityLimitNamesTheBindingLimit) {
  // Viscous limit 0.125 h^2 rho / mu = 0.125 (3e-5)^2 1025 / 1e-3 = 1.153125e-4 s binds
  // (acoustic 3.8e-2 s); the message rounds computed values to 4 digits.
  const ParseResult r = parseSceneString(minimalWith(8, "end = 1.5\ndt = 1e-3"), "test.toml");
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  const auto errors = checkScene(*r.spec);
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  EXPECT_EQ(errors[0].key, "time.dt");
  EXPECT_EQ(errors[0].line, 9);
  EXPECT_EQ(errors[0].reason,
            "dt = 0.001 s is above the stability limit: the viscous limit is 0.0001153 s; lower "
            "time.dt or set it to 0 for adaptive steps");
  EXPECT_EQ(derive(*r.spec).limits.binding(), DtLimit::Viscous);
}

TEST(SceneCheck, DtWithinTheStabilityLimitIsAccepted) {
  EXPECT_EQ(checkErrors("").size(), 0u);
  const ParseResult r = parseSceneString(minimalWith(8, "end = 1.5\ndt = 1e-4"), "test.toml");
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(checkScene(*r.spec).empty()) << formatAll(checkScene(*r.spec));
}

TEST(SceneCheck, OutputIntervalBeyondTheEndIsRejected) {
  const auto errors = checkErrors("[output]\ninterval = 2\n");
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  EXPECT_EQ(errors[0].format(),
            "test.toml:10:1: output.interval: output interval 2 s exceeds the end time 1.5 s; use "
            "at most the end time, or 0 for the end only");
}

TEST(SceneCheck, EmptyDomainIsRejected) {
  const ParseResult r = parseSceneString(minimalWith(2, "length = 1e-5"), "test.toml");
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  const auto errors = checkScene(*r.spec);
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  EXPECT_EQ(errors[0].format(),
            "test.toml:1:1: domain: empty domain: no fluid particle fits (length / dx = 0.4, "
            "height / dx = 40); dx must not exceed the domain");
}

TEST(SceneCheck, ErrorsOnDefaultedKeysHaveNoLine) {
  SceneSpec s = parsedSpec();
  s.top.velocity = Vec2(0.0, 1e-6);  // as the GUI might set it: no position in the file
  const auto errors = checkScene(s);
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  EXPECT_EQ(errors[0].format().rfind("test.toml: boundary.top.velocity: ", 0), 0u)
      << errors[0].format();
}

TEST(SceneCheck, OutOfRangeValuesSetInCodeAreRejected) {
  SceneSpec s = parsedSpec();
  s.cfl = 0.0;
  s.check_interval = 0;
  const auto errors = checkScene(s);
  ASSERT_EQ(errors.size(), 2u) << formatAll(errors);
  EXPECT_EQ(errors[0].key, "time.cfl");
  EXPECT_EQ(errors[1].key, "health.check_interval");
}

TEST(SceneCheck, AllSemanticErrorsAreCollected) {
  const auto errors = checkErrors(
      "[boundary.left]\ntype = \"wall\"\n"
      "[boundary.top]\nvelocity = [0, 1e-6]\n"
      "[output]\ninterval = 2\n");
  EXPECT_EQ(errors.size(), 3u) << formatAll(errors);
}

// ---- Semantic checks: drive, stenosis and cells -------------------------------------------------

TEST(SceneCheck, PapersCapillaryWithTwoCellsChecksClean) {
  EXPECT_TRUE(checkText(kCapillary).empty()) << formatAll(checkText(kCapillary));
}

TEST(SceneCheck, InletBandWithoutAPressureDropIsRejected) {
  const SceneError e = onlyCheckError(checkText(withLine(kCapillary, 12, "pressure_drop = 0")));
  EXPECT_EQ(e.format(),
            "test.toml:12:1: drive.pressure_drop: an inlet_band drive needs pressure_drop > 0 (the "
            "inlet pressure, outlet 0), got 0 Pa");
}

TEST(SceneCheck, InletBandNeedsAPeriodicXAxis) {
  const SceneError e = onlyCheckError(checkText(
      kCapillary + "[boundary.left]\ntype = \"wall\"\n[boundary.right]\ntype = \"wall\"\n"));
  EXPECT_EQ(e.format(),
            "test.toml:11:1: drive.mode: an inlet_band drive needs a periodic x axis, so that the "
            "plasma leaving at x = length re-enters through the band at x = 0; make "
            "boundary.left and boundary.right periodic");
}

TEST(SceneCheck, InletBandNotShorterThanTheDomainIsRejected) {
  const SceneError e = onlyCheckError(checkText(withLine(kCapillary, 13, "band_width = 5e-5")));
  EXPECT_EQ(e.format(),
            "test.toml:13:1: drive.band_width: band width 5e-05 m is not shorter than the domain "
            "length 5e-05 m; the band 0 <= x < band_width is a strip at the inlet");
}

TEST(SceneCheck, InletBandNarrowerThanDxIsRejected) {
  const SceneError e = onlyCheckError(checkText(withLine(kCapillary, 13, "band_width = 1e-7")));
  EXPECT_EQ(e.reason,
            "band width 1e-07 m is narrower than dx = 2e-07 m, so the band may hold no particle "
            "column; use at least dx");
}

TEST(SceneCheck, PressureDropWithAUniformDriveIsRejected) {
  const SceneError e = onlyCheckError(checkText(withLine(kCapillary, 11, "mode = \"uniform\"")));
  EXPECT_EQ(e.format(),
            "test.toml:12:1: drive.pressure_drop: has no effect with drive.mode = \"uniform\"; set "
            "drive.mode = \"inlet_band\" to drive the flow by a pressure drop, or remove it");
}

TEST(SceneCheck, BodyForceWithAnInletBandIsRejected) {
  const SceneError e =
      onlyCheckError(checkText(withLine(kCapillary, 13, "band_width = 1e-6\nbody_force = [1, 0]")));
  EXPECT_EQ(e.format(),
            "test.toml:14:1: drive.body_force: has no effect with drive.mode = \"inlet_band\", "
            "which drives the flow by drive.pressure_drop; set drive.mode = \"uniform\" or "
            "remove it");
}

TEST(SceneCheck, StenosisLengthWithoutAThroatIsRejected) {
  const SceneError e = onlyCheckError(checkErrors("[stenosis]\nlength = 1e-4\n"));
  EXPECT_EQ(e.format(),
            "test.toml:10:1: stenosis.length: has no effect while stenosis.throat = 0 (a straight "
            "channel); set stenosis.throat, or remove it");
}

// kMinimal (a 0.25 x 1 mm channel) with a stenosis of throat 0.5 mm over its whole length.
const std::string kStenosis =
    "[stenosis]\n"         // 9
    "throat = 5e-4\n"      // 10
    "length = 2.5e-4\n"    // 11
    "center = 1.25e-4\n";  // 12

TEST(SceneCheck, StenosisOfTheWholeLengthIsAccepted) {
  EXPECT_TRUE(checkErrors(kStenosis).empty()) << formatAll(checkErrors(kStenosis));
}

TEST(SceneCheck, StenosisNeedsBottomAndTopWalls) {
  const auto errors = checkErrors(
      kStenosis + "[boundary.bottom]\ntype = \"periodic\"\n[boundary.top]\ntype = \"periodic\"\n");
  const SceneError e = onlyCheckError(errors);
  EXPECT_EQ(e.format(),
            "test.toml:10:1: stenosis.throat: a stenosis narrows the bottom and top walls, but "
            "boundary.bottom and boundary.top are periodic; make boundary.bottom and boundary.top "
            "walls");
}

TEST(SceneCheck, ThroatNotNarrowerThanTheChannelIsRejected) {
  const SceneError e = onlyCheckError(checkErrors(withLine(kStenosis, 2, "throat = 1e-3")));
  EXPECT_EQ(e.reason,
            "throat 0.001 m is not narrower than the channel height 0.001 m; use a smaller throat, "
            "or 0 for a straight channel");
}

TEST(SceneCheck, UnresolvedThroatIsRejected) {
  const SceneError e = onlyCheckError(checkErrors(withLine(kStenosis, 2, "throat = 7.5e-5")));
  EXPECT_EQ(e.reason,
            "throat not resolved: 3 particle spacings across the throat, at least 4 needed; reduce "
            "dx");
}

TEST(SceneCheck, StenosisWithoutALengthIsRejected) {
  const SceneError e = onlyCheckError(checkErrors(withLine(kStenosis, 3, "length = 0")));
  EXPECT_EQ(e.format(),
            "test.toml:11:1: stenosis.length: a stenosis (throat 5e-04 m) needs length > 0, got 0 "
            "m");
}

TEST(SceneCheck, ConstrictionLeavingTheDomainIsRejected) {
  const SceneError e = onlyCheckError(checkErrors(withLine(kStenosis, 4, "center = 1e-4")));
  EXPECT_EQ(e.format(),
            "test.toml:12:1: stenosis.center: the constriction center -+ length/2 = [-2.5e-05, "
            "0.000225] m leaves the domain [0, 0.00025] m; move stenosis.center or shorten "
            "stenosis.length");
}

TEST(SceneCheck, DxThatDoesNotResolveTheMembraneIsRejected) {
  const SceneError e = onlyCheckError(checkText(withLine(kCapillary, 4, "dx = 4e-7")));
  EXPECT_EQ(e.format(),
            "test.toml:4:1: domain.dx: dx = 4e-07 m does not resolve the membrane of cells[0]: "
            "its spring length 2 pi r_c / 88 is 1.999e-07 m, and dx may be at most 1.5 times "
            "that, 2.999e-07 m; reduce dx, or use fewer nodes (cells[].nodes)");
}

TEST(SceneCheck, CellCrossingAWallIsRejected) {
  const SceneError e = onlyCheckError(checkText(withLine(kCapillary, 15, "center = [3e-6, 2e-6]")));
  EXPECT_EQ(e.format(),
            "test.toml:15:1: cells[0].center: cells[0] leaves the channel: its rest shape crosses "
            "the bottom wall by 1.809 um; every node of its rest shape (rotated by its "
            "orientation) must be at least dx = 0.2 um from the wall surface");
}

TEST(SceneCheck, CellCloserThanDxToAWallIsRejected) {
  const SceneError e =
      onlyCheckError(checkText(withLine(kCapillary, 17, "center = [8e-6, 5.7e-6]")));
  EXPECT_EQ(
      e.format(),
      "test.toml:17:1: cells[1].center: cells[1] is too close to the top wall: its rest "
      "shape comes within 0.09079 um of the wall surface; every node of its rest shape (rotated "
      "by its orientation) must be at least dx = 0.2 um from the wall surface");
}

TEST(SceneCheck, CellLyingAlongTheChannelFitsWhereAnUprightOneWouldNot) {
  // Upright, the 7.6 um cell does not fit a 7 um channel; lying along x (orientation 0) it does.
  const std::string head = withLine(firstLines(kCapillary, 13), 3, "height = 7e-6");
  const std::string upright =
      head + "[[cells]]\ncenter = [3e-6, 3.5e-6]\n[[cells]]\ncenter = [8e-6, 3.5e-6]\n";
  const std::string flat = head +
                           "[[cells]]\ncenter = [4e-6, 3.5e-6]\norientation = 0\n"
                           "[[cells]]\ncenter = [14e-6, 3.5e-6]\norientation = 0\n";
  EXPECT_EQ(checkText(upright).size(), 2u) << formatAll(checkText(upright));
  EXPECT_TRUE(checkText(flat).empty()) << formatAll(checkText(flat));
}

TEST(SceneCheck, CellLongerThanThePeriodicLengthIsRejected) {
  // Lying along x the cell is 7.6 um long; with dx to its own image it needs 7.8 um.
  const std::string head = withLine(firstLines(kCapillary, 13), 2, "length = 7.8e-6");
  const SceneError e =
      onlyCheckError(checkText(head + "[[cells]]\ncenter = [3.9e-6, 4.8e-6]\norientation = 0\n"));
  EXPECT_EQ(e.format(),
            "test.toml:15:1: cells[0].center: cells[0] does not fit the periodic length: its rest "
            "shape is 7.618 um across x, which with dx = 0.2 um to its own periodic image needs "
            "7.818 um, but domain.length is 7.8 um");
}

TEST(SceneCheck, IntersectingCellsAreRejectedNamingBoth) {
  const SceneError e =
      onlyCheckError(checkText(withLine(kCapillary, 17, "center = [4e-6, 4.8e-6]")));
  EXPECT_EQ(e.format(),
            "test.toml:17:1: cells[1].center: cells[1] overlaps cells[0]: their rest shapes "
            "intersect (a node of one lies inside the other; smallest node-to-membrane distance "
            "0.06149 um); their membranes must stay at least dx = 0.2 um apart");
}

TEST(SceneCheck, CellsCloserThanDxAreRejectedWithTheirDistance) {
  // Upright cells are 2.117 um thick: centres 2.2 um apart leave a gap of about 0.08 um.
  const SceneError e =
      onlyCheckError(checkText(withLine(kCapillary, 17, "center = [5.2e-6, 4.8e-6]")));
  EXPECT_EQ(
      e.format(),
      "test.toml:17:1: cells[1].center: cells[1] overlaps cells[0]: their rest shapes come "
      "within 0.08336 um of each other; their membranes must stay at least dx = 0.2 um apart");
}

// A bending constant 1e-5 of the healthy one leaves the ring's energy so flat that Newton's
// method stops at its 500 iterations with forces far above the tolerance (measured: about
// 85 K_b / r_c left); the check refuses the cell rather than seed a shape that is not at rest.
TEST(SceneCheck, RestShapeThatDidNotConvergeIsRefused) {
  const std::vector<SceneError> errors =
      checkText(withLine(kCapillary, 17, "center = [10e-6, 4.8e-6]\nbending_stiffness = 5e-15"));
  ASSERT_EQ(errors.size(), 1u) << formatAll(errors);
  const std::string m = errors[0].format();
  EXPECT_NE(m.find("cells[1].nodes: the rest shape of cells[1] did not converge: after 500 Newton "
                   "iterations the largest force on a node is "),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("use fewer nodes (cells[].nodes), or a larger bending_stiffness"), std::string::npos) << m;
}

// The distinct rest shapes of a scene are bounded together (kMaxRestShapeNodes): twelve cells of
// 88 nodes, each with its own bending constant, ask for 1056 nodes of minimisation; cells that
// differ only in size share one shape and cost nothing more.
TEST(SceneCheck, TooManyDistinctRestShapesAreRefusedAndSizesShareOne) {
  const std::string head = withLine(firstLines(kCapillary, 13), 2, "length = 200e-6");
  std::string distinct = head, sized = head;
  for (int i = 0; i < 12; ++i) {
    const std::string center = "center = [" + std::to_string(8 + 16 * i) + "e-6, 4.8e-6]\norientation = 0\n";
    distinct += "[[cells]]\n" + center + "bending_stiffness = " + std::to_string(5 + i) + "e-10\n";
    sized += "[[cells]]\n" + center + "radius = " + std::to_string(2.5 + 0.05 * i) + "e-6\n";
  }
  const SceneError e = onlyCheckError(checkText(distinct));
  EXPECT_EQ(e.format(),
            "test.toml:14:1: cells[0].nodes: 12 distinct rest shapes of 1056 nodes together, more "
            "than the 1000 rbcflow minimises for one scene; give cells the same area ratio, nodes "
            "and stiffness ratios K_l/K_b, K_s/K_b, or fewer nodes");
  EXPECT_TRUE(checkText(sized).empty()) << formatAll(checkText(sized));
}

TEST(SceneCheck, CellsAsCloseAsThePapersSpacingAreAccepted) {
  // l2 = 3 um (paper §3.3), the closest spacing the paper studies.
  EXPECT_TRUE(checkText(withLine(kCapillary, 17, "center = [6e-6, 4.8e-6]")).empty());
}

TEST(SceneCheck, CellsOverlappingAcrossThePeriodicBoundaryAreRejected) {
  const SceneError e = onlyCheckError(checkText(withLine(
      withLine(kCapillary, 15, "center = [0.5e-6, 4.8e-6]"), 17, "center = [49.6e-6, 4.8e-6]")));
  EXPECT_EQ(e.key, "cells[1].center");
  EXPECT_EQ(e.reason.rfind("cells[1] overlaps cells[0]: their rest shapes intersect", 0), 0u)
      << e.reason;
}

TEST(SceneCheck, CellThickerThanTheThroatIsRejected) {
  const SceneError e = onlyCheckError(checkText(
      firstLines(kCapillary, 15) + "[stenosis]\nthroat = 2e-6\nlength = 1e-5\ncenter = 3e-5\n"));
  EXPECT_EQ(e.format(),
            "test.toml:14:1: cells[0].radius: cells[0] cannot pass the stenosis: its rest-shape "
            "thickness 2.117 um (the narrowest it can squeeze to without compressing its area) "
            "exceeds the throat diameter stenosis.throat = 2 um");
}

TEST(SceneCheck, CellInTheThroatIsCheckedAgainstTheNarrowedWalls) {
  // Upright (7.6 um) at the 5.6 um throat it crosses the walls; far from the throat it fits.
  const std::string stenosis = "[stenosis]\nthroat = 5.6e-6\nlength = 1e-5\ncenter = 3e-5\n";
  const SceneError e =
      onlyCheckError(checkText(withLine(kCapillary, 17, "center = [30e-6, 4.8e-6]") + stenosis));
  EXPECT_EQ(e.key, "cells[1].center");
  EXPECT_EQ(e.reason.rfind("cells[1] leaves the channel: its rest shape crosses the ", 0), 0u)
      << e.reason;
  EXPECT_TRUE(checkText(kCapillary + stenosis).empty())
      << formatAll(checkText(kCapillary + stenosis));
}

TEST(SceneCheck, ErrorOnADefaultedCellKeyPointsAtItsBlock) {
  SceneSpec s = parseSceneString(kCapillary, "test.toml").spec.value();
  s.cells[1].radius = -1.0;  // as the GUI might set it
  const SceneError e = onlyCheckError(checkScene(s));
  EXPECT_EQ(e.format(), "test.toml:16:1: cells[1].radius: out of range: got -1 m, allowed > 0 m");
}

// ---- Writing the resolved scene ----------------------------------------------------------------

TEST(SceneWrite, RoundTripOfDefaultsIsBitIdentical) {
  // A default SceneSpec with its required keys set (their placeholders, 0, are out of range).
  SceneSpec s;
  s.length = 2.5e-4;
  s.height = 1e-3;
  s.dx = 2.5e-5;
  s.expected_speed = 2.5e-5;
  s.end_time = 1.5;
  expectSameSpec(roundTrip(s), s);
}

TEST(SceneWrite, RoundTripOfAShippedSceneIsBitIdentical) {
  const ParseResult r = parseSceneFile(kScenes + "/couette.toml");
  ASSERT_TRUE(r.ok()) << formatAll(r.errors);
  expectSameSpec(roundTrip(*r.spec), *r.spec);
}

TEST(SceneWrite, RoundTripOfAwkwardValuesIsBitIdentical) {
  SceneSpec s = parsedSpec();
  s.length = 0.1 + 0.2;  // 0.30000000000000004
  s.height = 1.0 / 3.0;
  s.dx = 1e-300;
  s.plasma.viscosity = -0.0;                  // keeps its sign
  s.cytoplasm.density = 1e22;                 // integral, beyond int64: must stay a float
  s.body_force = Vec2(-5e-324, 123456789.0);  // smallest denormal
  s.name = "quote \" back\\slash\ttab";
  s.check_interval = 2147483647;
  expectSameSpec(roundTrip(s), s);
  EXPECT_EQ(roundTrip(s).name, s.name);
}

TEST(SceneWrite, NumbersUseTheShortestRoundTripForm) {
  const ParseResult r = parseSceneFile(kScenes + "/poiseuille.toml");
  ASSERT_TRUE(r.ok());
  const std::string text = writeSceneToml(*r.spec);
  EXPECT_NE(text.find("dx = 2.5e-05"), std::string::npos) << text;
  EXPECT_NE(text.find("viscosity = 0.001"), std::string::npos) << text;
  EXPECT_NE(text.find("density = 1000.0"), std::string::npos) << text;
  EXPECT_NE(text.find("body_force = [2e-04, 0.0]"), std::string::npos) << text;
  EXPECT_EQ(text.find("99999"), std::string::npos) << text;
  EXPECT_EQ(formatNumber(1e-6), "1e-06");
}

TEST(SceneWrite, RoundTripOfThreeCellsAStenosisAndAnInletBandIsBitIdentical) {
  SceneSpec s = parseSceneString(kCapillary, "test.toml").spec.value();
  s.cells.push_back(CellSpec{});
  s.cells[2].center = Vec2(13e-6 + 1e-22, 1.0 / 3.0 * 1e-5);
  s.cells[2].orientation = -37.3;
  s.cells[2].radius = 0.1 + 0.2;
  s.cells[2].area_ratio = 0.7000000000000001;
  s.cells[2].k_b = 5e-10 * 0.01;
  s.cells[2].k_l = 5e-8 * 3;
  s.cells[2].k_s = 1e-5 / 3;
  s.cells[0].k_b = 2.5e-8;
  s.stenosis_throat = 5.6e-6;
  s.stenosis_length = 1e-5;
  s.stenosis_center = 3e-5;
  s.repulsion_strength = 0.05 * 0.05;
  s.membrane.viscosity = 6e-3;
  const SceneSpec back = roundTrip(s);
  expectSameSpec(back, s);
  EXPECT_EQ(back.drive_mode, DriveMode::InletBand);
}

TEST(SceneWrite, OneBlockPerCellWithEveryKey) {
  SceneSpec s = parseSceneString(kCapillary, "test.toml").spec.value();
  s.cells.push_back(s.cells[1]);
  const std::string text = writeSceneToml(s);
  std::size_t blocks = 0;
  for (std::size_t at = text.find("\n[[cells]]"); at != std::string::npos;
       at = text.find("\n[[cells]]", at + 1))
    ++blocks;
  EXPECT_EQ(blocks, 3u) << text;
  EXPECT_NE(text.find("[[cells]]  # cells[2]\n"), std::string::npos) << text;
  const std::size_t last = text.find("[[cells]]  # cells[2]");
  for (const ParamInfo& p : sceneParams())
    if (!p.array().empty())
      EXPECT_NE(text.find(std::string("\n") + p.name() + " = ", last), std::string::npos) << p.key;
}

TEST(SceneWrite, KeysWithoutMeaningAreLeftOutOnlyAtTheirDefault) {
  // A uniform drive has no pressure drop or band; an inlet band has no body force; no throat, no
  // stenosis length or centre.
  const std::string uniform = writeSceneToml(parsedSpec());
  for (const char* absent : {"\npressure_drop = ", "\nband_width = ", "\ncenter = "})
    EXPECT_EQ(uniform.find(absent), std::string::npos) << absent << "\n" << uniform;
  const std::size_t stenosis = uniform.find("[stenosis]\n");
  ASSERT_NE(stenosis, std::string::npos) << uniform;
  const std::string section = uniform.substr(stenosis, uniform.find("\n\n", stenosis) - stenosis);
  EXPECT_NE(section.find("\nthroat = 0.0"), std::string::npos) << section;
  EXPECT_EQ(section.find("\nlength = "), std::string::npos) << section;
  EXPECT_NE(uniform.find("\nbody_force = "), std::string::npos);
  const std::string band = writeSceneToml(parseSceneString(kCapillary, "t").spec.value());
  EXPECT_EQ(band.find("\nbody_force = "), std::string::npos) << band;
  EXPECT_NE(band.find("\npressure_drop = 512.5"), std::string::npos) << band;

  // A value that does not apply is still written when it is not the default, so that even a spec
  // the checks reject reads back the same.
  SceneSpec odd = parsedSpec();
  odd.pressure_drop = 100.0;
  odd.stenosis_center = 1e-4;
  EXPECT_NE(writeSceneToml(odd).find("\npressure_drop = 100.0"), std::string::npos);
  expectSameSpec(roundTrip(odd), odd);
}

TEST(SceneWrite, EveryApplicableKeyIsWrittenInItsSectionWithItsUnit) {
  SceneSpec s = parseSceneString(kCapillary, "test.toml").spec.value();
  s.stenosis_throat = 5.6e-6;  // so that every stenosis key applies
  const std::string text = writeSceneToml(s);
  for (const ParamInfo& p : sceneParams()) {
    if (!paramApplies(p, s)) continue;
    // Strings are built with std::string on the left: GCC 12 misreports "literal" + string.
    const std::string heading = p.array().empty() ? std::string("\n[") + p.section() + "]\n"
                                                  : std::string("\n[[") + p.array() + "]]";
    const std::size_t header = text.find(heading);
    ASSERT_NE(header, std::string::npos) << p.section();
    const std::size_t line = text.find(std::string("\n") + p.name() + " = ", header);
    ASSERT_NE(line, std::string::npos) << p.key;
    const std::string rest = text.substr(line + 1, text.find('\n', line + 1) - line - 1);
    EXPECT_NE(rest.find(std::string("# [") + p.unit + "]"), std::string::npos) << rest;
  }
}

// ---- Scene reference ---------------------------------------------------------------------------

TEST(SceneReference, CommittedDocsMatchTheParameterTable) {
  const std::string path = RBCFLOW_SOURCE_DIR "/docs/scene-reference.md";
  EXPECT_EQ(readFile(path), sceneReferenceMarkdown())
      << path << " is out of date with solver/scene/scene_params.cpp; regenerate it from the project "
      << "root with: rbcflow keys > docs/scene-reference.md";
}

TEST(SceneReference, ListsEveryKeyWithItsUnit) {
  const std::string md = sceneReferenceMarkdown();
  for (const ParamInfo& p : sceneParams())
    EXPECT_NE(md.find("| `" + p.key + "` | "), std::string::npos) << p.key;
  EXPECT_NE(md.find("| `sph.expected_speed` | number | m/s | > 0 | *required* |"),
            std::string::npos)
      << md;
}

}  // namespace
TEST(SceneCheck, UnknownOutputFieldIsRejectedWithTheKnownOnes) {
  const SceneError e = onlyCheckError(checkErrors("[output]\nfields = \"velocity, presure\"\n"));
  EXPECT_EQ(e.key, "output.fields");
  EXPECT_NE(e.format().find("unknown field 'presure' (known: kind, cell, velocity, speed, "
                            "pressure, density, density_deviation)"),
            std::string::npos)
      << e.format();
}

TEST(SceneCheck, ColourByALabelFieldIsRejected) {
  const SceneError e = onlyCheckError(checkErrors("[render]\ncolor_by = \"cell\"\n"));
  EXPECT_EQ(e.key, "render.color_by");
  EXPECT_NE(e.reason.find("cannot colour a frame"), std::string::npos) << e.reason;
  EXPECT_TRUE(checkErrors("[render]\ncolor_by = \"velocity\"\n").empty());
}

TEST(SceneCheck, MovieWithoutFramesIsRejected) {
  const SceneError e = onlyCheckError(checkErrors("[render]\nmovie = true\n"));
  EXPECT_EQ(e.key, "render.movie");
  EXPECT_NE(e.reason.find("set render.frames = true"), std::string::npos) << e.reason;
}

}  // namespace rbcflow
