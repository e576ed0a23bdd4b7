// The paper's findings checked on a study's runs (see findings.hpp). Where the paper states a
// trend in words, the check compares runs with each other (an ordering, or one difference larger
// than another) rather than against a tolerance of our choosing; where it states a number, the
// tolerance and its reason are in the rule. The evaluation time is the paper's (0.4 ms in the
// uniform capillary) or, for a shorter run, its end, which the numbers then name.
#include "app/studies/ensemble.hpp"
#include "app/studies/findings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

#include "solver/model/membrane.hpp"

namespace rbcflow::app {

const char* verdictName(Finding::Verdict v) {
  switch (v) {
    case Finding::Verdict::Pass: return "pass";
    case Finding::Verdict::Fail: return "fail";
    case Finding::Verdict::NotRun: return "not run";
    case Finding::Verdict::WithinSpread: return "within spread";
  }
  return "?";
}

std::string formatf(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

namespace {

using Cell = render::RunDiagnostics::Cell;
using Series = std::vector<double> Cell::*;
using Verdict = Finding::Verdict;

std::string fmt(const char* f, double v) { return formatf(f, v); }

// The value of a cell's series at time t [ms], linear between rows; NaN past the run's end.
double at(const StudyRun& r, std::size_t cell, Series s, double t) {
  return seriesAt(r.diag->t, r.diag->cells[cell].*s, t);
}

// The mean of a cell's series over the rows with t in [t0, t1] [ms].
double meanOver(const StudyRun& r, std::size_t cell, Series s, double t0, double t1) {
  double sum = 0;
  int n = 0;
  const auto& v = r.diag->cells[cell].*s;
  for (std::size_t k = 0; k < r.diag->t.size() && k < v.size(); ++k)
    if (r.diag->t[k] >= t0 - 1e-9 && r.diag->t[k] <= t1 + 1e-9) sum += v[k], ++n;
  return n ? sum / n : NAN;
}

double maxOf(const StudyRun& r, std::size_t cell, Series s) {
  const auto& v = r.diag->cells[cell].*s;
  return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}

// The index of the cell with `role`, or -1.
int roleIndex(const StudyRun& r, const std::string& role) {
  for (std::size_t k = 0; k < r.diag->cells.size(); ++k)
    if (r.diag->cells[k].role == role) return int(k);
  return -1;
}

double endTime(const StudyRun& r) { return r.diag->t.back(); }

// When a cell of a periodic capillary driven by the inlet band first comes within a cell length
// (its centre 2 r_c) of the band at the seam x = L [ms], or infinity. The band drives only the
// plasma in it, so a cell that reaches it stops there and blocks the channel: in the 50 µm
// capillary the leading cell of two does at about 0.5 ms (its velocity from 80 to 4 mm/s and its
// DI from 1.0 to 0.3 by 0.6 ms), and what follows is not the paper's capillary.
double bandReached(const StudyRun& r) {
  const SceneSpec& s = *r.spec;
  if (s.drive_mode != DriveMode::InletBand || s.left.type != SideType::Periodic) return INFINITY;
  const render::RunDiagnostics& d = *r.diag;
  for (std::size_t i = 0; i < d.t.size(); ++i)
    for (std::size_t k = 0; k < d.cells.size() && k < s.cells.size(); ++k)
      if (i < d.cells[k].centroid_x.size() &&
          d.cells[k].centroid_x[i] + 2 * s.cells[k].radius * 1e6 >= s.length * 1e6)
        return d.t[i];
  return INFINITY;
}

// Where a section's findings go, and what decides nothing: runs that stop before the paper's
// time `paper` [ms] (t < paper), and, for a trend over a study's variations, runs missing.
struct Sink {
  std::vector<Finding>& out;
  double t = INFINITY, paper = 0;  // the evaluation time and the paper's [ms]
  std::size_t usable = 0, total = 0;
};

// A finding built up by a check: not run until decided.
struct Check {
  Sink& sink;
  std::vector<Finding>& out;
  Finding f;
  Check(Sink& k, std::string id, std::string claim, std::string rule) : sink(k), out(k.out) {
    f.id = std::move(id);
    f.claim = std::move(claim);
    f.rule = std::move(rule);
  }
  void notRun(const std::string& why) {
    f.verdict = Verdict::NotRun;
    f.numbers = why;
    if (sink.usable < sink.total)
      f.numbers = std::to_string(sink.usable) + " of " + std::to_string(sink.total) +
                  " runs complete; " + f.numbers;
    out.push_back(f);
  }
  // Failed outright: a run the finding needs could not be carried through (`why`).
  void fail(const std::string& why) {
    f.verdict = Verdict::Fail;
    f.numbers = why;
    out.push_back(f);
  }
  // Decided at the sink's time, or at `t` for a finding of its own time `paper` [ms]: runs that
  // stop before the paper's time show their numbers but decide nothing (a coarse run checks the
  // machinery, not the paper), and a trend with variations missing is not a trend.
  void decide(bool pass, const std::string& numbers, double t = NAN, double paper = NAN) {
    if (std::isnan(t)) t = sink.t, paper = sink.paper;
    f.verdict = pass ? Verdict::Pass : Verdict::Fail;
    f.numbers = numbers;
    if (t + 1e-9 < paper) f.verdict = Verdict::NotRun;
    if (sink.usable < sink.total) {
      f.verdict = Verdict::NotRun;
      f.numbers = std::to_string(sink.usable) + " of " + std::to_string(sink.total) +
                  " runs complete; " + f.numbers;
    }
    // A NaN in the decision makes the comparisons false: it is not run, not a failure.
    if (numbers.find("nan") != std::string::npos) f.verdict = Verdict::NotRun;
    out.push_back(f);
  }
};

std::string atTime(double t, double paper) {
  return t + 1e-9 >= paper ? fmt("at %.2g ms", t) : fmt("at %.3g ms (the runs' end; the paper's ", t) + fmt("%.2g ms not reached)", paper);
}

bool strictlyIncreasing(const std::vector<double>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1])) return false;
  return v.size() >= 2;
}
bool strictlyDecreasing(const std::vector<double>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] < v[i - 1])) return false;
  return v.size() >= 2;
}

