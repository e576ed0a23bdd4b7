// rbcflow shape: the equilibrium (rest) shape of a membrane ring (model.md §3).
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/commands.hpp"
#include "solver/model/membrane.hpp"

namespace rbcflow::app {

int shapeCommand(const ShapeOptions& o) {
  const MembraneParams k;  // paper Table 1
  const RestShape s = restShape(o.radius, o.area_ratio, k, static_cast<std::size_t>(o.nodes));
  if (!s.converged) {
    std::fprintf(stderr, "rbcflow shape: the minimisation did not converge in %d iterations\n",
                 s.iterations);
    return kExitNumerical;
  }
  if (o.json) {
    nlohmann::json j = {{"radius", o.radius},       {"area_ratio", o.area_ratio},
                        {"nodes", o.nodes},         {"length", s.length},
                        {"thickness", s.thickness},
                        {"area", s.area},           {"perimeter", s.perimeter},
                        {"energy", s.energy},       {"iterations", s.iterations}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("rest shape of r_c = %.4g um, s* = %.4g (%d nodes)\n", o.radius * 1e6, o.area_ratio,
                o.nodes);
    std::printf("  length     %8.4f um\n", s.length * 1e6);
    std::printf("  thickness  %8.4f um   (DI = %.3f)\n", s.thickness * 1e6, s.length / s.thickness);
    std::printf("  area       %8.4f um^2\n", s.area * 1e12);
    std::printf("  perimeter  %8.4f um\n", s.perimeter * 1e6);
  }
  return kExitOk;
}

}  // namespace rbcflow::app
