// The report's findings checks on hand-made runs: each rule decides as it states, at its
// boundaries, and a finding whose runs are missing or too short is "not run", never a pass.
#include <gtest/gtest.h>

#include "app/findings.hpp"
#include "solver/cell_roles.hpp"

using namespace rbcflow;
using namespace rbcflow::app;

namespace {

const std::vector<double> kT = {0, 0.1, 0.2, 0.3, 0.4};  // [ms]

// A run of `n` cells whose series are given per cell; roles from the initial x.
StudyRun makeRun(const std::string& name, const std::vector<double>& x0,
                 const std::vector<std::vector<double>>& di,
                 const std::vector<std::vector<double>>& velocity,
                 const std::vector<std::vector<double>>& gap = {}, std::vector<double> t = kT) {
  StudyRun r;
  r.variation = name;
  r.status = "complete";
  SceneSpec s;
  s.cells.resize(x0.size());
  render::RunDiagnostics d;
  d.name = name;
  d.t = t;
  const auto roles = cellRoles(x0);
  for (std::size_t k = 0; k < x0.size(); ++k) {
    s.cells[k].center = Vec2(x0[k] * 1e-6, 4.8e-6);
    render::RunDiagnostics::Cell c;
    c.di = di[k];
    c.velocity_x = velocity[k];
    c.next_distance = gap.empty() ? std::vector<double>(t.size(), 0.0) : gap[k];
    c.dp = std::vector<double>(t.size(), 0.0);
    c.centroid_x = std::vector<double>(t.size(), x0[k]);
    c.inclination = std::vector<double>(t.size(), 0.0);
    c.role = roles[k];
    d.cells.push_back(c);
  }
  r.spec = s;
  r.diag = d;
  return r;
}

const Finding& find(const std::vector<Finding>& f, const std::string& id) {
  for (const Finding& x : f)
    if (x.id == id) return x;
  static Finding none;
  ADD_FAILURE() << "no finding " << id;
  return none;
}

// Three two-cell runs of §3.3 whose trailing cell's gap grows from l2 to l2 + growth(l2).
std::vector<StudyRun> spacingRuns(double gap3_at_04, double t_end = 0.4) {
  std::vector<StudyRun> runs;
  for (double l2 : {3.0, 5.0, 7.0}) {
    std::vector<double> t;
    for (double x : kT)
      if (x <= t_end + 1e-9) t.push_back(x);
    const double end = l2 == 3 ? gap3_at_04 : l2 + 0.5 * (7 - l2) / 4 + 0.3;
    std::vector<double> g, dl, dtr, v;
    for (double x : t) {
      g.push_back(l2 + (end - l2) * x / 0.4);
      dl.push_back(0.5 + 0.5 * x + 0.1 * (7 - l2) * x);
      dtr.push_back(0.5 + 0.5 * x - 0.1 * (7 - l2) * x);
      v.push_back(80);
    }
    runs.push_back(makeRun("l2_" + std::to_string(int(l2)), {3, 3 + l2}, {dtr, dl},
                           {v, std::vector<double>(t.size(), 81.0)}, {g, std::vector<double>(t.size(), 40.0)}, t));
  }
  return runs;
}

}  // namespace

TEST(CellRoles, NameCellsByTheirPlaceInTheFlow) {
  EXPECT_EQ(cellRoles({2.8}), (std::vector<std::string>{"single"}));
  EXPECT_EQ(cellRoles({3, 8}), (std::vector<std::string>{"trailing", "leading"}));
  EXPECT_EQ(cellRoles({8, 3}), (std::vector<std::string>{"leading", "trailing"}));
  EXPECT_EQ(cellRoles({3, 13, 8}), (std::vector<std::string>{"trailing", "leading", "middle"}));
}

// §3.3 c: the paper's 4.5 µm at 0.4 ms with its ±0.5 µm (the paper's own rounding).
TEST(Findings, TheGapFindingPassesWithinHalfAMicronOfThePaper) {
  EXPECT_EQ(find(checkFindings("3.3", spacingRuns(4.9)), "§3.3 c").verdict, Finding::Verdict::Pass);
  EXPECT_EQ(find(checkFindings("3.3", spacingRuns(4.1)), "§3.3 c").verdict, Finding::Verdict::Pass);
  const Finding f = find(checkFindings("3.3", spacingRuns(5.1)), "§3.3 c");
  EXPECT_EQ(f.verdict, Finding::Verdict::Fail);
  EXPECT_NE(f.numbers.find("5.10 µm"), std::string::npos) << f.numbers;
}

// Runs that stop before the paper's time cannot decide a number stated at that time.
TEST(Findings, RunsShorterThanThePapersTimeAreNotRunForItsNumbers) {
  const auto f = checkFindings("3.3", spacingRuns(4.5, 0.3));
  EXPECT_EQ(find(f, "§3.3 c").verdict, Finding::Verdict::NotRun);
  EXPECT_EQ(find(f, "§3.3 d").verdict, Finding::Verdict::NotRun);
  EXPECT_EQ(find(f, "§3.3 h").verdict, Finding::Verdict::NotRun);  // needs 0.7 ms
  // The orderings are still checked, at the runs' end, and say so.
  const Finding& a = find(f, "§3.3 a");
  EXPECT_EQ(a.verdict, Finding::Verdict::Pass) << a.numbers;
  EXPECT_NE(a.numbers.find("the runs' end"), std::string::npos) << a.numbers;
}

// §3.1: the ordering must hold at every row from 0.1 ms; one row against it fails it.
TEST(Findings, TheTwoCellOrderingMustHoldAtEveryRow) {
  const std::vector<double> single = {0.4, 0.6, 0.7, 0.8, 0.8};
  auto runs = [&](double leading_at_02) {
    return std::vector<StudyRun>{
        makeRun("one", {3}, {single}, {{0, 90, 90, 90, 90}}),
        makeRun("two", {3, 8}, {{0.4, 0.5, 0.6, 0.6, 0.6}, {0.4, 0.7, leading_at_02, 0.9, 0.9}},
                {{0, 80, 80, 80, 80}, {0, 85, 85, 85, 85}})};
  };
  const Finding pass = find(checkFindings("3.2", runs(0.8)), "§3.1 a");
  EXPECT_EQ(pass.verdict, Finding::Verdict::Pass) << pass.numbers;
  const Finding fail = find(checkFindings("3.2", runs(0.65)), "§3.1 a");
  EXPECT_EQ(fail.verdict, Finding::Verdict::Fail) << fail.numbers;
  EXPECT_NE(fail.numbers.find("-0.0500"), std::string::npos) << fail.numbers;
  EXPECT_EQ(find(checkFindings("3.2", runs(0.8)), "§3.1 b").verdict, Finding::Verdict::Pass);
  // Without the three-cell run, its findings are not run.
  EXPECT_EQ(find(checkFindings("3.2", runs(0.8)), "§3.2 a").verdict, Finding::Verdict::NotRun);
}

// A run that is not complete (no diagnostics handed over) decides nothing.
TEST(Findings, IncompleteRunsDecideNothing) {
  auto runs = spacingRuns(4.5);
  for (StudyRun& r : runs) r.diag.reset();
  for (const Finding& f : checkFindings("3.3", runs))
    EXPECT_EQ(f.verdict, Finding::Verdict::NotRun) << f.id << ": " << f.numbers;
  EXPECT_TRUE(checkFindings("", runs).empty());
}