// "0.893 (x1) > 0.805 (x10) > ..." from values and their labels, with the separator the values
// should show.
std::string chain(const std::vector<double>& v, const std::vector<std::string>& labels,
                  const char* f = "%.3f") {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += v[i] > v[i - 1] ? " < " : v[i] < v[i - 1] ? " > " : " = ";
    s += fmt(f, v[i]) + " (" + labels[i] + ")";
  }
  return s;
}

// The mean velocity over [0.1 ms, t]: the paper compares velocity curves, whose values at one
// instant swing with the cells' shape changes; the mean over the developed part does not. A run
// shorter than 0.4 ms (a coarse check) uses its last three quarters.
constexpr double kDeveloped = 0.1;  // [ms]
double developedFrom(double t_end) { return std::min(kDeveloped, t_end / 4); }

// ---- §3.1 and §3.2: one, two and three cells ------------------------------------------------

void numberOfCells(const std::vector<StudyRun>& runs, std::vector<Finding>& out) {
  std::map<std::size_t, const StudyRun*> by_n;
  for (const StudyRun& r : runs)
    if (r.usable()) by_n[r.diag->cells.size()] = &r;
  const StudyRun* one = by_n.count(1) ? by_n[1] : nullptr;
  const StudyRun* two = by_n.count(2) ? by_n[2] : nullptr;
  const StudyRun* three = by_n.count(3) ? by_n[3] : nullptr;
  const double paper = 0.4;
  // Each finding names the runs it needs; the others may be missing.
  Sink sink{out, INFINITY, paper};

  // §3.1: the orderings at every row from 0.1 ms.
  auto ordering = [&](const char* id, const char* claim, Series s, const char* what,
                      std::array<const char*, 3> order, const char* f) {
    Check c(sink, id, claim,
            std::string("at every output time from 0.1 ms (a quarter of a shorter run) to the end, ") + order[0] + " > " +
                order[1] + " > " + order[2] + "; the numbers give the smallest margins");
    if (!one || !two) return c.notRun("needs the one-cell and the two-cell runs");
    const int lead = roleIndex(*two, "leading"), trail = roleIndex(*two, "trailing");
    const double t_end = std::min(endTime(*one), endTime(*two));
    std::map<std::string, std::function<double(double)>> val = {
        {"leading", [&](double t) { return at(*two, std::size_t(lead), s, t); }},
        {"trailing", [&](double t) { return at(*two, std::size_t(trail), s, t); }},
        {"single", [&](double t) { return at(*one, 0, s, t); }}};
    // std::min skips a NaN: a row that is not finite makes the margin NaN instead.
    double m01 = INFINITY, m12 = INFINITY;
    for (double t : two->diag->t) {
      if (t < developedFrom(t_end) - 1e-9 || t > t_end + 1e-9) continue;
      const double a = val[order[0]](t) - val[order[1]](t), b = val[order[1]](t) - val[order[2]](t);
      m01 = std::isfinite(a) ? std::min(m01, a) : NAN;
      m12 = std::isfinite(b) ? std::min(m12, b) : NAN;
      if (std::isnan(m01) || std::isnan(m12)) break;
    }
    if (m01 == INFINITY) return c.notRun("the runs have no rows");
    const double te = std::min(paper, t_end);
    sink.t = t_end;
    c.decide(m01 > 0 && m12 > 0,
             std::string(what) + " " + atTime(te, paper) + ": " + order[0] + " " +
                 fmt(f, val[order[0]](te)) + ", " + order[1] + " " + fmt(f, val[order[1]](te)) +
                 ", " + order[2] + " " + fmt(f, val[order[2]](te)) + "; smallest margins " +
                 order[0] + " − " + order[1] + " " + fmt(f, m01) + ", " + order[1] + " − " +
                 order[2] + " " + fmt(f, m12));
  };
  ordering("§3.1 a", "Two cells against one: the leading cell deforms more than a single cell, "
           "the trailing cell less", &Cell::di, "DI", {"leading", "single", "trailing"}, "%.4f");
  ordering("§3.1 b", "Two cells against one: the single cell is fastest, then the leading, then "
           "the trailing cell", &Cell::velocity_x, "velocity [mm/s]",
           {"single", "leading", "trailing"}, "%.2f");

  // §3.2: three cells against two and one.
  const double te = std::min({paper, one ? endTime(*one) : paper, two ? endTime(*two) : paper,
                              three ? endTime(*three) : paper});
  sink.t = te;
  {
    Check c(sink, "§3.2 a", "With three cells the trailing cell's DI falls further than with two",
            "DI of the trailing cell: three cells < two cells < one cell");
    if (!one || !two || !three) c.notRun("needs the one-, two- and three-cell runs");
    else {
      const double d3 = at(*three, std::size_t(roleIndex(*three, "trailing")), &Cell::di, te);
      const double d2 = at(*two, std::size_t(roleIndex(*two, "trailing")), &Cell::di, te);
      const double d1 = at(*one, 0, &Cell::di, te);
      c.decide(d3 < d2 && d2 < d1, "trailing DI " + atTime(te, paper) + ": " +
                                       chain({d3, d2, d1}, {"3 cells", "2 cells", "1 cell"}));
    }
  }
  {
    Check c(sink, "§3.2 b", "The middle of three cells takes a DI between its neighbours', very "
            "close to the single cell's",
            "trailing < middle < leading, and |middle − single| is smaller than both "
            "|leading − single| and |trailing − single|");
    if (!one || !three) c.notRun("needs the one- and three-cell runs");
    else {
      const double l = at(*three, std::size_t(roleIndex(*three, "leading")), &Cell::di, te);
      const double m = at(*three, std::size_t(roleIndex(*three, "middle")), &Cell::di, te);
      const double t = at(*three, std::size_t(roleIndex(*three, "trailing")), &Cell::di, te);
      const double s = at(*one, 0, &Cell::di, te);
      c.decide(t < m && m < l && std::abs(m - s) < std::abs(l - s) &&
                   std::abs(m - s) < std::abs(t - s),
               "DI " + atTime(te, paper) + ": three cells " + chain({t, m, l}, {"trailing", "middle", "leading"}) +
                   "; single " + fmt("%.3f", s) + "; |middle − single| " +
                   fmt("%.3f", std::abs(m - s)));
    }
  }
  {
    Check c(sink, "§3.2 c", "The cells' mean velocity falls as the number of cells rises; the "
            "trailing cell of three is the slowest of all",
            "mean over the cells of the velocity averaged from 0.1 ms: 1 > 2 > 3 cells; and the "
            "trailing cell of three has the lowest such velocity of all cells");
    if (!one || !two || !three) c.notRun("needs the one-, two- and three-cell runs");
    else {
      std::vector<double> v;
      double slowest = INFINITY;
      std::string slowest_name;
      for (const StudyRun* r : {one, two, three}) {
        double sum = 0;
        for (std::size_t k = 0; k < r->diag->cells.size(); ++k) {
          const double u = meanOver(*r, k, &Cell::velocity_x, developedFrom(te), te);
          sum += u;
          if (u < slowest) {
            slowest = u;
            slowest_name = std::to_string(r->diag->cells.size()) + "-cell " + r->diag->cells[k].role;
          }
        }
        v.push_back(sum / double(r->diag->cells.size()));
      }
      c.decide(strictlyDecreasing(v) && slowest_name == "3-cell trailing",
               "mean velocity [mm/s] over " + fmt("%.2g", developedFrom(te)) + " to " + fmt("%.2g", te) + " ms: " +
                   chain(v, {"1 cell", "2 cells", "3 cells"}, "%.2f") + "; slowest: " +
                   slowest_name + " " + fmt("%.2f", slowest));
    }
  }
  {
    Check c(sink, "§3.2 d", "The leading cell of three deforms slightly less than the leading "
            "cell of two (it is slower)", "leading DI: three cells < two cells");
    if (!two || !three) c.notRun("needs the two- and three-cell runs");
    else {
      const double d3 = at(*three, std::size_t(roleIndex(*three, "leading")), &Cell::di, te);
      const double d2 = at(*two, std::size_t(roleIndex(*two, "leading")), &Cell::di, te);
      c.decide(d3 < d2, "leading DI " + atTime(te, paper) + ": " +
                            chain({d3, d2}, {"3 cells", "2 cells"}));
    }
  }
}

