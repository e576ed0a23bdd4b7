// rbcflow validate: Poiseuille and Couette flow against the series solutions of model.md §6.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/commands.hpp"
#include "solver/step/validation.hpp"

namespace rbcflow::app {

namespace {

// The accuracy targets of the solver-core issue, checked on every run.
struct Targets {
  static constexpr double kSteadyAt40 = 0.005;  // steady L2 at 40 across
  static constexpr double kSteadyAt20 = 0.01;   // steady L2 at 20 across
  static constexpr double kTransient = 0.02;    // L2 at every listed time from 40 across up
};

std::string timeLabel(const ValidationRow& r) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", r.t);
  return r.steady ? "steady" : b;
}

}  // namespace

int validateCommand(const ValidateOptions& o) {
  std::vector<ValidationCase> cases;
  if (o.which != "couette") cases.push_back(ValidationCase::Poiseuille);
  if (o.which != "poiseuille") cases.push_back(ValidationCase::Couette);

  bool met = true;
  for (ValidationCase c : cases) {
    // Rows of the previous (coarser) resolution, for the observed order.
    std::vector<ValidationRow> coarser_rows, rows;
    for (int res : o.resolutions) {
      rows.clear();
      runValidation(c, res, [&](const ValidationRow& r) {
        const ValidationRow* coarser = nullptr;
        for (const auto& q : coarser_rows)
          if (q.steady == r.steady && q.t == r.t) coarser = &q;
        double order = NAN;
        if (coarser && coarser->l2_rel > 0 && r.l2_rel > 0)
          order = std::log(coarser->l2_rel / r.l2_rel) / std::log(double(res) / coarser->resolution);
        if (o.json) {
          nlohmann::json j = {{"case", validationCaseName(c)}, {"resolution", res},
                              {"l2_rel", r.l2_rel},          {"linf_rel", r.linf_rel},
                              {"steps", r.steps},            {"wall_s", r.wall_s}};
          if (r.steady) j["t"] = "steady";
          else j["t"] = r.t;
          j["order"] = std::isnan(order) ? nlohmann::json(nullptr) : nlohmann::json(order);
          std::printf("%s\n", j.dump().c_str());
        } else {
          char ord[16] = "-";
          if (!std::isnan(order)) std::snprintf(ord, sizeof ord, "%.2f", order);
          std::printf("%-10s %4d  t = %-7s  L2 %8.4f %%  Linf %8.4f %%  order %5s  steps %7llu  "
                      "wall %7.2f s\n", validationCaseName(c), res, timeLabel(r).c_str(),
                      100 * r.l2_rel, 100 * r.linf_rel, ord,
                      static_cast<unsigned long long>(r.steps), r.wall_s);
        }
        std::fflush(stdout);
        // Targets: bounds per resolution, and the error must fall with resolution.
        if (r.failed) met = false;
        if (r.steady && res == 40 && r.l2_rel > Targets::kSteadyAt40) met = false;
        if (r.steady && res == 20 && r.l2_rel > Targets::kSteadyAt20) met = false;
        if (res >= 40 && r.l2_rel > Targets::kTransient) met = false;
        // An error at round-off (the linear steady Couette profile) cannot fall any further.
        constexpr double kNoiseFloor = 1e-5;
        if (coarser && r.l2_rel >= coarser->l2_rel && coarser->l2_rel > kNoiseFloor) met = false;
        rows.push_back(r);
      });
      coarser_rows = rows;
    }
  }
  if (!o.json) std::printf("targets %s\n", met ? "met" : "MISSED");
  return met ? kExitOk : kExitFailure;
}

}  // namespace rbcflow::app
