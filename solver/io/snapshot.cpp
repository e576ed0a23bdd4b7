// FrameSnapshot construction and a snapshot's field values.
#include "solver/io/snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rbcflow {

std::vector<double> fieldValues(const FrameSnapshot& s, std::string_view name) {
  const std::size_t n = s.size();
  std::vector<double> out(name == "velocity" ? 2 * n : n);
  auto each = [&](auto value) {
    for (std::size_t i = 0; i < n; ++i) out[i] = value(i);
  };
  if (name == "kind") each([&](std::size_t i) { return double(static_cast<int>(s.kind[i])); });
  else if (name == "cell") each([&](std::size_t i) { return double(s.cell[i]); });
  else if (name == "speed") each([&](std::size_t i) { return s.v[i].norm(); });
  else if (name == "pressure") each([&](std::size_t i) { return s.p[i]; });
  else if (name == "density") each([&](std::size_t i) { return s.rho[i]; });
  else if (name == "density_deviation") each([&](std::size_t i) { return s.rho[i] / s.rho0[i] - 1.0; });
  else if (name == "velocity")
    for (std::size_t i = 0; i < n; ++i) out[2 * i] = s.v[i].x(), out[2 * i + 1] = s.v[i].y();
  else throw std::invalid_argument("unknown particle field '" + std::string(name) + "'");
  return out;
}

std::uint64_t sceneFingerprint(std::string_view resolved_scene) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a offset basis
  std::size_t start = 0;
  while (start < resolved_scene.size()) {
    std::size_t end = resolved_scene.find('\n', start);
    if (end == std::string_view::npos) end = resolved_scene.size();
    const std::string_view line = resolved_scene.substr(start, end - start + 1);
    start = end + 1;
    if (line.starts_with('#')) continue;  // where the scene was read from is not the scene
    for (unsigned char c : line) {
      h ^= c;
      h *= 1099511628211ull;  // FNV-1a prime
    }
  }
  return h;
}

FrameSnapshot takeSnapshot(const Simulation& sim, std::uint64_t fingerprint) {
  const SceneSpec& spec = sim.spec();
  const Particles& p = sim.particles();
  FrameSnapshot s;
  s.scene_name = spec.name;
  s.scene_fingerprint = fingerprint;
  s.step = sim.stepCount();
  s.t = sim.time();
  s.length = spec.length;
  s.height = spec.height;
  s.dx = spec.dx;
  s.x = p.x;
  s.v = p.v;
  s.rho = p.rho;
  s.rho0 = p.rho0;
  s.p = p.p;
  s.kind = p.kind;
  s.cell = p.cell;

  // Membranes: contiguous rings with their node velocities.
  for (const Cell& c : sim.cells()) {
    FrameSnapshot::Membrane m;
    m.x = sim.unwrappedNodes(c);
    m.v.assign(p.v.begin() + c.first, p.v.begin() + c.first + c.count);
    s.membranes.push_back(std::move(m));
  }

  // Walls: the surfaces on the domain edges that are walls. A stenosed bottom and top wall is
  // the cosine profile sampled every dx/2: a chord of length s departs from the curve by at most
  // kappa s^2 / 8, with the largest curvature kappa = (D - d)/4 (2 pi / length)^2; 0.5 nm for
  // the paper's constriction at dx = 0.2 um, far below a spacing.
  const double L = spec.length, H = spec.height;
  if (spec.stenosis_throat > 0) {
    // (1e-9: a length that is a whole number of half spacings gains no sliver segment from
    // round-off)
    const int n = std::max(1, static_cast<int>(std::ceil(L / (0.5 * spec.dx) - 1e-9)));
    std::vector<Vec2> bottom, top;
    for (int k = 0; k <= n; ++k) {
      const double x = L * k / n, rise = sim.wallRise(x);
      bottom.emplace_back(x, rise);
      top.emplace_back(x, H - rise);
    }
    s.walls.push_back(std::move(bottom));
    s.walls.push_back(std::move(top));
  } else {
    if (spec.bottom.type == SideType::Wall) s.walls.push_back({Vec2(0, 0), Vec2(L, 0)});
    if (spec.top.type == SideType::Wall) s.walls.push_back({Vec2(0, H), Vec2(L, H)});
  }
  if (spec.left.type == SideType::Wall) s.walls.push_back({Vec2(0, 0), Vec2(0, H)});
  if (spec.right.type == SideType::Wall) s.walls.push_back({Vec2(L, 0), Vec2(L, H)});

  s.global = sim.diagnostics();
  s.cells = sim.cellDiagnostics();
  return s;
}

}  // namespace rbcflow