// ---- two-cell studies: shared helpers -------------------------------------------------------

// The two-cell runs of a study keyed by `key`, with their cell indices.
struct Pair {
  double key;
  const StudyRun* run;
  std::size_t lead, trail;
};
std::vector<Pair> pairs(const std::vector<StudyRun>& runs,
                        const std::function<double(const StudyRun&, std::size_t lead,
                                                   std::size_t trail)>& key) {
  std::vector<Pair> p;
  for (const StudyRun& r : runs) {
    if (!r.usable() || r.diag->cells.size() != 2) continue;
    const int l = roleIndex(r, "leading"), t = roleIndex(r, "trailing");
    p.push_back({key(r, std::size_t(l), std::size_t(t)), &r, std::size_t(l), std::size_t(t)});
  }
  std::sort(p.begin(), p.end(), [](const Pair& a, const Pair& b) { return a.key < b.key; });
  return p;
}
double pairsTime(const std::vector<Pair>& p, double paper) {
  double t = paper;
  for (const Pair& x : p) t = std::min(t, endTime(*x.run));
  return t;
}
const Pair* keyNear(const std::vector<Pair>& p, double key, double rel = 1e-3) {
  for (const Pair& x : p)
    if (std::abs(x.key - key) <= rel * std::abs(key)) return &x;
  return nullptr;
}

// ---- §3.3: initial gap ----------------------------------------------------------------------

