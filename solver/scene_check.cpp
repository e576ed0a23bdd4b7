#include "solver/scene_check.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "solver/derived.hpp"
#include "solver/scene_params.hpp"

namespace rbcflow {

namespace {

// Fewest fluid particles across an extent bounded by walls.
constexpr int kMinParticlesAcross = 4;
// Relative tolerance on length/dx and height/dx being whole numbers (decimal inputs such as
// 1e-3 / 2.5e-5 are not exact in binary).
constexpr double kWholeTolerance = 1e-6;

// One side of the domain, with its key prefix and the velocity component along it.
struct SideRef {
  const char* name;      // "left"
  const SideSpec* side;  // the spec's side
  int tangential;        // index of the velocity component along the wall (1 = vy, 0 = vx)
};

// The errors found so far, each located through the spec's positions.
class Report {
 public:
  explicit Report(const SceneSpec& s) : s_(s) {}

  void add(const std::string& key, std::string reason) {
    const auto it = s_.positions.find(key);
    const SourcePos pos = it == s_.positions.end() ? SourcePos{} : it->second;
    errors_.push_back({s_.source_file, pos.line, pos.column, key, std::move(reason)});
  }
  // Whether the scene file wrote this key (a default was not used).
  bool given(const std::string& key) const { return s_.positions.count(key) > 0; }
  bool empty() const { return errors_.empty(); }
  std::vector<SceneError> take() { return std::move(errors_); }

 private:
  const SceneSpec& s_;
  std::vector<SceneError> errors_;
};

// A computed value for a message, to 4 significant digits (10.4, not 10.399999999999999).
std::string approx(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

const char* typeWord(SideType t) {
  return t == SideType::Periodic ? "periodic" : "a wall";
}

// Both sides of an axis must agree; the error goes on the side the file set (the second if both).
void checkAxisPair(Report& r, const SideRef& a, const SideRef& b) {
  if (a.side->type == b.side->type) return;
  const std::string ka = std::string("boundary.") + a.name + ".type";
  const std::string kb = std::string("boundary.") + b.name + ".type";
  const bool blame_a = r.given(ka) && !r.given(kb);
  r.add(blame_a ? ka : kb, std::string("periodic and walled on the same axis: boundary.") + a.name +
                               " is " + typeWord(a.side->type) + " but boundary." + b.name +
                               " is " + typeWord(b.side->type) +
                               "; make both periodic or both walls");
}

// A periodic side has no velocity; a wall moves only along itself and no faster than the flow
// the sound speed was chosen for.
void checkSideVelocity(Report& r, const SideRef& ref, double expected_speed) {
  const std::string key = std::string("boundary.") + ref.name + ".velocity";
  const Vec2& v = ref.side->velocity;
  if (ref.side->type == SideType::Periodic) {
    if (v != Vec2::Zero() || r.given(key))
      r.add(key, "a velocity is given for a periodic side; only walls have a velocity");
    return;
  }
  const int normal = 1 - ref.tangential;
  if (v[normal] != 0.0) {
    const char* along = ref.tangential == 0 ? "vx" : "vy";
    const char* across = normal == 0 ? "vx" : "vy";
    r.add(key, std::string("a wall velocity must be tangential: the ") + ref.name +
                   " wall may only have " + along + ", but " + across + " = " +
                   formatNumber(v[normal]) + " m/s (walls do not move normally)");
  }
  if (v.norm() > expected_speed)
    r.add(key, "wall speed " + formatNumber(v.norm()) +
                   " m/s exceeds sph.expected_speed = " + formatNumber(expected_speed) +
                   " m/s; raise sph.expected_speed so that the sound speed covers it");
}

// The lattice must fill the domain exactly, resolve every walled extent and leave every
// periodic extent long enough for a unique minimum image.
void checkGeometry(Report& r, const SceneSpec& s, const Derived& d) {
  // An empty lattice makes every other geometric check meaningless.
  if (d.nx == 0 || d.ny == 0) {
    r.add("domain",
          "empty domain: no fluid particle fits (length / dx = " + approx(s.length / s.dx) +
              ", height / dx = " + approx(s.height / s.dx) + "); dx must not exceed the domain");
    return;
  }
  struct Axis {
    const char* extent;  // "length"
    double size;         // [m]
    int count;           // fluid particles across
    const SideSpec* lo;
    const SideSpec* hi;
  };
  const std::array<Axis, 2> axes{{{"length", s.length, d.nx, &s.left, &s.right},
                                  {"height", s.height, d.ny, &s.bottom, &s.top}}};
  for (const Axis& a : axes) {
    // Whole number of spacings.
    const double ratio = a.size / s.dx;
    if (std::abs(ratio - std::round(ratio)) > kWholeTolerance * ratio)
      r.add("domain.dx", std::string("dx does not divide the domain: ") + a.extent +
                             " / dx = " + approx(ratio) + " is not a whole number");
    if (a.lo->type != a.hi->type) continue;  // reported by checkAxisPair

    // Walled: enough particles between the walls.
    if (a.lo->type == SideType::Wall && a.count < kMinParticlesAcross)
      r.add("domain.dx", "channel not resolved: " + std::to_string(a.count) +
                             " particles across the " + a.extent + " between the walls, at least " +
                             std::to_string(kMinParticlesAcross) + " needed; reduce dx");

    // Periodic: the interaction range plus skin must fit twice, or an image pair is ambiguous.
    const double reach = 2.0 * (d.support + s.neighbor_skin * s.dx);
    if (a.lo->type == SideType::Periodic && a.size < reach)
      r.add(std::string("domain.") + a.extent,
            std::string("periodic ") + a.extent + " " + formatNumber(a.size) +
                " m is shorter than 2 (2h + skin dx) = " + approx(reach) +
                " m, so the minimum image is not unique; lengthen the domain or reduce dx");
  }
}

}  // namespace

// Ranges first; the semantic checks assume values inside them.
std::vector<SceneError> checkScene(const SceneSpec& s) {
  Report r(s);
  for (const ParamInfo& p : sceneParams())
    if (const auto why = checkParamValue(p, p.get(s, 0))) r.add(p.key, *why);
  if (!r.empty()) return r.take();

  // Boundaries: pairs agree, velocities only on walls and along them.
  const std::array<SideRef, 4> sides{
      {{"left", &s.left, 1}, {"right", &s.right, 1}, {"bottom", &s.bottom, 0}, {"top", &s.top, 0}}};
  checkAxisPair(r, sides[0], sides[1]);
  checkAxisPair(r, sides[2], sides[3]);
  for (const SideRef& side : sides) checkSideVelocity(r, side, s.expected_speed);

  // Geometry and resolution.
  const Derived d = derive(s);
  checkGeometry(r, s, d);

  // A fixed step within the stability limits of model.md §2.
  if (s.dt > 0 && s.dt > d.limits.smallest())
    r.add("time.dt", "dt = " + formatNumber(s.dt) + " s is above the stability limit: the " +
                         dtLimitName(d.limits.binding()) + " limit is " +
                         approx(d.limits.smallest()) +
                         " s; lower time.dt or set it to 0 for adaptive steps");

  // Output rows must fall inside the run.
  if (s.output_interval > s.end_time)
    r.add("output.interval", "output interval " + formatNumber(s.output_interval) +
                                 " s exceeds the end time " + formatNumber(s.end_time) +
                                 " s; use at most the end time, or 0 for the end only");
  return r.take();
}

}  // namespace rbcflow
