// rbcflow check and rbcflow keys: a scene checked with its time-step limits, and the reference
// of every scene key.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <utility>

#include "app/cli/commands.hpp"
#include "solver/scene/derived.hpp"
#include "solver/scene/scene_reference.hpp"

namespace rbcflow::app {

int checkCommand(const std::string& scene, const std::vector<std::string>& overrides) {
  auto spec = loadScene(scene, overrides);
  if (!spec) return kExitBadInput;
  const Derived d = derive(*spec);
  std::printf("%s: ok  (%d x %d fluid lattice, h = %g m, c0 = %g m/s, dt limit %g s [%s])\n",
              scene.c_str(), d.nx, d.ny, d.h, d.c0, d.limits.smallest(),
              dtLimitName(d.limits.binding()));
  // Every step limit at rest, so that one can see how far the others are from the binding one.
  auto g4 = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return std::string(b);
  };
  std::string limits;
  const std::pair<DtLimit, double> all[] = {{DtLimit::Acoustic, d.limits.acoustic},
                                            {DtLimit::Viscous, d.limits.viscous},
                                            {DtLimit::BodyForce, d.limits.body_force},
                                            {DtLimit::Membrane, d.limits.membrane}};
  for (const auto& [which, value] : all)
    if (std::isfinite(value)) limits += std::string(limits.empty() ? "" : ", ") + dtLimitName(which) + " " + g4(value);
  // The membrane's limit binds each of its sub-steps (time.membrane_substeps).
  const int nsub = membraneSubsteps(*spec, d.limits, spec->dt > 0 ? spec->dt : d.limits.smallest());
  if (!spec->cells.empty() && nsub > 1) limits += " (x " + std::to_string(nsub) + " sub-steps)";
  std::printf("  dt limits at rest [s]: %s%s\n", limits.c_str(),
              spec->dt > 0 ? ("; time.dt = " + g4(spec->dt) + " fixed").c_str() : "");
  return kExitOk;
}

int keysCommand() {
  std::cout << sceneReferenceMarkdown();
  return kExitOk;
}

}  // namespace rbcflow::app