void spacing(const std::vector<StudyRun>& runs, std::vector<Finding>& out) {
  // The initial gap l2: the trailing cell's distance to the next cell at t = 0 [µm].
  const auto p = pairs(runs, [](const StudyRun& r, std::size_t, std::size_t t) {
    return std::round(r.diag->cells[t].next_distance.front() * 10) / 10;
  });
  const double paper = 0.4, te = pairsTime(p, paper);
  Sink sink{out, te, paper, p.size(), runs.size()};
  std::vector<std::string> labels;
  for (const Pair& x : p) labels.push_back("l2 = " + fmt("%g", x.key) + " µm");
  const bool enough = p.size() >= 3;
  {
    Check c(sink, "§3.3 a", "The closer the cells start, the more their DIs differ",
            "|DI leading − DI trailing| falls strictly as l2 rises");
    if (!enough) c.notRun("needs at least three two-cell runs with different l2");
    else {
      std::vector<double> d;
      for (const Pair& x : p)
        d.push_back(std::abs(at(*x.run, x.lead, &Cell::di, te) - at(*x.run, x.trail, &Cell::di, te)));
      c.decide(strictlyDecreasing(d), "|ΔDI| " + atTime(te, paper) + ": " + chain(d, labels));
    }
  }
  {
    Check c(sink, "§3.3 b", "At l2 = 3 µm the leading cell deforms most and the trailing cell "
            "least of all gaps", "leading DI largest and trailing DI smallest at the smallest l2");
    if (!enough) c.notRun("needs at least three two-cell runs with different l2");
    else {
      std::vector<double> dl, dt;
      for (const Pair& x : p) {
        dl.push_back(at(*x.run, x.lead, &Cell::di, te));
        dt.push_back(at(*x.run, x.trail, &Cell::di, te));
      }
      c.decide(std::max_element(dl.begin(), dl.end()) == dl.begin() &&
                   std::min_element(dt.begin(), dt.end()) == dt.begin(),
               "leading DI " + atTime(te, paper) + ": " + chain(dl, labels) + "; trailing DI: " +
                   chain(dt, labels));
    }
  }
  // The paper's numbers for the gap, stated to the nearest 0.5 µm: the value it read lies within
  // ±0.25 µm of them.
  const char* gap_rule = "within ±0.25 µm of the paper's value, which it states to the nearest "
                         "0.5 µm; the gap must grow";
  auto gapAt = [&](const Pair& x, double t) { return at(*x.run, x.trail, &Cell::next_distance, t); };
  {
    Check c(sink, "§3.3 c", "From l2 = 3 µm the gap grows to about 4.5 µm by 0.4 ms", gap_rule);
    const Pair* x = keyNear(p, 3.0);
    if (!x) c.notRun("needs the l2 = 3 µm run");
    else if (endTime(*x->run) + 1e-9 < paper) c.notRun(fmt("the run ends at %.3g ms, before 0.4 ms", endTime(*x->run)));
    else {
      const double g = gapAt(*x, paper);
      c.decide(std::abs(g - 4.5) <= 0.25, "gap at 0.4 ms: " + fmt("%.2f µm", g) + " (paper ≈ 4.5)");
    }
  }
  {
    Check c(sink, "§3.3 d", "From l2 = 7 µm the gap grows by only about 0.5 µm by 0.4 ms", gap_rule);
    const Pair* x = keyNear(p, 7.0);
    if (!x) c.notRun("needs the l2 = 7 µm run");
    else if (endTime(*x->run) + 1e-9 < paper) c.notRun(fmt("the run ends at %.3g ms, before 0.4 ms", endTime(*x->run)));
    else {
      const double g = gapAt(*x, paper) - gapAt(*x, 0);
      c.decide(g > 0 && std::abs(g - 0.5) <= 0.25, "growth by 0.4 ms: " + fmt("%.2f µm", g) + " (paper ≈ 0.5)");
    }
  }
  {
    Check c(sink, "§3.3 e", "The closer the cells, the faster they part (the gap curves flatten "
            "with l2)", "the growth of the gap by the evaluation time falls strictly as l2 rises");
    if (!enough) c.notRun("needs at least three two-cell runs with different l2");
    else {
      std::vector<double> g;
      for (const Pair& x : p) g.push_back(gapAt(x, te) - gapAt(x, 0));
      c.decide(strictlyDecreasing(g), "growth [µm] " + atTime(te, paper) + ": " + chain(g, labels, "%.2f"));
    }
  }
  {
    Check c(sink, "§3.3 f", "The leading cell is slightly faster than the trailing cell at every "
            "gap", "velocity averaged from 0.1 ms: leading > trailing in every run");
    if (p.empty()) c.notRun("needs the two-cell runs");
    else {
      bool all = true;
      std::string s;
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double d = meanOver(*p[i].run, p[i].lead, &Cell::velocity_x, developedFrom(te), te) -
                         meanOver(*p[i].run, p[i].trail, &Cell::velocity_x, developedFrom(te), te);
        all = all && d > 0;
        s += (i ? ", " : "") + fmt("%+.2f", d) + " (" + labels[i] + ")";
      }
      c.decide(all, "leading − trailing [mm/s]: " + s);
    }
  }
  {
    Check c(sink, "§3.3 g", "ΔP across the trailing cell rises with the initial gap (paper Fig. "
            "13, at 0.3 ms)", "ΔP of the trailing cell at 0.3 ms: larger at the largest l2 than at "
            "the smallest");
    const double t3 = 0.3;
    if (!enough) c.notRun("needs at least three two-cell runs with different l2");
    else {
      std::vector<double> d;
      for (const Pair& x : p) d.push_back(at(*x.run, x.trail, &Cell::dp, std::min(t3, te)));
      c.decide(d.back() > d.front(), "trailing ΔP [Pa] " + atTime(std::min(t3, te), t3) + ": " +
                                         chain(d, labels, "%.1f"), std::min(t3, te), t3);
    }
  }
  {
    Check c(sink, "§3.3 h", "The DIs settle after about 0.6 ms",
            "|dDI/dt| after 0.6 ms below a tenth of its mean over 0.1-0.2 ms, for both cells");
    double t_end = INFINITY, t_band = INFINITY;
    for (const Pair& x : p) {
      t_end = std::min(t_end, endTime(*x.run));
      t_band = std::min(t_band, bandReached(*x.run));
    }
    if (p.empty()) c.notRun("needs the two-cell runs");
    else if (t_end < 0.7) c.notRun(fmt("the runs end at %.3g ms; this needs 0.7 ms or more", t_end));
    else if (t_band < 0.7)
      c.notRun("a cell comes within a cell length (2 r_c) of the inlet band at the periodic seam "
               "at " + fmt("%.2f", t_band) + " ms, and stops in it (the band drives only plasma): "
               "the DIs after that are of a blocked channel. This needs a channel in which no "
               "cell reaches the seam by 0.7 ms");
    else {
      bool all = true;
      std::string s;
      for (const Pair& x : p)
        for (std::size_t k : {x.lead, x.trail}) {
          const double early = std::abs(at(*x.run, k, &Cell::di, 0.2) - at(*x.run, k, &Cell::di, 0.1)) / 0.1;
          const double late = std::abs(at(*x.run, k, &Cell::di, t_end) - at(*x.run, k, &Cell::di, 0.6)) / (t_end - 0.6);
          all = all && late < 0.1 * early;
          s += fmt("%.2g", late / early) + " ";
        }
      c.decide(all, "late/early rate of every cell: " + s, t_end, 0.7);
    }
  }
}

// ---- §3.4 and §3.5: one cell's property varied ----------------------------------------------

