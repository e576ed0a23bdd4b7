// rbcflow bench --sensitivity [SCENE]: how much the answers move with the numerical knobs. The
// scene (the default two-cell capillary) is run as the reference, then under each knob alone:
// sound-speed factor 20 / 40 / 80, time.cfl 1 / 0.5, the spacing and a finer one (at most 3/4 of
// it, dividing the domain), sph.h_factor 1.2
// / 1.5, and three replicas of other lattice seeds (with the reference, four). The runs are a
// sweep (app/studies/sweep.hpp): resumable, spread over MPI ranks under mpirun. The table gives each
// cell's DI, velocity and centre distance at a quarter, half, three quarters and all of the end
// time, the difference to the reference, and that difference over the replica spread: a knob
// whose effect is below the spread is lost in the model's own run-to-run noise.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "app/run/exit_codes.hpp"
#include "app/studies/ensemble.hpp"
#include "app/studies/findings.hpp"
#include "app/studies/sensitivity.hpp"
#include "app/studies/sweep_record.hpp"
#include "app/studies/sweep.hpp"
#include "app/studies/sweep_mpi.hpp"
#include "render/plots.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/scene/scene_params.hpp"
#include "solver/scene/scene_parse.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

struct Case {
  std::string name;  // its folder
  std::string knob;  // "sph.sound_speed_factor=20", "" for the reference
  std::vector<std::string> overrides;
  double dx = 0;
  bool replica = false;  // a replica of the reference (its spread)
};

// The spacing of the dx knob: at most 3/4 of the scene's, and the largest such that divides both
// sides of the domain (the 50 x 9.6 um capillary at 0.2 um: 0.15 um does not divide 50 um; 0.133
// um, 375 x 72, does). The scene's own when none up to a third of it does.
double finerSpacing(const SceneSpec& s) {
  const double nx = std::round(s.length / s.dx);
  for (double n = std::ceil(nx / 0.75 - 1e-9); n <= 3 * nx; ++n) {
    const double ny = s.height * n / s.length;
    // Whole within 1e-9: far below the spacing's own rounding in the checker (kWholeTolerance).
    if (std::abs(ny - std::round(ny)) < 1e-9 * ny) return s.length / n;
  }
  return s.dx;
}

// The cases for a scene whose own values are those of `s`: each knob's values that differ from
// the scene's (the reference stands for the equal one), then the replicas.
std::vector<Case> casesFor(const SceneSpec& s, double dx) {
  std::vector<Case> cases{{"reference", "", {}, dx, false}};
  auto knob = [&](const std::string& key, const std::string& folder, double scene_value,
                  std::initializer_list<double> values) {
    for (double v : values)
      if (v != scene_value) {
        const std::string text = key + "=" + formatNumber(v);
        cases.push_back({folder + "_" + formatNumber(v), text, {text}, dx, false});
      }
  };
  knob("sph.sound_speed_factor", "sound_speed_factor", s.sound_speed_factor, {20, 40, 80});
  knob("time.cfl", "cfl", s.cfl, {1, 0.5});
  const double fine = finerSpacing(s);
  // No spacing case when none divides the domain (it would be the reference again).
  const std::string um = formatf("%.4g", fine * 1e6);
  if (fine < s.dx)
    cases.push_back({"dx_" + um + "um", "--dx " + um + " um (cells rescaled)", {}, fine, false});
  knob("sph.h_factor", "h_factor", s.h_factor, {1.2, 1.5});
  for (int r = 1; r <= 3; ++r) {
    const std::string text = replicaOverride(s.lattice_seed, r);
    cases.push_back({"replica_" + std::to_string(r), text, {text}, dx, true});
  }
  return cases;
}

// What one case's run gave: its diagnostics, sweep record and particle count.
struct Outcome {
  std::optional<render::RunDiagnostics> diag;
  SweepRecord::Variation record;  // status "missing" until the sweep's record is read
  std::size_t particles = 0;
};

// The quantities of the table: name, unit, member, scale from RunDiagnostics' plotting unit to
// the table's (the same) and to SI for the JSON.
struct Quantity {
  const char* label;
  const char* json_name;
  std::vector<double> render::RunDiagnostics::Cell::*series;
  const char* unit;
  double to_si;
  const char* format;
};
constexpr Quantity kQuantities[] = {
    {"DI", "di", &render::RunDiagnostics::Cell::di, "-", 1, "%.4f"},
    {"velocity", "velocity_x", &render::RunDiagnostics::Cell::velocity_x, "mm/s", 1e-3, "%.3f"},
    {"centre distance to the next cell", "next_distance",
     &render::RunDiagnostics::Cell::next_distance, "um", 1e-6, "%.3f"},
};

