// The report's findings checks on hand-made runs: each rule decides as it states, at its
// boundaries, and a finding whose runs are missing or too short is "not run", never a pass.
#include <gtest/gtest.h>

#include <cmath>

#include "app/studies/findings.hpp"
#include "solver/model/cell_roles.hpp"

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

// §3.3 c: the paper's 4.5 µm at 0.4 ms within ±0.25 µm (it states the gap to the nearest 0.5 µm).
TEST(Findings, TheGapFindingPassesWithinAQuarterMicronOfThePaper) {
  EXPECT_EQ(find(checkFindings("3.3", spacingRuns(4.7)), "§3.3 c").verdict, Finding::Verdict::Pass);
  EXPECT_EQ(find(checkFindings("3.3", spacingRuns(4.3)), "§3.3 c").verdict, Finding::Verdict::Pass);
  const Finding f = find(checkFindings("3.3", spacingRuns(4.8)), "§3.3 c");
  EXPECT_EQ(f.verdict, Finding::Verdict::Fail);
  EXPECT_NE(f.numbers.find("4.80 µm"), std::string::npos) << f.numbers;
}

// §3.3 h on runs to 0.8 ms whose DIs settle (rate after 0.6 ms 7 % of the early one): it passes
// in a channel the cells do not cross; when the leading cell (centre moving at 80 µm/ms from 8 µm)
// comes within 2 r_c of the inlet band at the seam of a 50 µm periodic capillary, at 0.45 ms, it
// is not run, with that time, since the band stops the cell and what follows is not the paper's.
TEST(Findings, TheSettlingFindingIsNotRunOnceACellReachesTheInletBand) {
  std::vector<double> t;
  for (int k = 0; k <= 8; ++k) t.push_back(0.1 * k);
  auto runsWith = [&](bool moving) {
    std::vector<StudyRun> runs;
    for (double l2 : {3.0, 5.0, 7.0}) {
      std::vector<double> lead, trail, v(t.size(), 80.0);
      for (double x : t) {
        lead.push_back(1.0 - 0.5 * std::exp(-x / 0.2) + 0.01 * (7 - l2));
        trail.push_back(0.7 - 0.3 * std::exp(-x / 0.2) - 0.01 * (7 - l2));
      }
      StudyRun r = makeRun("l2_" + std::to_string(int(l2)), {3, 3 + l2}, {trail, lead}, {v, v}, {}, t);
      r.spec->drive_mode = DriveMode::InletBand;
      r.spec->length = 50e-6;
      if (moving)
        for (auto& c : r.diag->cells)
          for (std::size_t i = 0; i < t.size(); ++i) c.centroid_x[i] += 80 * t[i];
      runs.push_back(std::move(r));
    }
    return runs;
  };
  EXPECT_EQ(find(checkFindings("3.3", runsWith(false)), "§3.3 h").verdict, Finding::Verdict::Pass);
  const Finding f = find(checkFindings("3.3", runsWith(true)), "§3.3 h");
  EXPECT_EQ(f.verdict, Finding::Verdict::NotRun);
  // 10 + 80 t + 5.6 >= 50 first at the row t = 0.5 ms (0.43 ms between rows).
  EXPECT_NE(f.numbers.find("inlet band at the periodic seam at 0.50 ms"), std::string::npos) << f.numbers;
}