// Which cell is varied, by role, and the key (K_b multiple, or r_c in µm).
void oneCellVaried(const std::string& section, const std::vector<StudyRun>& runs,
                   std::vector<Finding>& out) {
  const bool stiffness = section.rfind("3.4", 0) == 0;
  const bool varied_leading = section.find("leading") != std::string::npos;
  const std::string sec = stiffness ? "§3.4" : "§3.5";
  const std::string who = varied_leading ? "leading" : "trailing";
  // The key: the varied cell's K_b in units of the other (healthy) cell's, so that a sweep at
  // another spacing, whose stiffnesses atResolution rescales, is keyed the same; or its r_c.
  const auto p = pairs(runs, [&](const StudyRun& r, std::size_t l, std::size_t t) {
    const CellSpec& c = r.spec->cells[varied_leading ? l : t];
    const CellSpec& other = r.spec->cells[varied_leading ? t : l];
    return stiffness ? std::round(c.k_b / other.k_b * 1e6) / 1e6 : c.radius * 1e6;
  });
  const double paper = 0.4, te = pairsTime(p, paper);
  Sink sink{out, te, paper, p.size(), runs.size()};
  std::vector<std::string> labels;
  for (const Pair& x : p)
    labels.push_back(stiffness ? "K_b ×" + fmt("%g", x.key) : "r_c " + fmt("%g", x.key) + " µm");
  auto cellOf = [&](const Pair& x, bool leading) { return leading ? x.lead : x.trail; };
  auto di = [&](const Pair& x, bool leading) { return at(*x.run, cellOf(x, leading), &Cell::di, te); };
  auto vel = [&](const Pair& x, bool leading) {
    return meanOver(*x.run, cellOf(x, leading), &Cell::velocity_x, developedFrom(te), te);
  };
  auto series = [&](const std::function<double(const Pair&)>& f) {
    std::vector<double> v;
    for (const Pair& x : p) v.push_back(f(x));
    return v;
  };
  const Pair* base = keyNear(p, stiffness ? 1.0 : 2.8);
  // The healthy run between a smaller and a larger key: the comparisons of the softest (or
  // smallest) and the stiffest (or largest) against it are then not against itself.
  const bool enough = p.size() >= 3 && base && p.front().key < base->key && base->key < p.back().key;
  const std::string need = "needs at least three two-cell runs: the healthy cell, and the varied "
                           "cell below and above it";
  const bool lead = varied_leading;
  char id = 'a';
  auto next = [&] { return sec + " " + who + " " + std::string(1, id++); };
  // The trailing cell's property barely affects the leading cell: the leading DI moves less
  // over the variations than the trailing DI spans.
  auto leadingBarelyAffected = [&](const std::string& claim) {
    Check c(sink, next(), claim,
            "the largest |ΔDI| of the leading cell over the variations is smaller than the range "
            "of the trailing cell's DI");
    if (!enough) return c.notRun(need);
    const auto dl = series([&](const Pair& x) { return di(x, true); });
    const auto dt = series([&](const Pair& x) { return di(x, false); });
    double worst = 0;
    for (double v : dl) worst = std::max(worst, std::abs(v - di(*base, true)));
    const double range = *std::max_element(dt.begin(), dt.end()) - *std::min_element(dt.begin(), dt.end());
    c.decide(worst < range, "leading DI " + atTime(te, paper) + ": " + chain(dl, labels) +
                                "; largest change " + fmt("%.3f", worst) +
                                " against the trailing range " + fmt("%.3f", range));
  };

  if (stiffness) {
    {
      Check c(sink, next(), "A stiffer " + who + " cell deforms less",
              "DI of the " + who + " cell falls strictly as its K_b rises");
      if (!enough) c.notRun(need);
      else {
        const auto d = series([&](const Pair& x) { return di(x, lead); });
        c.decide(strictlyDecreasing(d), who + " DI " + atTime(te, paper) + ": " + chain(d, labels));
      }
    }
    if (varied_leading) {
      {
        Check c(sink, next(), "A stiff leading cell lowers both cells' velocities",
                "velocity averaged from 0.1 ms at the stiffest K_b below the healthy cell's, for "
                "both cells");
        if (!enough) c.notRun(need);
        else {
          const Pair& s = p.back();
          const double dl = vel(s, true) - vel(*base, true), dt = vel(s, false) - vel(*base, false);
          c.decide(dl < 0 && dt < 0, "change at " + labels.back() + " [mm/s]: leading " +
                                         fmt("%+.2f", dl) + ", trailing " + fmt("%+.2f", dt));
        }
      }
      {
        Check c(sink, next(), "A stiff leading cell changes the trailing cell's DI (it deforms "
                "less), while a softer one leaves it about unchanged",
                "trailing DI at the stiffest K_b below the healthy case, and |ΔDI| of the "
                "trailing cell for the softest K_b smaller than for the stiffest");
        if (!enough) c.notRun(need);
        else {
          const double stiff = di(p.back(), false) - di(*base, false);
          const double soft = di(p.front(), false) - di(*base, false);
          c.decide(stiff < 0 && std::abs(soft) < std::abs(stiff),
                   "trailing ΔDI " + atTime(te, paper) + ": " + labels.back() + " " +
                       fmt("%+.3f", stiff) + ", " + labels.front() + " " + fmt("%+.3f", soft));
        }
      }
      {
        Check c(sink, next(), "Softening the leading cell changes neither cell's velocity "
                "noticeably",
                "for both cells, |Δ velocity| at the softest K_b smaller than at the stiffest");
        if (!enough) c.notRun(need);
        else {
          bool ok = true;
          std::string s;
          for (bool l : {true, false}) {
            const double soft = vel(p.front(), l) - vel(*base, l), stiff = vel(p.back(), l) - vel(*base, l);
            ok = ok && std::abs(soft) < std::abs(stiff);
            s += std::string(l ? "leading " : "; trailing ") + fmt("%+.2f", soft) + " (" +
                 labels.front() + ") against " + fmt("%+.2f", stiff) + " (" + labels.back() + ")";
          }
          c.decide(ok, "Δ velocity [mm/s]: " + s);
        }
      }
    } else {
      leadingBarelyAffected("The trailing cell's K_b barely affects the leading cell");
      {
        Check c(sink, next(), "A stiffer trailing cell slows itself considerably and the leading "
                "cell only slightly",
                "at the stiffest K_b: trailing velocity below the healthy case, and its change "
                "larger than the leading cell's");
        if (!enough) c.notRun(need);
        else {
          const double dt = vel(p.back(), false) - vel(*base, false);
          const double dl = vel(p.back(), true) - vel(*base, true);
          c.decide(dt < 0 && std::abs(dl) < std::abs(dt),
                   "change at " + labels.back() + " [mm/s]: trailing " + fmt("%+.2f", dt) +
                       ", leading " + fmt("%+.2f", dl));
        }
      }
    }
    return;
  }

  // §3.5: size.
  if (varied_leading) {
    {
      Check c(sink, next(), "A bigger leading cell deforms more", "leading DI rises strictly with its r_c");
      if (!enough) c.notRun(need);
      else {
        const auto d = series([&](const Pair& x) { return di(x, true); });
        c.decide(strictlyIncreasing(d), "leading DI " + atTime(te, paper) + ": " + chain(d, labels));
      }
    }
    {
      Check c(sink, next(), "A bigger leading cell reduces the trailing cell's DI",
              "trailing DI falls strictly as the leading r_c rises");
      if (!enough) c.notRun(need);
      else {
        const auto d = series([&](const Pair& x) { return di(x, false); });
        c.decide(strictlyDecreasing(d), "trailing DI " + atTime(te, paper) + ": " + chain(d, labels));
      }
    }
    {
      Check c(sink, next(), "With a leading r_c of 2.25 µm the two DIs are almost the same; with "
              "1.95 µm the trailing cell deforms more than the leading one",
              "|ΔDI| at 2.25 µm smaller than at 2.8 µm, and trailing DI > leading DI at 1.95 µm");
      const Pair* a = keyNear(p, 2.25);
      const Pair* b = keyNear(p, 1.95);
      if (!a || !b || !base) c.notRun("needs the 1.95, 2.25 and 2.8 µm runs");
      else {
        const double d225 = std::abs(di(*a, true) - di(*a, false));
        const double d28 = std::abs(di(*base, true) - di(*base, false));
        c.decide(d225 < d28 && di(*b, false) > di(*b, true),
                 "|ΔDI| " + atTime(te, paper) + ": " + fmt("%.3f", d225) + " (2.25 µm), " +
                     fmt("%.3f", d28) + " (2.8 µm); at 1.95 µm trailing " +
                     fmt("%.3f", di(*b, false)) + ", leading " + fmt("%.3f", di(*b, true)));
      }
    }
    {
      Check c(sink, next(), "ΔP across the leading cell rises with its size (paper Fig. 22, at "
              "0.2 ms)", "leading ΔP at 0.2 ms rises strictly with the leading r_c");
      if (!enough) c.notRun(need);
      else {
        const double t2 = std::min(0.2, te);
        const auto d = series([&](const Pair& x) { return at(*x.run, x.lead, &Cell::dp, t2); });
        c.decide(strictlyIncreasing(d), "leading ΔP [Pa] " + atTime(t2, 0.2) + ": " + chain(d, labels, "%.1f"));
      }
    }
  } else {
    leadingBarelyAffected("The trailing cell's size barely affects the leading cell's DI");
    {
      Check c(sink, next(), "With a trailing r_c of 1.95 µm the leading cell's DI falls slightly",
              "leading DI at 1.95 µm below the healthy case");
      const Pair* b = keyNear(p, 1.95);
      if (!b || !base) c.notRun("needs the 1.95 and 2.8 µm runs");
      else
        c.decide(di(*b, true) < di(*base, true), "leading DI " + atTime(te, paper) + ": " +
                                                     chain({di(*b, true), di(*base, true)}, {"1.95 µm", "2.8 µm"}));
    }
    {
      Check c(sink, next(), "The trailing cell's DI follows its ΔP, which rises with its size",
              "trailing DI and trailing ΔP at 0.2 ms both rise strictly with the trailing r_c");
      if (!enough) c.notRun(need);
      else {
        const double t2 = std::min(0.2, te);
        const auto d = series([&](const Pair& x) { return di(x, false); });
        const auto q = series([&](const Pair& x) { return at(*x.run, x.trail, &Cell::dp, t2); });
        c.decide(strictlyIncreasing(d) && strictlyIncreasing(q),
                 "trailing DI " + atTime(te, paper) + ": " + chain(d, labels) + "; trailing ΔP [Pa] " +
                     atTime(t2, 0.2) + ": " + chain(q, labels, "%.1f"));
      }
    }
  }
  {
    Check c(sink, next(), "Bigger cells slow the flow: the largest " + who + " cell slows the " +
            (varied_leading ? "cells" : "trailing cell") + " against the healthy size",
            "velocity averaged from 0.1 ms at the largest r_c below the healthy case (" +
                std::string(varied_leading ? "both cells" : "the trailing cell") + ")");
    if (!enough) c.notRun(need);
    else {
      const Pair& big = p.back();
      const double dt = vel(big, false) - vel(*base, false);
      const double dl = vel(big, true) - vel(*base, true);
      c.decide(dt < 0 && (!varied_leading || dl < 0),
               "change at " + labels.back() + " [mm/s]: trailing " + fmt("%+.2f", dt) +
                   ", leading " + fmt("%+.2f", dl));
    }
  }
}

