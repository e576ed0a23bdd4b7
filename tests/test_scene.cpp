// Tests of the scene model: parameter table, parser, semantic checks, writer and reference docs.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "solver/derived.hpp"
#include "solver/scene_check.hpp"
#include "solver/scene_error.hpp"
#include "solver/scene_params.hpp"
#include "solver/scene_parse.hpp"
#include "solver/scene_reference.hpp"
#include "solver/scene_write.hpp"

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

// kMinimal with `line` (1-based) replaced by `text`.
std::string minimalWith(int line, const std::string& text) {
  std::istringstream in(kMinimal);
  std::string out, l;
  for (int n = 1; std::getline(in, l); ++n) out += (n == line ? text : l) + "\n";
  return out;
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

// Every field of the table equal bit for bit.
void expectSameSpec(const SceneSpec& a, const SceneSpec& b) {
  for (const ParamInfo& p : sceneParams())
    EXPECT_TRUE(bitsEqual(p.get(a, 0), p.get(b, 0)))
        << p.key << ": " << formatTomlValue(p.get(a, 0)) << " vs " << formatTomlValue(p.get(b, 0));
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

TEST(SceneParams, GuiFlagsMarkViscosityAndBodyForceLiveAndGeometryRebuild) {
  for (const char* key :
       {"fluid.plasma.viscosity", "fluid.cytoplasm.viscosity", "drive.body_force"})
    EXPECT_TRUE(findSceneParam(key)->live_editable) << key;
  for (const char* key : {"domain.length", "domain.height", "domain.dx", "boundary.top.type"})
    EXPECT_TRUE(findSceneParam(key)->needs_rebuild) << key;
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

// ---- --set overrides ---------------------------------------------------------------------------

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
  for (const char* name : {"poiseuille.toml", "couette.toml"}) {
    const ParseResult r = parseSceneFile(kScenes + "/" + name);
    ASSERT_TRUE(r.ok()) << name << "\n" << formatAll(r.errors);
    EXPECT_TRUE(checkScene(*r.spec).empty()) << name << "\n" << formatAll(checkScene(*r.spec));
  }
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
  // (acoustic 2.7e-2 s); the message rounds computed values to 4 digits.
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

TEST(SceneWrite, EveryKeyIsWrittenInItsSectionWithItsUnit) {
  const std::string text = writeSceneToml(parsedSpec());
  for (const ParamInfo& p : sceneParams()) {
    // Strings are built with std::string on the left: GCC 12 misreports "literal" + string.
    const std::size_t header = text.find(std::string("\n[") + p.section() + "]\n");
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
      << path << " is out of date with solver/scene_params.cpp; regenerate it from the project "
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
}  // namespace rbcflow