double valueAt(const Outcome& o, std::size_t cell, const Quantity& q, double t) {
  if (!o.diag || cell >= o.diag->cells.size()) return NAN;
  return seriesAt(o.diag->t, o.diag->cells[cell].*q.series, t);
}

std::string cellOf(const render::RunDiagnostics& d, std::size_t c) {
  return d.cells[c].role.empty() ? "cell " + std::to_string(c) : d.cells[c].role + " cell";
}

}  // namespace

int sensitivityCommand(const SensitivityOptions& o) {
  std::unique_ptr<SweepTransport> mpi;
  bool coordinator = true;
  if (!transportForPlan(mpi, coordinator)) return kExitBadInput;
  const std::string scene = o.scene.empty() ? std::string(RBCFLOW_ASSET_DIR) +
                                                  "/scenes/capillary_two_cells.toml"
                                            : o.scene;
  std::vector<std::string> base_overrides = o.overrides;
  if (o.end > 0) base_overrides.push_back("time.end=" + formatNumber(o.end));

  // The reference scene, as the cases see it.
  SweepJob ref;
  ref.scene = scene;
  ref.overrides = base_overrides;
  ref.dx = o.dx;
  const std::optional<SceneSpec> spec = prepareSweepJob(ref, coordinator, "");
  if (!spec) return kExitBadInput;
  const double end = spec->end_time;

  // The plan: one job per case, in OUT/<case>.
  SweepPlan plan;
  plan.out = !o.out.empty() ? fs::path(o.out)
                            : fs::path("out") / "sensitivity" / fs::path(scene).stem();
  plan.studies.push_back({scene, "sensitivity", "sensitivity of " + scene + " to the numerical knobs", ""});
  const std::vector<Case> cases = casesFor(*spec, o.dx);
  for (const Case& c : cases) {
    SweepJob j;
    j.study = "sensitivity";
    j.variation = c.name;
    j.scene = scene;
    j.overrides = base_overrides;
    j.overrides.insert(j.overrides.end(), c.overrides.begin(), c.overrides.end());
    j.dx = c.dx;
    j.dir = plan.out / c.name;
    if (!prepareSweepJob(j, coordinator, c.name + ": ")) return kExitBadInput;
    plan.jobs.push_back(std::move(j));
  }
  SweepOptions so;
  so.out = plan.out.string();
  so.threads = o.threads;
  const int code = executeSweep(plan, so, mpi.get());
  if (!coordinator) return code;
  if (code == kExitInterrupted) return code;

  // Each case's diagnostics, record and particle count.
  std::map<std::string, SweepRecord::Variation> records;
  try {
    records = variationsByName(plan.out / "sweep.json");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rbcflow: %s\n", e.what());
    return kExitFailure;
  }
  std::vector<Outcome> out(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    out[i].record.status = "missing";
    if (const auto it = records.find(cases[i].name); it != records.end()) out[i].record = it->second;
    if (out[i].record.status != "complete") continue;
    try {
      out[i].diag = render::readRunDiagnostics(plan.jobs[i].dir);
      const Checkpoint ck = readCheckpoint((plan.jobs[i].dir / "checkpoint.h5").string());
      for (Kind k : ck.kind) out[i].particles += k != Kind::Wall;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rbcflow: %s\n", e.what());
      out[i].diag.reset();
    }
  }
  const Outcome& reference = out[0];
  if (!reference.diag) {
    std::fprintf(stderr, "rbcflow: the reference run did not complete (%s); no table\n",
                 reference.record.cause.empty() ? "see sweep.json" : reference.record.cause.c_str());
    return code == kExitOk ? kExitFailure : code;
  }
  const std::vector<double> times = {end / 4 * 1e3, end / 2 * 1e3, 3 * end / 4 * 1e3, end * 1e3};
  const std::size_t n_cells = reference.diag->cells.size();

  // The replica spread (max - min over the reference and its replicas) per quantity, cell, time.
  auto spread = [&](std::size_t c, const Quantity& q, double t) {
    double lo = INFINITY, hi = -INFINITY;
    int n = 0;
    for (std::size_t i = 0; i < cases.size(); ++i)
      if (i == 0 || cases[i].replica) {
        const double v = valueAt(out[i], c, q, t);
        if (!std::isfinite(v)) continue;
        lo = std::min(lo, v), hi = std::max(hi, v), ++n;
      }
    return n >= 2 ? hi - lo : NAN;
  };
  int replicas = 1;
  for (std::size_t i = 1; i < cases.size(); ++i) replicas += cases[i].replica && out[i].diag;
  // A cell's centre distance is 0 when it has no next cell: that quantity is left out for it.
  auto applies = [&](std::size_t c, const Quantity& q) {
    for (double v : reference.diag->cells[c].*q.series)
      if (v != 0) return true;
    return false;
  };

  if (o.json) {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      json j = {{"case", "sensitivity"},
                {"name", cases[i].name},
                {"knob", cases[i].knob},
                {"status", out[i].record.status},
                {"particles", out[i].particles},
                {"steps", out[i].record.steps.value_or(0)},
                {"wall_s", out[i].record.wall_seconds.value_or(0.0)},
                {"t", json::array()},
                {"cells", json::array()}};
      for (double t : times) j["t"].push_back(t * 1e-3);
      if (!out[i].record.cause.empty()) j["cause"] = out[i].record.cause;
      for (std::size_t c = 0; c < n_cells; ++c) {
        json cell = {{"role", reference.diag->cells[c].role}};
        for (const Quantity& q : kQuantities) {
          if (!applies(c, q)) continue;
          json v = json::array(), d = json::array(), r = json::array();
          for (double t : times) {
            const double x = valueAt(out[i], c, q, t), x0 = valueAt(reference, c, q, t);
            const double sp = spread(c, q, t);
            v.push_back(std::isfinite(x) ? json(x * q.to_si) : json(nullptr));
            d.push_back(std::isfinite(x - x0) ? json((x - x0) * q.to_si) : json(nullptr));
            r.push_back(std::isfinite(sp) && sp > 0 && std::isfinite(x - x0)
                            ? json(std::abs(x - x0) / sp)
                            : json(nullptr));
          }
          cell[q.json_name] = v;
          cell[std::string(q.json_name) + "_diff"] = d;
          cell[std::string(q.json_name) + "_diff_over_spread"] = r;
        }
        j["cells"].push_back(cell);
      }
      std::printf("%s\n", j.dump().c_str());
    }
    json s = {{"case", "sensitivity_spread"}, {"replicas", replicas}, {"cells", json::array()}};
    for (std::size_t c = 0; c < n_cells; ++c) {
      json cell = {{"role", reference.diag->cells[c].role}};
      for (const Quantity& q : kQuantities) {
        if (!applies(c, q)) continue;
        json v = json::array();
        for (double t : times) {
          const double sp = spread(c, q, t);
          v.push_back(std::isfinite(sp) ? json(sp * q.to_si) : json(nullptr));
        }
        cell[q.json_name] = v;
      }
      s["cells"].push_back(cell);
    }
    std::printf("%s\n", s.dump().c_str());
    return code;
  }

  // The runs.
  std::printf("Sensitivity of %s to the numerical knobs (runs in %s)\n\n", scene.c_str(),
              plan.out.c_str());
  std::printf("%-24s %-32s %10s %9s %9s  %s\n", "case", "knob", "particles", "steps", "wall [s]",
              "status");
  for (std::size_t i = 0; i < cases.size(); ++i)
    std::printf("%-24s %-32s %10zu %9llu %9.1f  %s\n", cases[i].name.c_str(),
                cases[i].knob.empty() ? "(the scene as it is)" : cases[i].knob.c_str(),
                out[i].particles,
                static_cast<unsigned long long>(out[i].record.steps.value_or(0)),
                out[i].record.wall_seconds.value_or(0.0), out[i].record.status.c_str());

  // One table per quantity and cell.
  for (std::size_t c = 0; c < n_cells; ++c)
    for (const Quantity& q : kQuantities) {
      if (!applies(c, q)) continue;
      std::printf("\n%s [%s] of the %s: the value; the difference to the reference in %%; and "
                  "that difference over the replica spread\n%-24s", q.label, q.unit,
                  cellOf(*reference.diag, c).c_str(), "");
      for (double t : times) std::printf(" %26s", (formatf("%.3g", t) + " ms").c_str());
      std::printf("\n");
      for (std::size_t i = 0; i < cases.size(); ++i) {
        std::printf("%-24s", cases[i].name.c_str());
        for (double t : times) {
          const double x = valueAt(out[i], c, q, t), x0 = valueAt(reference, c, q, t);
          const double sp = spread(c, q, t);
          std::string cell = std::isfinite(x) ? formatf(q.format, x) : "-";
          if (i > 0 && std::isfinite(x)) {
            cell += formatf(" %+.2f%%", 100 * (x - x0) / std::abs(x0));
            cell += std::isfinite(sp) && sp > 0 ? formatf(" %.1fx", std::abs(x - x0) / sp) : "    ";
          }
          std::printf(" %26s", cell.c_str());
        }
        std::printf("\n");
      }
      std::printf("%-24s", ("replica spread (" + std::to_string(replicas) + ")").c_str());
      for (double t : times) {
        const double sp = spread(c, q, t), x0 = valueAt(reference, c, q, t);
        std::printf(" %26s", std::isfinite(sp) ? (formatf(q.format, sp) +
                                                  formatf("  %.2f%%    ", 100 * sp / std::abs(x0))).c_str()
                                               : "-");
      }
      std::printf("\n");
    }
  return code;
}

}  // namespace rbcflow::app