// ---- §3.6: stenosis -------------------------------------------------------------------------

void stenosis(const std::vector<StudyRun>& runs, std::vector<Finding>& out) {
  const StudyRun *two = nullptr, *near = nullptr, *far = nullptr;
  for (const StudyRun& r : runs) {
    if (!r.usable()) continue;
    if (r.diag->cells.size() == 2) two = &r;
    else if (r.diag->cells.size() == 1) {
      // Of the two single-cell runs, the one starting farther downstream (l1 = 8 µm) is nearer
      // the throat: it matches the leading cell.
      const double x0 = r.spec->cells[0].center.x();
      if (!near || x0 > near->spec->cells[0].center.x()) {
        far = near;
        near = &r;
      } else {
        far = &r;
      }
    }
  }
  const bool all = two && near && far;
  const std::string need = "needs the two-cell run and both single-cell runs";
  double t_end = INFINITY;
  for (const StudyRun* r : {two, near, far})
    if (r) t_end = std::min(t_end, endTime(*r));
  Sink sink{out, t_end, 0.6};  // the scenes' 0.6 ms (the paper does not state its end time)
  {
    Check c(sink, "§3.6 a", "In the stenosis the leading cell deforms more than a single cell "
            "starting where it does (l1 = 8 µm)", "largest DI over the run: leading > single (l1 = 8 µm)");
    if (!all) c.notRun(need);
    else {
      const double l = maxOf(*two, std::size_t(roleIndex(*two, "leading")), &Cell::di), s = maxOf(*near, 0, &Cell::di);
      c.decide(l > s, "largest DI: leading " + fmt("%.3f", l) + ", single (l1 = 8 µm) " + fmt("%.3f", s));
    }
  }
  {
    Check c(sink, "§3.6 b", "The trailing cell deforms less than a single cell starting where it "
            "does (l1 = 3 µm)", "largest DI over the run: trailing < single (l1 = 3 µm)");
    if (!all) c.notRun(need);
    else {
      const double t = maxOf(*two, std::size_t(roleIndex(*two, "trailing")), &Cell::di), s = maxOf(*far, 0, &Cell::di);
      c.decide(t < s, "largest DI: trailing " + fmt("%.3f", t) + ", single (l1 = 3 µm) " + fmt("%.3f", s));
    }
  }
  {
    Check c(sink, "§3.6 c", "A single cell's largest DI rises with its starting distance from the "
            "throat", "largest DI: single at l1 = 3 µm > single at l1 = 8 µm");
    if (!near || !far) c.notRun("needs both single-cell runs");
    else {
      const double a = maxOf(*far, 0, &Cell::di), b = maxOf(*near, 0, &Cell::di);
      c.decide(a > b, "largest DI: " + fmt("%.3f", a) + " (l1 = 3 µm), " + fmt("%.3f", b) + " (l1 = 8 µm)");
    }
  }
  {
    Check c(sink, "§3.6 d", "Two cells move noticeably slower than single cells",
            "velocity averaged over the run: leading < single (l1 = 8 µm) and trailing < single (l1 = 3 µm)");
    if (!all) c.notRun(need);
    else {
      const double te = std::min({endTime(*two), endTime(*near), endTime(*far)});
      const double l = meanOver(*two, std::size_t(roleIndex(*two, "leading")), &Cell::velocity_x, 0, te);
      const double t = meanOver(*two, std::size_t(roleIndex(*two, "trailing")), &Cell::velocity_x, 0, te);
      const double sn = meanOver(*near, 0, &Cell::velocity_x, 0, te), sf = meanOver(*far, 0, &Cell::velocity_x, 0, te);
      c.decide(l < sn && t < sf, "mean velocity to " + fmt("%.3g", te) + " ms [mm/s]: leading " +
                                     fmt("%.2f", l) + " vs " + fmt("%.2f", sn) + ", trailing " +
                                     fmt("%.2f", t) + " vs " + fmt("%.2f", sf));
    }
  }
  {
    Check c(sink, "§3.6 e", "Each cell is fastest while it passes the throat",
            "for both cells of the two-cell run, the largest velocity is reached with the centre "
            "inside the constriction (|x − x_throat| < length/2, x folded into the periodic "
            "domain), and the cell is seen past the constriction afterwards");
    if (!two) c.notRun("needs the two-cell run");
    else {
      const SceneSpec& s = *two->spec;
      const double L = s.length * 1e6, xc = s.stenosis_center * 1e6, half = 0.5 * s.stenosis_length * 1e6;
      auto fold = [&](double x) { return std::fmod(std::fmod(x, L) + L, L); };
      bool ok = true, passed = true;
      std::string txt;
      for (const char* role : {"leading", "trailing"}) {
        const Cell& cell = two->diag->cells[std::size_t(roleIndex(*two, role))];
        const auto k = std::size_t(std::max_element(cell.velocity_x.begin(), cell.velocity_x.end()) - cell.velocity_x.begin());
        const double x_peak = fold(cell.centroid_x[k]);
        bool past = false;
        for (std::size_t j = k; j < cell.centroid_x.size(); ++j) past = past || fold(cell.centroid_x[j]) > xc + half;
        passed = passed && past;
        ok = ok && std::abs(x_peak - xc) < half;
        txt += std::string(txt.empty() ? "" : "; ") + role + ": peak " + fmt("%.2f mm/s", cell.velocity_x[k]) +
               " at x = " + fmt("%.1f µm", x_peak);
      }
      txt += "; constriction " + fmt("%.1f", xc - half) + fmt("–%.1f µm", xc + half);
      if (!passed) c.notRun("a cell is not seen past the constriction after its peak: " + txt);
      else c.decide(ok, txt);
    }
  }
}

