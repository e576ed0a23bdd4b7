#include "solver/scene/scene_check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <unistd.h>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "solver/model/fields.hpp"
#include "solver/model/membrane.hpp"
#include "solver/scene/derived.hpp"
#include "solver/scene/scene_params.hpp"

namespace rbcflow {

namespace {

// Fewest fluid particles across an extent bounded by walls.
constexpr int kMinParticlesAcross = 4;
// Relative tolerance on length/dx and height/dx being whole numbers (decimal inputs such as
// 1e-3 / 2.5e-5 are not exact in binary).
constexpr double kWholeTolerance = 1e-6;
// The largest dx per membrane spring length that still resolves the membrane; the paper uses
// dx ~ l0 ~ 0.2 um.
constexpr double kMaxDxPerSpring = 1.5;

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

  // A key of an array element that the file did not write ("cells[1].radius") is located at
  // its element's [[cells]] header.
  void add(const std::string& key, std::string reason) {
    auto it = s_.positions.find(key);
    if (it == s_.positions.end() && splitElementPath(key).index)
      it = s_.positions.find(key.substr(0, key.find(']') + 1));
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

// A length for a message in micrometres, to 4 significant digits: "2.117 um".
std::string microns(double v) {
  return approx(v * 1e6) + " um";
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
  // A lattice too large to count, or an empty one, makes every other geometric check meaningless.
  if (d.nx < 0 || d.ny < 0) {
    r.add("domain", "the fluid lattice is too large to build: length / dx = " +
                        approx(s.length / s.dx) + ", height / dx = " + approx(s.height / s.dx) +
                        " (at most " + approx(double(kMaxParticles)) + " particles)");
    return;
  }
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

// Why a key that has no meaning in this scene (paramApplies) must not hold a value of its own.
std::string inapplicableReason(const ParamInfo& p) {
  if (p.key == "drive.body_force")
    return "has no effect with drive.mode = \"inlet_band\", which drives the flow by "
           "drive.pressure_drop; set drive.mode = \"uniform\" or remove it";
  if (p.section() == "drive")
    return "has no effect with drive.mode = \"uniform\"; set drive.mode = \"inlet_band\" to "
           "drive the flow by a pressure drop, or remove it";
  if (p.section() == "stenosis")
    return "has no effect while stenosis.throat = 0 (a straight channel); set stenosis.throat, "
           "or remove it";
  return "has no effect in this scene";
}

// Keys without meaning here (other than side velocities, checked with the sides) must keep their
// default: otherwise a forgotten drive.mode or stenosis.throat would silently be ignored.
void checkInapplicable(Report& r, const SceneSpec& s) {
  for (const ParamInfo& p : sceneParams()) {
    if (p.section().rfind("boundary.", 0) == 0 || paramApplies(p, s)) continue;
    if (formatTomlValue(p.get(s, 0)) != p.default_text) r.add(p.key, inapplicableReason(p));
  }
}

// The inlet band needs a pressure, a periodic x axis to recirculate through, and a width that is
// a thin strip of the domain holding at least one particle column.
void checkDrive(Report& r, const SceneSpec& s) {
  if (s.drive_mode != DriveMode::InletBand) return;
  if (s.pressure_drop <= 0)
    r.add("drive.pressure_drop",
          "an inlet_band drive needs pressure_drop > 0 (the inlet pressure, outlet 0), got " +
              formatNumber(s.pressure_drop) + " Pa");
  if (s.left.type != SideType::Periodic || s.right.type != SideType::Periodic)
    r.add("drive.mode",
          "an inlet_band drive needs a periodic x axis, so that the plasma leaving at x = length "
          "re-enters through the band at x = 0; make boundary.left and boundary.right periodic");
  if (s.band_width >= s.length)
    r.add("drive.band_width",
          "band width " + formatNumber(s.band_width) + " m is not shorter than the domain length " +
              formatNumber(s.length) + " m; the band 0 <= x < band_width is a strip at the inlet");
  else if (s.band_width < s.dx)
    r.add("drive.band_width", "band width " + formatNumber(s.band_width) +
                                  " m is narrower than dx = " + formatNumber(s.dx) +
                                  " m, so the band may hold no particle column; use at least dx");
}

// Whether the stenosis is one the wall profile can be built from (checkStenosis passes).
bool stenosisValid(const SceneSpec& s) {
  return s.stenosis_throat > 0 && s.bottom.type == SideType::Wall && s.top.type == SideType::Wall &&
         s.stenosis_throat < s.height && s.stenosis_length > 0 &&
         s.stenosis_center - 0.5 * s.stenosis_length >= 0 &&
         s.stenosis_center + 0.5 * s.stenosis_length <= s.length;
}

// A stenosis narrows both walls: it needs them, a throat inside the channel that the lattice
// resolves, and a constriction of positive length inside [0, length].
void checkStenosis(Report& r, const SceneSpec& s) {
  if (s.stenosis_throat <= 0) return;
  const bool bottom = s.bottom.type != SideType::Wall, top = s.top.type != SideType::Wall;
  if (bottom || top)
    r.add("stenosis.throat", std::string("a stenosis narrows the bottom and top walls, but ") +
                                 (bottom && top ? "boundary.bottom and boundary.top are"
                                  : bottom      ? "boundary.bottom is"
                                                : "boundary.top is") +
                                 " periodic; make boundary.bottom and boundary.top walls");
  if (s.stenosis_throat >= s.height)
    r.add("stenosis.throat", "throat " + formatNumber(s.stenosis_throat) +
                                 " m is not narrower than the channel height " +
                                 formatNumber(s.height) +
                                 " m; use a smaller throat, or 0 for a straight channel");
  else if (s.stenosis_throat < kMinParticlesAcross * s.dx)
    r.add("stenosis.throat", "throat not resolved: " + approx(s.stenosis_throat / s.dx) +
                                 " particle spacings across the throat, at least " +
                                 std::to_string(kMinParticlesAcross) + " needed; reduce dx");
  const double lo = s.stenosis_center - 0.5 * s.stenosis_length;
  const double hi = s.stenosis_center + 0.5 * s.stenosis_length;
  if (s.stenosis_length <= 0)
    r.add("stenosis.length", "a stenosis (throat " + formatNumber(s.stenosis_throat) +
                                 " m) needs length > 0, got " + formatNumber(s.stenosis_length) +
                                 " m");
  else if (lo < 0 || hi > s.length)
    r.add("stenosis.center", "the constriction center -+ length/2 = [" + approx(lo) + ", " +
                                 approx(hi) + "] m leaves the domain [0, " +
                                 formatNumber(s.length) +
                                 "] m; move stenosis.center or shorten stenosis.length");
}

// Distance from p to the segment [a, b].
double segmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Distance from p to the boundary of the closed polygon.
double polygonDistance(const Vec2& p, const std::vector<Vec2>& poly) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    best = std::min(best, segmentDistance(p, poly[j], poly[i]));
  return best;
}

// One cell's rest shape as placed in the domain.
struct PlacedCell {
  std::vector<Vec2> nodes;  // rotated by the orientation and moved to the centre [m], (88)
  Vec2 center;              // the cell's centre [m]
  double thickness = 0;     // rest-shape thickness, across its long axis [m]
  double reach = 0;         // largest node distance from the centre [m]
  Vec2 lo, hi;              // bounding box [m]
};

PlacedCell place(const CellSpec& c, const RestShape& shape) {
  PlacedCell out;
  out.thickness = shape.thickness;
  out.center = c.center;
  out.nodes = placeRing(shape.nodes, c.center, c.orientation);
  out.lo = Vec2::Constant(std::numeric_limits<double>::infinity());
  out.hi = -out.lo;
  for (const Vec2& q : shape.nodes) out.reach = std::max(out.reach, q.norm());
  for (const Vec2& x : out.nodes) {
    out.lo = out.lo.cwiseMin(x);
    out.hi = out.hi.cwiseMax(x);
  }
  return out;
}

// Every membrane node at least dx inside the walls (the rotated rest shape, against the wall
// surfaces of `walls`: the scene's, including a valid stenosis), and the cell shorter than a
// periodic extent by dx.
void checkCellInDomain(Report& r, const SceneSpec& s, const SceneSpec& walls, std::size_t i,
                       const PlacedCell& c) {
  const std::string name = "cells[" + std::to_string(i) + "]";
  const std::string key = name + ".center";

  // On a periodic axis the centre lies in the domain's period (a centre 20 periods away would
  // be wrapped silently and almost surely not where the user meant).
  const Vec2 centre = s.cells[i].center;
  if (s.left.type == SideType::Periodic && (centre.x() < 0 || centre.x() > s.length))
    r.add(key, name + " centre x = " + formatNumber(centre.x()) + " m lies outside the periodic "
                      "length [0, " + formatNumber(s.length) + "] m; give it inside the domain");
  if (s.bottom.type == SideType::Periodic && (centre.y() < 0 || centre.y() > s.height))
    r.add(key, name + " centre y = " + formatNumber(centre.y()) + " m lies outside the periodic "
                      "height [0, " + formatNumber(s.height) + "] m; give it inside the domain");

  // Walls: the nearest node, and the wall it is nearest to, by the distance the solver's wall
  // terms use (a node's x wrapped into a periodic length).
  double nearest = std::numeric_limits<double>::infinity();
  const char* wall = "";
  const auto consider = [&](const Vec2& x, int side, const char* which) {
    const double distance = signedWallDistance(walls, x, side);
    if (distance < nearest) nearest = distance, wall = which;
  };
  for (Vec2 x : c.nodes) {
    if (s.left.type == SideType::Periodic) x.x() -= s.length * std::floor(x.x() / s.length);
    if (s.left.type == SideType::Wall && s.right.type == SideType::Wall) {
      consider(x, kLeft, "left");
      consider(x, kRight, "right");
    }
    if (s.bottom.type == SideType::Wall && s.top.type == SideType::Wall) {
      consider(x, kBottom, "bottom");
      consider(x, kTop, "top");
    }
  }
  const std::string rule =
      "; every node of its rest shape (rotated by its orientation) must be "
      "at least dx = " +
      microns(s.dx) + " from the wall surface";
  if (nearest < 0)
    r.add(key, name + " leaves the channel: its rest shape crosses the " + wall + " wall by " +
                   microns(-nearest) + rule);
  else if (nearest < s.dx)
    r.add(key, name + " is too close to the " + wall + " wall: its rest shape comes within " +
                   microns(nearest) + " of the wall surface" + rule);

  // Periodic axes: the cell and its own image must not touch.
  const std::array<std::pair<const char*, double>, 2> extents{
      {{"length", s.length}, {"height", s.height}}};
  const std::array<bool, 2> periodic{s.left.type == SideType::Periodic,
                                     s.bottom.type == SideType::Periodic};
  for (int a = 0; a < 2; ++a) {
    const double size = c.hi[a] - c.lo[a];
    if (periodic[a] && size + s.dx > extents[a].second)
      r.add(key, name + " does not fit the periodic " + extents[a].first + ": its rest shape is " +
                     microns(size) + " across " + (a == 0 ? "x" : "y") + ", which with dx = " +
                     microns(s.dx) + " to its own periodic image needs " + microns(size + s.dx) +
                     ", but domain." + extents[a].first + " is " + microns(extents[a].second));
  }
}

// Two cells overlap when a node of one lies inside the other's rest shape or within dx of its
// membrane, periodic images included.
void checkCellPair(Report& r, const SceneSpec& s, std::size_t i, std::size_t j, const PlacedCell& a,
                   const PlacedCell& b) {
  std::vector<double> shifts_x{0.0}, shifts_y{0.0};
  if (s.left.type == SideType::Periodic) shifts_x = {-s.length, 0.0, s.length};
  if (s.bottom.type == SideType::Periodic) shifts_y = {-s.height, 0.0, s.height};
  double nearest = std::numeric_limits<double>::infinity();
  bool intersect = false;
  for (const double sx : shifts_x)
    for (const double sy : shifts_y) {
      const Vec2 shift(sx, sy);
      if ((b.center + shift - a.center).norm() > a.reach + b.reach + s.dx)
        continue;  // cannot come close
      std::vector<Vec2> moved(b.nodes);
      for (Vec2& x : moved) x += shift;
      for (const Vec2& x : a.nodes) {
        nearest = std::min(nearest, polygonDistance(x, moved));
        intersect = intersect || insidePolygon(moved, x);
      }
      for (const Vec2& x : moved) {
        nearest = std::min(nearest, polygonDistance(x, a.nodes));
        intersect = intersect || insidePolygon(a.nodes, x);
      }
    }
  if (!intersect && nearest >= s.dx) return;
  const std::string first = "cells[" + std::to_string(i) + "]";
  const std::string second = "cells[" + std::to_string(j) + "]";
  const std::string rule = "; their membranes must stay at least dx = " + microns(s.dx) + " apart";
  r.add(second + ".center",
        second + " overlaps " + first + ": " +
            (intersect ? "their rest shapes intersect (a node of one lies inside the other; "
                         "smallest node-to-membrane distance " +
                             microns(nearest) + ")"
                       : "their rest shapes come within " + microns(nearest) + " of each other") +
            rule);
}

// Cells: the lattice resolves their membranes, each lies inside the domain and fits the throat,
// and no two overlap.
void checkCells(Report& r, const SceneSpec& s) {
  if (s.cells.empty()) return;

  // Resolution: dx against the shortest spring of all cells.
  auto springOf = [](const CellSpec& c) { return membraneParams(c).l0; };
  std::size_t smallest = 0;
  for (std::size_t i = 1; i < s.cells.size(); ++i)
    if (springOf(s.cells[i]) < springOf(s.cells[smallest])) smallest = i;
  const double spring = springOf(s.cells[smallest]);
  if (s.dx > kMaxDxPerSpring * spring)
    r.add("domain.dx", "dx = " + formatNumber(s.dx) + " m does not resolve the membrane of cells[" +
                           std::to_string(smallest) + "]: its spring length 2 pi r_c / " +
                           std::to_string(s.cells[smallest].nodes) + " is " + approx(spring) +
                           " m, and dx may be at most " + approx(kMaxDxPerSpring) +
                           " times that, " + approx(kMaxDxPerSpring * spring) +
                           " m; reduce dx, or use fewer nodes (cells[].nodes)");

  // Each cell on its own: inside the domain, and thin enough for the throat.
  // The rest shapes' cost first: the distinct ones (by what the shape depends on) together.
  std::set<RestShapeKey> distinct;
  std::size_t shape_nodes = 0;
  for (const CellSpec& c : s.cells)
    if (distinct.insert(restShapeKey(c.area_ratio, membraneParams(c), std::size_t(c.nodes))).second)
      shape_nodes += std::size_t(c.nodes);
  if (shape_nodes > kMaxRestShapeNodes) {
    r.add("cells[0].nodes", std::to_string(distinct.size()) + " distinct rest shapes of " +
                                std::to_string(shape_nodes) + " nodes together, more than the " +
                                std::to_string(kMaxRestShapeNodes) +
                                " rbcflow minimises for one scene; give cells the same area ratio, "
                                "nodes and stiffness ratios K_l/K_b, K_s/K_b, or fewer nodes");
    return;
  }

  // Each cell's rest shape as Simulation seeds it: one that did not converge is refused (its
  // geometry is still what the placement checks below need). The walls they are placed against
  // leave out a stenosis that fails its own checks (checkStenosis reports it).
  SceneSpec walls = s;
  if (!stenosisValid(s)) walls.stenosis_throat = 0;
  std::vector<PlacedCell> placed;
  for (std::size_t i = 0; i < s.cells.size(); ++i) {
    const CellSpec& c = s.cells[i];
    const RestShape shape =
        restShape(c.radius, c.area_ratio, membraneParams(c), std::size_t(c.nodes));
    if (!shape.converged)
      r.add("cells[" + std::to_string(i) + "].nodes",
            "the rest shape of cells[" + std::to_string(i) + "] did not converge: after " +
                std::to_string(shape.iterations) + " Newton iterations the largest force on a node is " +
                approx(shape.max_force) + " N/m, more than 1e-5 K_b / r_c = " +
                approx(1e-5 * c.k_b / c.radius) +
                " N/m; use fewer nodes (cells[].nodes), or a larger bending_stiffness");
    placed.push_back(place(c, shape));
    checkCellInDomain(r, s, walls, i, placed.back());
    if (stenosisValid(s) && placed.back().thickness > s.stenosis_throat)
      r.add("cells[" + std::to_string(i) + "].radius",
            "cells[" + std::to_string(i) + "] cannot pass the stenosis: its rest-shape thickness " +
                microns(placed.back().thickness) +
                " (the narrowest it can squeeze to without compressing its area) exceeds the "
                "throat diameter stenosis.throat = " +
                microns(s.stenosis_throat));
  }

  // Every pair.
  for (std::size_t i = 0; i < placed.size(); ++i)
    for (std::size_t j = i + 1; j < placed.size(); ++j)
      checkCellPair(r, s, i, j, placed[i], placed[j]);
}

// What a run costs and whether it can run at all: particle count and memory, finite and positive
// derived quantities, a time that advances, bounded rows and frames, no duplicate fields.
void checkResources(Report& r, const SceneSpec& s, const Derived& d) {
  // Particles: the fluid lattice, the wall layers around it, and the membranes.
  const double walls_x = s.left.type == SideType::Wall ? 2.0 * d.wall_layers * (d.ny + 2.0 * d.wall_layers) : 0;
  const double walls_y = s.bottom.type == SideType::Wall ? 2.0 * d.wall_layers * d.nx : 0;
  double particles = double(d.nx) * d.ny + walls_x + walls_y;
  for (const CellSpec& c : s.cells) particles += c.nodes;
  const double bytes = particles * kBytesPerParticle;
  const double memory = physicalMemoryBytes();
  if (particles > double(kMaxParticles))
    r.add("domain.dx", "about " + approx(particles) + " particles: more than the " +
                           approx(double(kMaxParticles)) + " rbcflow can index; raise dx or "
                           "shrink the domain");
  else if (memory > 0 && bytes > memory)
    r.add("domain.dx", "about " + approx(particles) + " particles need about " +
                           approx(bytes / 1e9) + " GB (" + approx(kBytesPerParticle) +
                           " B each), more than this machine's " + approx(memory / 1e9) +
                           " GB of memory; raise dx or shrink the domain");

  // The sound speed and every step limit: finite and positive, or nothing can be stepped.
  if (!(std::isfinite(d.c0) && d.c0 > 0))
    r.add("sph.expected_speed", "the sound speed c0 = " + approx(d.c0) + " m/s is not a finite "
                                "positive speed (from sph.expected_speed and sph.sound_speed_factor)");
  const double limit = s.dt > 0 ? s.dt : d.limits.smallest();
  if (!(std::isfinite(limit) && limit > 0))
    r.add(s.dt > 0 ? "time.dt" : "sph.expected_speed",
          "the time step would be " + approx(limit) + " s (the " + dtLimitName(d.limits.binding()) +
              " limit): it must be finite and positive");
  else {
    // t must advance: a step below the rounding of the end time leaves t where it is.
    if (limit < s.end_time * kMinStepPerEndTime)
      r.add(s.dt > 0 ? "time.dt" : "time.end",
            "a step of " + approx(limit) + " s is below " + approx(kMinStepPerEndTime) +
                " of the end time " + formatNumber(s.end_time) +
                " s: t would stop advancing in double precision");
    else if (s.end_time / limit > kMaxSteps)
      r.add(s.dt > 0 ? "time.dt" : "time.end",
            "about " + approx(s.end_time / limit) + " steps of " + approx(limit) +
                " s to reach " + formatNumber(s.end_time) + " s: more than " +
                approx(kMaxSteps) + "; shorten time.end or raise dx");
  }

  // Output: rows and frames bounded, so that a tiny interval cannot fill the disk.
  if (s.output_interval > 0) {
    const double rows = s.end_time / s.output_interval;
    const double frames = rows / std::max(1, s.frame_every);
    if (rows > kMaxRows)
      r.add("output.interval", "about " + approx(rows) + " diagnostics rows: more than " +
                                   approx(kMaxRows) + "; raise output.interval");
    else if ((s.vtk || s.h5_fields || s.render_frames) && frames > kMaxFrames)
      r.add("output.frame_every",
            "about " + approx(frames) + " frames of about " + approx(particles * 40 / 1e6) +
                " MB each: more than " + approx(kMaxFrames) +
                "; raise output.interval or output.frame_every, or turn the frames off");
  }
  std::vector<std::string> seen;
  for (const std::string& f : splitFieldList(s.fields)) {
    if (std::find(seen.begin(), seen.end(), f) != seen.end())
      r.add("output.fields", "'" + f + "' is listed twice");
    seen.push_back(f);
  }
}

}  // namespace

double physicalMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? double(pages) * double(size) : 0;
}

// Ranges first; the semantic checks assume values inside them.
// Output fields and the colouring field must be in the particle field table.
void checkOutput(Report& r, const SceneSpec& s) {
  auto known = [] {
    std::string list;
    for (const FieldInfo& f : particleFields()) list += (list.empty() ? "" : ", ") + std::string(f.name);
    return list;
  };
  for (const std::string& name : splitFieldList(s.fields))
    if (!findParticleField(name))
      r.add("output.fields", "unknown field '" + name + "' (known: " + known() + ")");
  // Any field but the particle labels; a vector field colours by its norm (as rbcflow render).
  if (!s.render_color_by.empty()) {
    const FieldInfo* f = findParticleField(s.render_color_by);
    if (!f || f->name == "kind" || f->name == "cell")
      r.add("render.color_by", "'" + s.render_color_by + "' cannot colour a frame: use a field other "
                               "than kind and cell (known: " + known() + ")");
  }
  if (s.render_movie && !s.render_frames)
    r.add("render.movie", "a movie needs the PNG frames: set render.frames = true too");
}

std::vector<SceneError> checkScene(const SceneSpec& s) {
  Report r(s);
  for (const ParamInfo& p : sceneParams())
    for (std::size_t i = 0; i < paramElements(p, s); ++i)
      if (const auto why = checkParamValue(p, p.get(s, i))) r.add(p.elementKey(i), *why);
  if (!r.empty()) return r.take();

  // Boundaries: pairs agree, velocities only on walls and along them.
  const std::array<SideRef, 4> sides{
      {{"left", &s.left, 1}, {"right", &s.right, 1}, {"bottom", &s.bottom, 0}, {"top", &s.top, 0}}};
  checkAxisPair(r, sides[0], sides[1]);
  checkAxisPair(r, sides[2], sides[3]);
  for (const SideRef& side : sides) checkSideVelocity(r, side, s.expected_speed);

  // Keys without meaning here, and the drive.
  checkInapplicable(r, s);
  checkDrive(r, s);
  checkOutput(r, s);

  // Geometry and resolution, what it costs, then the stenosis and the cells placed in it.
  const Derived d = derive(s);
  checkGeometry(r, s, d);
  if (d.nx > 0 && d.ny > 0) checkResources(r, s, d);
  checkStenosis(r, s);
  if (s.cells.size() > kMaxCells)
    r.add("cells", std::to_string(s.cells.size()) + " cells: at most " + std::to_string(kMaxCells));
  else if (d.nx > 0 && d.ny > 0)
    checkCells(r, s);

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
