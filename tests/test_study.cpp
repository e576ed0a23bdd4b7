// Study files: one scene plus variations; every shipped study checks clean.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "app/studies/study.hpp"
#include "solver/scene/scene_check.hpp"
#include "solver/scene/scene_parse.hpp"

using namespace rbcflow;
namespace fs = std::filesystem;

namespace {

fs::path writeStudy(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("rbcflow_study_" + name + ".toml");
  std::ofstream(p) << text;
  return p;
}

}  // namespace

// Every variation of every study in assets/studies is a valid scene the solver can build.
TEST(Study, ShippedStudiesHaveOnlyValidVariations) {
  std::size_t studies = 0, variations = 0;
  for (const auto& entry : fs::directory_iterator(std::string(RBCFLOW_SOURCE_DIR) + "/assets/studies")) {
    if (entry.path().extension() != ".toml") continue;
    const StudyResult r = parseStudyFile(entry.path().string());
    ASSERT_TRUE(r.ok()) << entry.path() << ": " << r.errors[0].format();
    ++studies;
    for (const Variation& v : r.study.variations) {
      const ParseResult p = parseSceneFile(v.scene, v.overrides);
      ASSERT_TRUE(p.ok()) << v.name << ": " << p.errors[0].format();
      const auto errors = checkScene(*p.spec);
      EXPECT_TRUE(errors.empty()) << v.name << ": " << errors[0].format();
      ++variations;
    }
  }
  EXPECT_GE(studies, 7u);
  EXPECT_GE(variations, 30u);
}

// The findings key names one of the paper's sections the report knows; anything else is refused
// with the list.
TEST(Study, FindingsNameASectionOfThePaper) {
  const StudyResult ok = parseStudyFile(
      writeStudy("findings_ok", "findings = \"3.3\"\nscene = \"a.toml\"\n[[variation]]\nname = \"x\"\n").string());
  ASSERT_TRUE(ok.ok()) << ok.errors[0].format();
  EXPECT_EQ(ok.study.findings, "3.3");
  const fs::path bad = writeStudy("findings_bad", "findings = \"3.9\"\nscene = \"a.toml\"\n[[variation]]\nname = \"x\"\n");
  const StudyResult r = parseStudyFile(bad.string());
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].format().rfind(bad.string() + ":1:", 0), 0u) << r.errors[0].format();
  EXPECT_NE(r.errors[0].reason.find("\"3.6\""), std::string::npos) << r.errors[0].reason;
}

TEST(Study, VariationsInheritTheSceneAndResolveItAgainstTheStudyFolder) {
  const fs::path p = writeStudy("inherit", "scene = \"scenes/a.toml\"\n[[variation]]\nname = \"x\"\n"
                                            "set = [\"time.end=1\"]\n[[variation]]\nname = \"y\"\n"
                                            "scene = \"b.toml\"\n");
  const StudyResult r = parseStudyFile(p.string());
  ASSERT_TRUE(r.ok()) << r.errors[0].format();
  ASSERT_EQ(r.study.variations.size(), 2u);
  EXPECT_EQ(r.study.variations[0].scene, (p.parent_path() / "scenes/a.toml").string());
  EXPECT_EQ(r.study.variations[0].overrides, std::vector<std::string>{"time.end=1"});
  EXPECT_EQ(r.study.variations[1].scene, (p.parent_path() / "b.toml").string());
}

TEST(Study, ErrorsNameTheFileLineAndKey) {
  const fs::path p = writeStudy("errors", "scene = \"a.toml\"\ncolour = 1\n[[variation]]\n"
                                           "name = \"x\"\n[[variation]]\nname = \"x\"\n"
                                           "set = [1]\n");
  const StudyResult r = parseStudyFile(p.string());
  ASSERT_EQ(r.errors.size(), 3u);
  EXPECT_EQ(r.errors[0].format(), p.string() + ":2:1: colour: unknown key; a study has title, "
                                               "scene, findings, replicas, set and [[variation]] blocks");
  EXPECT_EQ(r.errors[1].key, "variation[1].set");
  EXPECT_EQ(r.errors[2].reason, "duplicate name 'x'");
}

// replicas: the study's count for every variation, a variation's own instead; only whole numbers
// from 1 to kMaxReplicas.
TEST(Study, ReplicasComeFromTheStudyOrTheVariation) {
  const fs::path p = writeStudy("replicas", "scene = \"a.toml\"\nreplicas = 3\n[[variation]]\n"
                                             "name = \"x\"\n[[variation]]\nname = \"y\"\n"
                                             "replicas = 1\n");
  const StudyResult r = parseStudyFile(p.string());
  ASSERT_TRUE(r.ok()) << r.errors[0].format();
  EXPECT_EQ(r.study.variations[0].replicas, 3);
  EXPECT_EQ(r.study.variations[1].replicas, 1);
  for (const char* bad : {"0", "101", "2.5", "\"4\""}) {
    const fs::path q = writeStudy("bad_replicas", std::string("scene = \"a.toml\"\nreplicas = ") +
                                                       bad + "\n[[variation]]\nname = \"x\"\n");
    const StudyResult e = parseStudyFile(q.string());
    ASSERT_EQ(e.errors.size(), 1u) << bad;
    EXPECT_EQ(e.errors[0].format(), q.string() + ":2:12: replicas: expected a whole number of "
                                                 "replicas from 1 to 100") << bad;
  }
}

// A top-level set applies to every variation, before the variation's own (which so wins).
TEST(Study, TopLevelSetComesBeforeEachVariationsOwn) {
  const fs::path p = writeStudy("top_set", "scene = \"a.toml\"\nset = [\"time.end=7e-4\"]\n"
                                            "[[variation]]\nname = \"x\"\n[[variation]]\nname = \"y\"\n"
                                            "set = [\"time.end=1e-4\", \"cells[0].radius=3e-6\"]\n");
  const StudyResult r = parseStudyFile(p.string());
  ASSERT_TRUE(r.ok()) << r.errors[0].format();
  EXPECT_EQ(r.study.variations[0].overrides, std::vector<std::string>{"time.end=7e-4"});
  EXPECT_EQ(r.study.variations[1].overrides,
            (std::vector<std::string>{"time.end=7e-4", "time.end=1e-4", "cells[0].radius=3e-6"}));
  const fs::path q = writeStudy("top_set_bad", "scene = \"a.toml\"\nset = \"time.end=1\"\n"
                                                "[[variation]]\nname = \"x\"\n");
  const StudyResult e = parseStudyFile(q.string());
  ASSERT_EQ(e.errors.size(), 1u);
  EXPECT_EQ(e.errors[0].format(), q.string() + ":2:7: set: expected an array of strings \"key.path=value\"");
}

TEST(Study, AStudyWithoutVariationsIsRejected) {
  const StudyResult r = parseStudyFile(writeStudy("empty", "scene = \"a.toml\"\n").string());
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].reason, "a study needs at least one [[variation]] block");
}