// ---- validation: shear flow -----------------------------------------------------------------

void shear(const std::vector<StudyRun>& runs, std::vector<Finding>& out) {
  // Kaoui et al. 2011 via the paper's Fig. 2: steady inclination [deg] against s*.
  const std::map<double, double> reference = {{0.6, 18.4}, {0.7, 21.8}, {0.8, 25.7}, {0.9, 30.9}};
  // A run's angle, or why it has none: a run the model could not carry to a steady state (it
  // failed, with its cause) answers the validation's question, no; a run still missing does not.
  struct Angle {
    double s, u, angle, strain;
    std::string failed;  // "stopped at a strain of ...: cause", for a failed run
  };
  std::vector<Angle> angles;
  auto shearRate = [](const SceneSpec& s) {  // [1/s]
    return (s.top.velocity.x() - s.bottom.velocity.x()) / s.height;
  };
  for (const StudyRun& r : runs) {
    if (r.status == "failed" && r.spec && r.spec->cells.size() == 1 && !std::isnan(r.t_stop)) {
      const double strain = shearRate(*r.spec) * r.t_stop;
      // The cause without its advice ("; try: ...").
      const std::string cause = r.cause.substr(0, r.cause.find("; try"));
      const double u = r.spec->top.velocity.x();
      angles.push_back({r.spec->cells[0].area_ratio, u, NAN, strain,
                        fmt("the run at %.3g m/s stopped at a strain of ", u) + fmt("%.1f", strain) +
                            fmt(" (t = %.3g ms), before a steady angle: ", r.t_stop * 1e3) +
                            (cause.empty() ? "failed" : cause)});
      continue;
    }
    if (!r.usable() || r.diag->cells.size() != 1) continue;
    const SceneSpec& s = *r.spec;
    const double gamma = shearRate(s);
    // The mean inclination over strain 20 to the end (the steady part: docs/results/
    // shear_validation.md), or the second half of a shorter run.
    const auto& t = r.diag->t;
    const double last = gamma * t.back() * 1e-3;
    const double from = last >= 30 ? 20 : last / 2;
    double sum = 0;
    int n = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (gamma * t[k] * 1e-3 >= from - 1e-9) sum += r.diag->cells[0].inclination[k], ++n;
    angles.push_back({s.cells[0].area_ratio, s.top.velocity.x(), n ? sum / n : NAN, last, ""});
  }
  Sink sink{out};
  for (const auto& [s, ref] : reference) {
    Check c(sink, "validation " + fmt("s* = %.1f", s),
            "The steady inclination in shear flow is within 5 % of Kaoui et al. 2011 (" +
                fmt("%.1f°", ref) + ")",
            "the mean inclination over strain 20 to the end within 5 % of the reference (the "
            "paper's own criterion); a run that fails before it fails the finding");
    // The study's own wall speed: the slowest run of this s*.
    const Angle* a = nullptr;
    for (const Angle& x : angles)
      if (std::abs(x.s - s) < 1e-6 && (!a || x.u < a->u)) a = &x;
    if (!a) c.notRun(fmt("needs the s* = %.1f run", s));
    else if (!a->failed.empty()) c.fail(a->failed);
    else if (a->strain < 30) c.notRun(fmt("the run ends at a strain of %.1f; this needs 30 or more", a->strain));
    else c.decide(std::abs(a->angle - ref) <= 0.05 * ref, fmt("%.2f°", a->angle) + fmt(" (%+.1f %%)", 100 * (a->angle - ref) / ref));
  }
  {
    Check c(sink, "validation speed", "The angle does not depend on the wall speed at this Reynolds "
            "number", "s* = 0.6 at two wall speeds: the angles within 1 % of each other (the "
            "issue's criterion for a converged validation); a run that fails before it fails the "
            "finding");
    std::vector<const Angle*> s06;
    for (const Angle& x : angles)
      if (std::abs(x.s - 0.6) < 1e-6) s06.push_back(&x);
    std::string failed;
    for (const Angle* a : s06)
      if (!a->failed.empty()) failed += (failed.empty() ? "" : "; ") + a->failed;
    if (s06.size() < 2) c.notRun("needs s* = 0.6 at two wall speeds");
    else if (!failed.empty()) c.fail(failed);
    else if (s06[0]->strain < 30 || s06[1]->strain < 30) c.notRun("the runs end before a strain of 30");
    else {
      const double d = (s06[1]->angle - s06[0]->angle) / s06[0]->angle;
      c.decide(std::abs(d) <= 0.01, fmt("%.2f°", s06[0]->angle) + fmt(" (%.3g m/s) against ", s06[0]->u) +
                                        fmt("%.2f°", s06[1]->angle) + fmt(" (%.3g m/s)", s06[1]->u) +
                                        fmt(": %+.2f %%", 100 * d));
    }
  }
}

}  // namespace