// §3.4 with the leading K_b varied: keyed by its ratio to the other cell's K_b, so that a sweep
// at another spacing (stiffnesses rescaled by atResolution) is read the same; and a comparison
// of the softest against the healthy cell needs a softer run, not the healthy one twice.
TEST(Findings, StiffnessRunsAreKeyedByTheirRatioAndNeedBothSides) {
  auto run = [](double ratio, double scale, double lead_di, double trail_di, double v) {
    StudyRun r = makeRun("x" + std::to_string(ratio), {3, 8},
                         {std::vector<double>(5, trail_di), std::vector<double>(5, lead_di)},
                         {std::vector<double>(5, v), std::vector<double>(5, v + 1)});
    r.spec->cells[0].k_b = 5e-10 * scale;
    r.spec->cells[1].k_b = 5e-10 * scale * ratio;
    return r;
  };
  // At half the nodes (stiffness scale 0.5) the ratios are still 0.01, 1 and 50.
  const std::vector<StudyRun> runs = {run(0.01, 0.5, 1.0, 0.63, 80), run(1, 0.5, 0.9, 0.63, 80),
                                      run(50, 0.5, 0.3, 0.50, 75)};
  const auto f = checkFindings("3.4-leading", runs);
  EXPECT_EQ(find(f, "§3.4 leading a").verdict, Finding::Verdict::Pass) << find(f, "§3.4 leading a").numbers;
  EXPECT_EQ(find(f, "§3.4 leading b").verdict, Finding::Verdict::Pass) << find(f, "§3.4 leading b").numbers;
  // Without the softer run, nothing is decided against the healthy run itself.
  const auto g = checkFindings("3.4-leading", {run(1, 0.5, 0.9, 0.63, 80), run(10, 0.5, 0.5, 0.6, 78),
                                               run(50, 0.5, 0.3, 0.50, 75)});
  for (const Finding& x : g) EXPECT_EQ(x.verdict, Finding::Verdict::NotRun) << x.id << ": " << x.numbers;
}

// Runs that stop before the paper's time decide nothing about the paper: every finding is "not
// run", though the numbers at the runs' end are shown.
TEST(Findings, RunsShorterThanThePapersTimeDecideNothing) {
  const auto f = checkFindings("3.3", spacingRuns(4.5, 0.3));
  for (const Finding& x : f) {
    if (x.id == "§3.3 g") continue;  // the paper's Fig. 13 is at 0.3 ms, which these runs reach
    EXPECT_EQ(x.verdict, Finding::Verdict::NotRun) << x.id << ": " << x.numbers;
  }
  EXPECT_NE(find(f, "§3.3 g").verdict, Finding::Verdict::NotRun);
  const Finding& a = find(f, "§3.3 a");
  EXPECT_NE(a.numbers.find("the runs' end"), std::string::npos) << a.numbers;
  // The same runs to 0.4 ms decide it.
  EXPECT_EQ(find(checkFindings("3.3", spacingRuns(4.5)), "§3.3 a").verdict, Finding::Verdict::Pass);
}

// A trend over the variations with one of them missing is not a trend.
TEST(Findings, ATrendWithAVariationMissingIsNotRun) {
  auto runs = spacingRuns(4.5);
  runs[1].diag.reset();  // l2 = 5 um did not complete
  const Finding a = find(checkFindings("3.3", runs), "§3.3 a");
  EXPECT_EQ(a.verdict, Finding::Verdict::NotRun);
  EXPECT_EQ(a.numbers.rfind("2 of 3 runs complete", 0), 0u) << a.numbers;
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

// A run that is not complete decides nothing, with or without its diagnostics.
TEST(Findings, IncompleteRunsDecideNothing) {
  auto runs = spacingRuns(4.5);
  for (StudyRun& r : runs) r.diag.reset();
  for (const Finding& f : checkFindings("3.3", runs))
    EXPECT_EQ(f.verdict, Finding::Verdict::NotRun) << f.id << ": " << f.numbers;
  EXPECT_TRUE(checkFindings("", runs).empty());
  // Nor does a failed one, whose diagnostics up to its stop the report still draws.
  auto failed = spacingRuns(4.5);
  for (StudyRun& r : failed) r.status = "failed";
  for (const Finding& f : checkFindings("3.3", failed))
    EXPECT_EQ(f.verdict, Finding::Verdict::NotRun) << f.id << ": " << f.numbers;
}

// With replicas, §3.3 c (gap 4.5 ± 0.25 µm at 0.4 ms) on the mean of two replicas at 4.6 µm
// stands when both replicas pass (4.55, 4.65) and is "within spread" when one of them does not
// (4.4 and 4.8: the mean passes, replica 1 fails); a verdict the replicas share (4.9, 5.0) stays.
TEST(Findings, WithReplicasAVerdictStandsOnlyWhenEveryReplicaSetGivesIt) {
  auto check = [](double mean, double r0, double r1) {
    return find(checkFindingsWithReplicas("3.3", spacingRuns(mean), {spacingRuns(r0), spacingRuns(r1)}),
                "§3.3 c");
  };
  const Finding both = check(4.6, 4.55, 4.65);
  EXPECT_EQ(both.verdict, Finding::Verdict::Pass) << both.numbers;
  EXPECT_NE(both.numbers.find("means of the replicas (2 replica sets)"), std::string::npos) << both.numbers;
  const Finding split = check(4.6, 4.4, 4.8);
  EXPECT_EQ(split.verdict, Finding::Verdict::WithinSpread) << split.numbers;
  EXPECT_NE(split.numbers.find("replica sets that disagree: 1 (fail"), std::string::npos) << split.numbers;
  EXPECT_EQ(check(4.95, 4.9, 5.0).verdict, Finding::Verdict::Fail);
  // Without replica sets: the plain check.
  EXPECT_EQ(find(checkFindingsWithReplicas("3.3", spacingRuns(4.6), {}), "§3.3 c").numbers,
            find(checkFindings("3.3", spacingRuns(4.6)), "§3.3 c").numbers);
  EXPECT_STREQ(verdictName(Finding::Verdict::WithinSpread), "within spread");
}

// The shear validation on one-cell runs in a 14 µm box with walls at ±u: an angle over strain
// 20-40 within 5 % of Kaoui et al. passes; a run that failed on the way fails its finding with
// the strain it reached and its cause (not its advice), and fails the two-speed finding too; an
// s* with no run at all is not run.
TEST(Findings, AFailedShearRunFailsItsValidationFinding) {
  auto shearRun = [](double s_star, double u, std::string status, double angle) {
    StudyRun r;
    r.variation = "s" + std::to_string(s_star);
    r.status = std::move(status);
    SceneSpec s;
    s.height = 14e-6;
    s.top.velocity = Vec2(u, 0);
    s.bottom.velocity = Vec2(-u, 0);
    s.cells.resize(1);
    s.cells[0].area_ratio = s_star;
    r.spec = s;
    const double gamma = 2 * u / s.height;  // [1/s]
    render::RunDiagnostics d;
    render::RunDiagnostics::Cell c;
    for (int k = 0; k <= 40; ++k) {  // a row every strain 1, to a strain of 40
      d.t.push_back(k / gamma * 1e3);  // [ms]
      c.inclination.push_back(angle);
    }
    d.cells.push_back(c);
    if (r.status == "complete") r.diag = d;
    return r;
  };
  std::vector<StudyRun> runs = {shearRun(0.6, 0.05, "failed", 0), shearRun(0.6, 0.075, "complete", 18.5),
                                shearRun(0.8, 0.05, "complete", 25.7 * 1.049),
                                shearRun(0.9, 0.05, "complete", 30.9 * 0.94)};
  runs[0].t_stop = 3.3e-3;  // strain 7142.9 / s x 3.3 ms = 23.6
  runs[0].cause = "diverged: density deviation: cytoplasm particle 4751; try: a stiffer fluid";
  const auto f = checkFindings("validation", runs);
  // s* = 0.6 is decided by the study's own (slower) run, which failed, not by the faster one.
  const Finding& a = find(f, "validation s* = 0.6");
  EXPECT_EQ(a.verdict, Finding::Verdict::Fail);
  EXPECT_NE(a.numbers.find("strain of 23.6"), std::string::npos) << a.numbers;
  EXPECT_NE(a.numbers.find("cytoplasm particle 4751"), std::string::npos) << a.numbers;
  EXPECT_EQ(a.numbers.find("try"), std::string::npos) << a.numbers;
  EXPECT_EQ(find(f, "validation speed").verdict, Finding::Verdict::Fail);
  EXPECT_EQ(find(f, "validation s* = 0.7").verdict, Finding::Verdict::NotRun);
  // 4.9 % above passes, 6 % below fails (the paper's 5 %).
  EXPECT_EQ(find(f, "validation s* = 0.8").verdict, Finding::Verdict::Pass);
  EXPECT_EQ(find(f, "validation s* = 0.9").verdict, Finding::Verdict::Fail);
}