std::vector<Finding> checkFindings(const std::string& section, const std::vector<StudyRun>& runs) {
  std::vector<Finding> out;
  if (section == "3.2") numberOfCells(runs, out);
  else if (section == "3.3") spacing(runs, out);
  else if (section.rfind("3.4", 0) == 0 || section.rfind("3.5", 0) == 0) oneCellVaried(section, runs, out);
  else if (section == "3.6") stenosis(runs, out);
  else if (section == "validation") shear(runs, out);
  return out;
}

std::vector<Finding> checkFindingsWithReplicas(const std::string& section,
                                               const std::vector<StudyRun>& mean,
                                               const std::vector<std::vector<StudyRun>>& replica_sets) {
  std::vector<Finding> out = checkFindings(section, mean);
  if (replica_sets.empty()) return out;
  std::vector<std::vector<Finding>> per;
  for (const std::vector<StudyRun>& set : replica_sets) per.push_back(checkFindings(section, set));
  const std::string k = std::to_string(replica_sets.size());
  for (Finding& f : out) {
    f.rule += "; with " + k + " replicas the verdict on their mean stands only when each replica "
              "set (replica r of every variation) gives it too, else the margin is within the "
              "run-to-run spread";
    if (f.verdict == Verdict::NotRun) continue;
    std::string disagree;
    for (std::size_t r = 0; r < per.size(); ++r)
      for (const Finding& g : per[r])
        if (g.id == f.id && g.verdict != f.verdict)
          disagree += (disagree.empty() ? "" : ", ") + std::to_string(r) + " (" +
                      verdictName(g.verdict) + ": " + g.numbers + ")";
    f.numbers = "means of the replicas (" + k + " replica sets): " + f.numbers;
    if (disagree.empty()) continue;
    f.verdict = Verdict::WithinSpread;
    f.numbers += "; replica sets that disagree: " + disagree;
  }
  return out;
}

}  // namespace rbcflow::app
