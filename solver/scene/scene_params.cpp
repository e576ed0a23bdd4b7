#include "solver/scene/scene_params.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <set>
#include <system_error>
#include <utility>

namespace rbcflow {

namespace {

// Choice names, indexed by the enum's value.
constexpr std::array<const char*, 2> kSideTypeNames{"periodic", "wall"};
constexpr std::array<const char*, 2> kDensityModeNames{"summation", "membrane_from_fluid"};
constexpr std::array<const char*, 2> kDriveModeNames{"uniform", "inlet_band"};

// SceneSpec field -> ParamValue, one overload per field type.
ParamValue toValue(double v) {
  return v;
}
ParamValue toValue(int v) {
  return std::int64_t{v};
}
ParamValue toValue(bool v) {
  return v;
}
ParamValue toValue(const std::string& v) {
  return v;
}
ParamValue toValue(const Vec2& v) {
  return v;
}
ParamValue toValue(SideType t) {
  return std::string(kSideTypeNames[static_cast<int>(t)]);
}
ParamValue toValue(DensityMode m) {
  return std::string(kDensityModeNames[static_cast<int>(m)]);
}
ParamValue toValue(DriveMode m) {
  return std::string(kDriveModeNames[static_cast<int>(m)]);
}

// Index of `name` in a choice list; the caller has checked that it is there.
template <std::size_t N>
int choiceIndex(const std::array<const char*, N>& names, const std::string& name) {
  for (std::size_t i = 0; i < N; ++i)
    if (name == names[i]) return static_cast<int>(i);
  return 0;
}

// ParamValue -> SceneSpec field, the inverse of toValue.
void fromValue(const ParamValue& v, double& out) {
  out = std::get<double>(v);
}
void fromValue(const ParamValue& v, int& out) {
  out = static_cast<int>(std::get<std::int64_t>(v));
}
void fromValue(const ParamValue& v, bool& out) {
  out = std::get<bool>(v);
}
void fromValue(const ParamValue& v, std::string& out) {
  out = std::get<std::string>(v);
}
void fromValue(const ParamValue& v, Vec2& out) {
  out = std::get<Vec2>(v);
}
void fromValue(const ParamValue& v, SideType& out) {
  out = static_cast<SideType>(choiceIndex(kSideTypeNames, std::get<std::string>(v)));
}
void fromValue(const ParamValue& v, DensityMode& out) {
  out = static_cast<DensityMode>(choiceIndex(kDensityModeNames, std::get<std::string>(v)));
}
void fromValue(const ParamValue& v, DriveMode& out) {
  out = static_cast<DriveMode>(choiceIndex(kDriveModeNames, std::get<std::string>(v)));
}

// One table entry under construction: key, type and unit first, then the optional attributes,
// and last the field it reads and writes.
class Entry {
 public:
  Entry(std::string key, ParamType type, std::string unit) {
    p_.key = std::move(key);
    p_.type = type;
    p_.unit = std::move(unit);
  }
  Entry& range(ParamRange r) {
    p_.range = r;
    return *this;
  }
  Entry& choices(std::vector<std::string> c) {
    p_.choices = std::move(c);
    return *this;
  }
  Entry& byDefault(std::string text) {
    p_.default_text = std::move(text);
    return *this;
  }
  Entry& required(std::string reason = {}) {
    p_.required = true;
    p_.required_reason = std::move(reason);
    return *this;
  }
  Entry& doc(std::string text) {
    p_.doc = std::move(text);
    return *this;
  }
  Entry& live() {
    p_.edit = EditPolicy::Live;
    return *this;
  }
  Entry& fixed() {
    p_.edit = EditPolicy::Fixed;
    return *this;
  }
  Entry& slider(double min, double max, bool log = false) {
    p_.slider = {min, max, log};
    return *this;
  }

  // Accessors from a projection `[](auto& s) -> auto& { return s.field; }` (fixed sections).
  template <class Proj>
  ParamInfo field(Proj proj) {
    p_.get = [proj](const SceneSpec& s, std::size_t) { return toValue(proj(s)); };
    p_.set = [proj](SceneSpec& s, std::size_t, const ParamValue& v) { fromValue(v, proj(s)); };
    return std::move(p_);
  }

  // Accessors of one field of an array element, from the array member and a projection
  // `[](auto& c) -> auto& { return c.field; }`. An element past the end reads as a default
  // element, and writing it grows the array.
  template <class Elem, class Proj>
  ParamInfo element(std::vector<Elem> SceneSpec::*array, Proj proj) {
    p_.get = [array, proj](const SceneSpec& s, std::size_t i) {
      const std::vector<Elem>& a = s.*array;
      if (i < a.size()) return toValue(proj(a[i]));
      const Elem defaults{};
      return toValue(proj(defaults));
    };
    p_.set = [array, proj](SceneSpec& s, std::size_t i, const ParamValue& v) {
      std::vector<Elem>& a = s.*array;
      if (i >= a.size()) a.resize(i + 1);
      fromValue(v, proj(a[i]));
    };
    return std::move(p_);
  }

 private:
  ParamInfo p_;
};

// Range shorthands.
ParamRange above(double lo) {
  return {lo, std::nullopt, false, true};
}
ParamRange atLeast(double lo) {
  return {lo, std::nullopt, true, true};
}
ParamRange closed(double lo, double hi) {
  return {lo, hi, true, true};
}
ParamRange openClosed(double lo, double hi) {
  return {lo, hi, false, true};
}

template <std::size_t N>
std::vector<std::string> names(const std::array<const char*, N>& array) {
  return {array.begin(), array.end()};
}

// The entries of one [boundary.<side>] section.
void addSide(std::vector<ParamInfo>& t, const std::string& side, SideSpec SceneSpec::*member,
             const char* default_type) {
  const std::string tangential = (side == "left" || side == "right") ? "vy" : "vx";
  t.push_back(Entry("boundary." + side + ".type", ParamType::Choice, "-")
                  .choices(names(kSideTypeNames))
                  .byDefault(std::string("\"") + default_type + "\"")
                  .doc("periodic (wraps to the opposite side) or a no-slip wall")
                  .fixed()
                  .field([member](auto& s) -> auto& { return (s.*member).type; }));
  t.push_back(Entry("boundary." + side + ".velocity", ParamType::Vec2, "m/s")
                  .byDefault("[0.0, 0.0]")
                  .doc("wall velocity [vx, vy]; walls only, tangential only (" + tangential + ")")
                  .field([member](auto& s) -> auto& { return (s.*member).velocity; }));
}

// The entries of one [fluid.<phase>] section.
void addPhase(std::vector<ParamInfo>& t, const std::string& phase, PhaseSpec SceneSpec::*member,
              const char* default_density, const std::string& what) {
  t.push_back(Entry("fluid." + phase + ".density", ParamType::Double, "kg/m^3")
                  .range(above(0))
                  .byDefault(default_density)
                  .doc("rest density rho0 of the " + what)
                  .fixed()
                  .field([member](auto& s) -> auto& { return (s.*member).density; }));
  t.push_back(Entry("fluid." + phase + ".viscosity", ParamType::Double, "Pa s")
                  .range(atLeast(0))
                  .byDefault("0.001")
                  .doc("dynamic viscosity mu of the " + what)
                  .live()
                  .field([member](auto& s) -> auto& { return (s.*member).viscosity; }));
}

// The table itself, section by section.
std::vector<ParamInfo> buildTable() {
  std::vector<ParamInfo> t;

  // [scene]
  t.push_back(Entry("scene.name", ParamType::String, "-")
                  .byDefault("\"scene\"")
                  .doc("name of the scene, written into output metadata")
                  .field([](auto& s) -> auto& { return s.name; }));

  // [domain]: the rectangle [0, length] x [0, height] and the particle spacing.
  t.push_back(Entry("domain.length", ParamType::Double, "m")
                  .range(above(0))
                  .required()
                  .doc("x extent of the domain [0, length]")
                  .fixed()
                  .field([](auto& s) -> auto& { return s.length; }));
  t.push_back(Entry("domain.height", ParamType::Double, "m")
                  .range(above(0))
                  .required()
                  .doc("y extent of the domain [0, height]; walls sit on its edges")
                  .fixed()
                  .field([](auto& s) -> auto& { return s.height; }));
  t.push_back(Entry("domain.dx", ParamType::Double, "m")
                  .range(above(0))
                  .required()
                  .doc("initial particle spacing; must divide length and height")
                  .fixed()
                  .field([](auto& s) -> auto& { return s.dx; }));
  t.push_back(Entry("domain.lattice_seed", ParamType::Int, "-")
                  .range(closed(0, 2147483647))
                  .byDefault("0")
                  .doc("replica seed: every fluid particle starts displaced from its lattice "
                       "point by up to 1e-6 dx in x and y, drawn from this seed, so that "
                       "replicas of a scene differ only far below the physics (rbcflow run "
                       "--replicas); 0 = the exact lattice")
                  .fixed()
                  .field([](auto& s) -> auto& { return s.lattice_seed; }));

  // [boundary.left|right|bottom|top]
  addSide(t, "left", &SceneSpec::left, "periodic");
  addSide(t, "right", &SceneSpec::right, "periodic");
  addSide(t, "bottom", &SceneSpec::bottom, "wall");
  addSide(t, "top", &SceneSpec::top, "wall");

  // [stenosis]: both walls narrow smoothly to a throat (the profile is in scene_spec.hpp).
  t.push_back(
      Entry("stenosis.throat", ParamType::Double, "m")
          .range(atLeast(0))
          .byDefault("0.0")
          .doc("throat diameter d of a cosine narrowing of both walls; 0 = straight channel")
          .fixed()
          .field([](auto& s) -> auto& { return s.stenosis_throat; }));
  t.push_back(Entry("stenosis.length", ParamType::Double, "m")
                  .range(atLeast(0))
                  .byDefault("0.0")
                  .doc("length of the narrowing along x, centred on stenosis.center")
                  .fixed()
                  .field([](auto& s) -> auto& { return s.stenosis_length; }));
  t.push_back(Entry("stenosis.center", ParamType::Double, "m")
                  .byDefault("0.0")
                  .doc("x of the throat")
                  .fixed()
                  .field([](auto& s) -> auto& { return s.stenosis_center; }));

  // [fluid.plasma], [fluid.cytoplasm]
  addPhase(t, "plasma", &SceneSpec::plasma, "1025.0", "plasma (outside the cells)");
  addPhase(t, "cytoplasm", &SceneSpec::cytoplasm, "1050.0", "cytoplasm (inside a cell)");
  addPhase(t, "membrane", &SceneSpec::membrane, "1098.0", "membrane nodes");

  // [drive]: a uniform body force, or the inlet pressure as a force in a band at the inlet.
  t.push_back(
      Entry("drive.mode", ParamType::Choice, "-")
          .choices(names(kDriveModeNames))
          .byDefault("\"uniform\"")
          .doc("uniform: body_force on the plasma; inlet_band: pressure_drop in a band at x = 0")
          .field([](auto& s) -> auto& { return s.drive_mode; }));
  t.push_back(Entry("drive.body_force", ParamType::Vec2, "m/s^2")
                  .byDefault("[0.0, 0.0]")
                  .doc("uniform mode: body force per unit mass [fx, fy] on the plasma")
                  .live()
                  .field([](auto& s) -> auto& { return s.body_force; }));
  t.push_back(Entry("drive.pressure_drop", ParamType::Double, "Pa")
                  .range(atLeast(0))
                  .byDefault("0.0")
                  .doc("inlet_band mode: inlet pressure (outlet 0), as f = pressure_drop / "
                       "(rho0 band_width) along +x")
                  .slider(0.0, 2000.0)  // 0 to 4x the paper's 512.5 Pa
                  .live()
                  .field([](auto& s) -> auto& { return s.pressure_drop; }));
  t.push_back(Entry("drive.band_width", ParamType::Double, "m")
                  .range(above(0))
                  .byDefault("1e-06")
                  .doc("inlet_band mode: width w of the forced band 0 <= x < w next to the inlet")
                  .field([](auto& s) -> auto& { return s.band_width; }));

  // [repulsion]: the Lennard-Jones repulsion of paper Eq. 8; 0 picks the model.md §2 value.
  t.push_back(Entry("repulsion.strength", ParamType::Double, "m^2/s^2")
                  .range(atLeast(0))
                  .byDefault("0.0")
                  .doc("strength D of the repulsion (paper Eq. 8); 0 = expected_speed^2")
                  .field([](auto& s) -> auto& { return s.repulsion_strength; }));
  t.push_back(Entry("repulsion.range", ParamType::Double, "m")
                  .range(atLeast(0))
                  .byDefault("0.0")
                  .doc("cut-off distance r0 of the repulsion; 0 = dx")
                  .fixed()  // the fluid lattice keeps 0.9 r0 clear of the membranes
                  .field([](auto& s) -> auto& { return s.repulsion_range; }));

  // [[cells]]: one block per red blood cell (model.md §3).
  t.push_back(Entry("cells[].center", ParamType::Vec2, "m")
                  .required("where the cell starts")
                  .doc("centre [x, y] of the cell's rest shape")
                  .fixed()
                  .element(
                      &SceneSpec::cells, [](auto& c) -> auto& { return c.center; }));
  t.push_back(Entry("cells[].orientation", ParamType::Double, "deg")
                  .byDefault("90.0")
                  .doc("angle of the long axis from +x, counter-clockwise; 90 = upright")
                  .fixed()
                  .element(
                      &SceneSpec::cells, [](auto& c) -> auto& { return c.orientation; }));
  t.push_back(Entry("cells[].radius", ParamType::Double, "m")
                  .range(above(0))
                  .byDefault("2.8e-06")
                  .doc("radius r_c of the initial circle of membrane nodes")
                  .slider(1.5e-6, 3.6e-6)  // the paper's r_c from 1.95 to 3.3 um, with margin
                  .fixed()
                  .element(
                      &SceneSpec::cells, [](auto& c) -> auto& { return c.radius; }));
  t.push_back(Entry("cells[].area_ratio", ParamType::Double, "-")
                  .range(openClosed(0.3, 1.0))
                  .byDefault("0.54")
                  .doc("s* = target area / initial circle area; 0.54 = healthy biconcave cell")
                  .slider(0.4, 1.0)
                  .fixed()
                  .element(
                      &SceneSpec::cells, [](auto& c) -> auto& { return c.area_ratio; }));
  t.push_back(Entry("cells[].bending_stiffness", ParamType::Double, "J/m")
                  .range(above(0))
                  .byDefault("5e-10")
                  .doc("bending constant K_b (paper Eq. 2)")
                  .slider(5e-13, 2.5e-8, true)  // 0.001 to 50 x the healthy 5e-10 (issue 5)
                  .live()
                  .element(
                      &SceneSpec::cells, [](auto& c) -> auto& { return c.k_b; }));
  t.push_back(Entry("cells[].stretching_stiffness", ParamType::Double, "J/m")
                  .range(above(0))
                  .byDefault("5e-08")
                  .doc("stretching constant K_l (paper Eq. 1)")
                  .live()
                  .element(
                      &SceneSpec::cells, [](auto& c) -> auto& { return c.k_l; }));
  t.push_back(Entry("cells[].area_stiffness", ParamType::Double, "J/m")
                  .range(above(0))
                  .byDefault("1e-05")
                  .doc("area penalty constant K_s (paper Eq. 3)")
                  .live()
                  .element(
                      &SceneSpec::cells, [](auto& c) -> auto& { return c.k_s; }));
  t.push_back(Entry("cells[].nodes", ParamType::Int, "-")
                  .range(closed(16, 1000))
                  .byDefault("88")
                  .doc("membrane nodes in the ring (paper: 88). The stiffnesses act per spring "
                       "and per node, so at n nodes the same continuum moduli need K_b n/88 and "
                       "K_l 88/n, as rbcflow bench --convergence does")
                  .fixed()
                  .element(
                      &SceneSpec::cells, [](auto& c) -> auto& { return c.nodes; }));

  // [sph]
  t.push_back(Entry("sph.h_factor", ParamType::Double, "-")
                  .range(closed(1.0, 2.0))
                  .byDefault("1.2")
                  .doc("smoothing length h = h_factor * dx")
                  .fixed()
                  .field([](auto& s) -> auto& { return s.h_factor; }));
  t.push_back(Entry("sph.expected_speed", ParamType::Double, "m/s")
                  .range(above(0))
                  .required("needed to set the sound speed")
                  .doc("largest speed the flow is expected to reach; sets the sound speed")
                  .field([](auto& s) -> auto& { return s.expected_speed; }));
  t.push_back(Entry("sph.sound_speed_factor", ParamType::Double, "-")
                  .range(atLeast(1))
                  .byDefault("10.0")
                  .doc("c0 = sound_speed_factor * sqrt(max(U^2, nu U / L, |f| L, "
                       "pressure_drop / rho0)), U = expected_speed (Morris et al. 1997, "
                       "docs/model.md); the density variation is about 1 / sound_speed_factor^2")
                  .field([](auto& s) -> auto& { return s.sound_speed_factor; }));
  t.push_back(Entry("sph.density", ParamType::Choice, "-")
                  .choices(names(kDensityModeNames))
                  .byDefault("\"membrane_from_fluid\"")
                  .doc("how particle density is obtained: summation over neighbours for every "
                       "particle; membrane_from_fluid: so for the fluid, and membrane nodes take "
                       "the kernel-weighted mean pressure of the plasma and cytoplasm around them, "
                       "as walls do, and its Tait density (docs/model.md)")
                  .field([](auto& s) -> auto& { return s.density_mode; }));
  t.push_back(Entry("sph.viscous_correction", ParamType::Bool, "-")
                  .byDefault("true")
                  .doc("normalise the Morris viscous sum by its discrete second moment")
                  .field([](auto& s) -> auto& { return s.viscous_correction; }));
  t.push_back(Entry("sph.particle_shifting", ParamType::Double, "-")
                  .range(closed(0.0, 10.0))
                  .byDefault("4.0")
                  .doc("particle shifting coefficient A where a stenosis narrows the channel: "
                       "dr = -A h U dt grad C, U = expected_speed (Sun et al. 2017: A = 4); 0 = off")
                  .field([](auto& s) -> auto& { return s.particle_shifting; }));
  t.push_back(Entry("sph.transport_velocity", ParamType::Double, "-")
                  .range(closed(0.0, 1.0))
                  .byDefault("0.0")
                  .doc("transport-velocity formulation (Adami et al. 2013) for plasma and "
                       "cytoplasm: background pressure p_b as a fraction of rho0 c0^2, which "
                       "keeps the particles ordered without entering the momentum; 0 = off "
                       "(docs/model.md)")
                  .field([](auto& s) -> auto& { return s.transport_velocity; }));
  t.push_back(Entry("sph.neighbor_skin", ParamType::Double, "-")
                  .range(closed(0.0, 2.0))
                  .byDefault("0.3")
                  .doc("Verlet skin of the neighbour list, as a fraction of dx")
                  .field([](auto& s) -> auto& { return s.neighbor_skin; }));

  // [time]
  t.push_back(Entry("time.end", ParamType::Double, "s")
                  .range(above(0))
                  .required()
                  .doc("simulated end time")
                  .field([](auto& s) -> auto& { return s.end_time; }));
  t.push_back(Entry("time.dt", ParamType::Double, "s")
                  .range(atLeast(0))
                  .byDefault("0.0")
                  .doc("fixed time step; 0 = adaptive from the stability limits")
                  .field([](auto& s) -> auto& { return s.dt; }));
  t.push_back(Entry("time.cfl", ParamType::Double, "-")
                  .range({0.0, 1.0, false, true})
                  .byDefault("1.0")
                  .doc("multiplier on every stability limit of the time step")
                  .field([](auto& s) -> auto& { return s.cfl; }));
  t.push_back(Entry("time.membrane_substeps", ParamType::Int, "-")
                  .range(closed(0, 64))
                  .byDefault("1")
                  .doc("sub-steps of the membrane ring forces within one step (multiple time "
                       "stepping); the step may then be this many membrane limits long. 0 = as "
                       "many as the acoustic, viscous and body-force limits (or time.dt) need")
                  .live()
                  .field([](auto& s) -> auto& { return s.membrane_substeps; }));

  // [output]
  t.push_back(Entry("output.interval", ParamType::Double, "s")
                  .range(atLeast(0))
                  .byDefault("0.0")
                  .doc("simulated time between diagnostics rows; 0 = at the end only")
                  .field([](auto& s) -> auto& { return s.output_interval; }));
  t.push_back(Entry("output.frame_every", ParamType::Int, "rows")
                  .range(atLeast(1))
                  .byDefault("1")
                  .doc("a frame (.vtp, fields.h5, PNG) every k-th diagnostics row")
                  .field([](auto& s) -> auto& { return s.frame_every; }));
  t.push_back(Entry("output.vtk", ParamType::Bool, "-")
                  .byDefault("true")
                  .doc("write frames as a .vtp series with a series.pvd index for ParaView")
                  .field([](auto& s) -> auto& { return s.vtk; }));
  t.push_back(Entry("output.fields", ParamType::String, "-")
                  .byDefault("\"velocity,pressure,density\"")
                  .doc("particle fields in frames besides kind and cell, comma-separated: "
                       "velocity, speed, pressure, density, density_deviation")
                  .field([](auto& s) -> auto& { return s.fields; }));
  t.push_back(Entry("output.h5_fields", ParamType::Bool, "-")
                  .byDefault("false")
                  .doc("also write each frame's particle fields to fields.h5")
                  .field([](auto& s) -> auto& { return s.h5_fields; }));
  t.push_back(Entry("output.checkpoint_interval", ParamType::Int, "steps")
                  .range(atLeast(0))
                  .byDefault("0")
                  .doc("steps between checkpoints (checkpoint.h5); 0 = only at the end, on "
                       "Ctrl-C and on failure")
                  .field([](auto& s) -> auto& { return s.checkpoint_interval; }));
  t.push_back(Entry("output.plots", ParamType::Bool, "-")
                  .byDefault("true")
                  .doc("plot the per-cell diagnostics into plots/ at the end (scenes with cells)")
                  .field([](auto& s) -> auto& { return s.plots; }));

  // [render]
  t.push_back(Entry("render.frames", ParamType::Bool, "-")
                  .byDefault("false")
                  .doc("render every frame to frames/frame_NNNNNN.png (rbcflow run --frames)")
                  .field([](auto& s) -> auto& { return s.render_frames; }));
  t.push_back(Entry("render.movie", ParamType::Bool, "-")
                  .byDefault("false")
                  .doc("encode the frames into movie.mp4 at the end (rbcflow run --movie)")
                  .field([](auto& s) -> auto& { return s.render_movie; }));
  t.push_back(Entry("render.width", ParamType::Int, "pixels")
                  .range(closed(64, 8192))
                  .byDefault("1280")
                  .doc("frame width")
                  .field([](auto& s) -> auto& { return s.render_width; }));
  t.push_back(Entry("render.height", ParamType::Int, "pixels")
                  .range(closed(0, 8192))
                  .byDefault("0")
                  .doc("frame height; 0 = from the domain's aspect ratio")
                  .field([](auto& s) -> auto& { return s.render_height; }));
  t.push_back(Entry("render.color_by", ParamType::String, "-")
                  .byDefault("\"\"")
                  .doc("particle field to colour the fluid by (pressure, speed, velocity by its norm, "
                       "...); empty = phase colours")
                  .field([](auto& s) -> auto& { return s.render_color_by; }));
  t.push_back(Entry("render.fps", ParamType::Int, "1/s")
                  .range(closed(1, 120))
                  .byDefault("10")
                  .doc("frames per second of the movie")
                  .field([](auto& s) -> auto& { return s.render_fps; }));

  // [health]
  t.push_back(Entry("health.max_density_deviation", ParamType::Double, "-")
                  .range({0.0, 1.0, false, false})
                  .byDefault("0.05")
                  .doc("stop when any particle's |rho/rho0 - 1| exceeds this")
                  .field([](auto& s) -> auto& { return s.max_density_deviation; }));
  t.push_back(Entry("health.check_interval", ParamType::Int, "steps")
                  .range(atLeast(1))
                  .byDefault("10")
                  .doc("steps between health checks")
                  .field([](auto& s) -> auto& { return s.check_interval; }));
  return t;
}

// Every section path of the table, parents before children, in order of first use.
std::vector<std::string> buildSections() {
  std::vector<std::string> out;
  for (const ParamInfo& p : sceneParams()) {
    const std::string section = p.array().empty() ? p.section() : p.array();
    for (std::size_t dot = 0; dot != std::string::npos;) {
      dot = section.find('.', dot + 1);
      std::string prefix = section.substr(0, dot);
      if (std::find(out.begin(), out.end(), prefix) == out.end()) out.push_back(std::move(prefix));
    }
  }
  return out;
}

// Optimal string alignment distance: edits, deletions, insertions and swaps of neighbours.
int editDistance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

// Parent and last component of a dotted path ("" and the path itself at the top level).
std::pair<std::string_view, std::string_view> splitPath(std::string_view path) {
  const std::size_t dot = path.rfind('.');
  if (dot == std::string_view::npos) return {{}, path};
  return {path.substr(0, dot), path.substr(dot + 1)};
}

// Number text with ".0" appended when it would otherwise read as a TOML integer.
std::string tomlFloat(double v) {
  std::string s = formatNumber(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // 'n' covers inf and nan
  return s;
}

// A TOML basic string: quotes, backslashes and control characters escaped.
std::string tomlString(const std::string& v) {
  std::string out = "\"";
  for (const char c : v) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// suggestScenePath for a path without element indices.
std::string suggestGeneric(std::string_view path) {
  std::vector<std::string> known;
  for (const ParamInfo& p : sceneParams()) known.push_back(p.key);
  for (const std::string& s : sceneSections()) known.push_back(s);
  const auto [parent, leaf] = splitPath(path);

  // A misspelt name in the right section.
  std::string best;
  int best_distance = 3;
  for (const std::string& k : known) {
    const auto [kparent, kleaf] = splitPath(k);
    if (kparent != parent) continue;
    const int d = editDistance(leaf, kleaf);
    if (d < best_distance) best = k, best_distance = d;
  }
  if (!best.empty()) return best;

  // The right name in the wrong section.
  for (const std::string& k : known)
    if (splitPath(k).second == leaf) return k;

  // A slip anywhere in the path.
  for (const std::string& k : known) {
    const int d = editDistance(path, k);
    if (d < best_distance) best = k, best_distance = d;
  }
  return best;
}

}  // namespace

// Interval membership with the inclusive/exclusive flags.
bool ParamRange::contains(double v) const {
  if (min && (min_inclusive ? v < *min : v <= *min)) return false;
  if (max && (max_inclusive ? v > *max : v >= *max)) return false;
  return true;
}

// Half-bounded ranges as comparisons, bounded ones in interval notation.
std::string ParamRange::text() const {
  if (min && max)
    return std::string(min_inclusive ? "[" : "(") + formatNumber(*min) + ", " + formatNumber(*max) +
           (max_inclusive ? "]" : ")");
  if (min) return std::string(min_inclusive ? ">= " : "> ") + formatNumber(*min);
  if (max) return std::string(max_inclusive ? "<= " : "< ") + formatNumber(*max);
  return {};
}

std::string ParamInfo::section() const {
  return std::string(splitPath(key).first);
}
std::string ParamInfo::name() const {
  return std::string(splitPath(key).second);
}

// Only top-level sections are arrays: "cells[]".
std::string ParamInfo::array() const {
  const std::string s = section();
  const bool is_array = s.size() > 2 && s.compare(s.size() - 2, 2, "[]") == 0;
  return is_array ? s.substr(0, s.size() - 2) : std::string();
}

std::string ParamInfo::elementKey(std::size_t element) const {
  const std::string a = array();
  return a.empty() ? key : a + "[" + std::to_string(element) + "]." + name();
}

// Built once on first use and never modified.
const std::vector<SceneArray>& sceneArrays() {
  static const std::vector<SceneArray> arrays{
      {"cells", [](const SceneSpec& s) { return s.cells.size(); },
       [](SceneSpec& s, std::size_t n) { s.cells.resize(n); }}};
  return arrays;
}

const SceneArray* findSceneArray(std::string_view name) {
  for (const SceneArray& a : sceneArrays())
    if (a.name == name) return &a;
  return nullptr;
}

std::size_t paramElements(const ParamInfo& p, const SceneSpec& s) {
  const std::string a = p.array();
  if (a.empty()) return 1;
  const SceneArray* array = findSceneArray(a);
  return array ? array->size(s) : 0;
}

// "name[digits]rest" -> "name[]rest" and the number; anything else unchanged.
ElementPath splitElementPath(std::string_view path) {
  const std::size_t open = path.find('[');
  const std::size_t close = path.find(']', open);
  if (open == std::string_view::npos || close == std::string_view::npos || close == open + 1)
    return {std::string(path), std::nullopt};
  std::size_t index = 0;
  const char* first = path.data() + open + 1;
  const char* last = path.data() + close;
  const auto [end, ec] = std::from_chars(first, last, index);
  if (ec != std::errc() || end != last) return {std::string(path), std::nullopt};
  return {std::string(path.substr(0, open + 1)) + std::string(path.substr(close)), index};
}

// Built once on first use and never modified.
const std::vector<ParamInfo>& sceneParams() {
  static const std::vector<ParamInfo> table = buildTable();
  return table;
}

const std::vector<std::string>& sceneSections() {
  static const std::vector<std::string> sections = buildSections();
  return sections;
}

const char* editPolicyName(EditPolicy e) {
  switch (e) {
    case EditPolicy::Live:
      return "live";
    case EditPolicy::Rebuild:
      return "rebuild";
    case EditPolicy::Fixed:
      return "fixed";
  }
  return "?";
}

EditPolicy SceneDiff::strictest() const {
  EditPolicy e = EditPolicy::Live;
  for (const SceneChange& c : changes) e = std::max(e, c.edit);
  return e;
}

const SceneChange* SceneDiff::firstAtLeast(EditPolicy e) const {
  for (const SceneChange& c : changes)
    if (c.edit >= e) return &c;
  return nullptr;
}

std::string SceneDiff::keys() const {
  std::string out;
  for (const SceneChange& c : changes) out += (out.empty() ? "" : ", ") + c.key;
  return out;
}

// Element by element; an array whose length differs is one Fixed change (cells are particles).
SceneDiff sceneDiff(const SceneSpec& a, const SceneSpec& b) {
  SceneDiff d;
  std::set<std::string> resized;
  for (const ParamInfo& p : sceneParams()) {
    const std::size_t na = paramElements(p, a), nb = paramElements(p, b);
    if (na != nb) {
      if (resized.insert(p.array()).second)
        d.changes.push_back({p.array(), EditPolicy::Fixed, std::to_string(na) + " elements",
                             std::to_string(nb) + " elements"});
      continue;
    }
    for (std::size_t e = 0; e < na; ++e) {
      const ParamValue va = p.get(a, e), vb = p.get(b, e);
      if (va != vb) d.changes.push_back({p.elementKey(e), p.edit, formatTomlValue(va), formatTomlValue(vb)});
    }
  }
  return d;
}

const ParamInfo* findSceneParam(std::string_view key) {
  for (const ParamInfo& p : sceneParams())
    if (p.key == key) return &p;
  return nullptr;
}

bool isSceneSection(std::string_view path) {
  const auto& s = sceneSections();
  return std::find(s.begin(), s.end(), path) != s.end();
}

// Three passes, from the most to the least likely slip, on the path without its element index,
// which is put back into the suggestion.
std::string suggestScenePath(std::string_view path) {
  const ElementPath element = splitElementPath(path);
  std::string best = suggestGeneric(element.key);
  const std::size_t open = best.find("[]");
  if (element.index && open != std::string::npos)
    best.insert(open + 1, std::to_string(*element.index));
  return best;
}

// The unit is left out where there is none.
std::string expectedText(const ParamInfo& p) {
  const std::string unit = p.unit == "-" ? "" : " (" + p.unit + ")";
  switch (p.type) {
    case ParamType::Double:
      return "a number" + unit;
    case ParamType::Int:
      return "an integer" + unit;
    case ParamType::Bool:
      return "true or false";
    case ParamType::String:
      return "a string";
    case ParamType::Choice: {
      std::string out = "one of ";
      for (std::size_t i = 0; i < p.choices.size(); ++i)
        out += (i ? ", \"" : "\"") + p.choices[i] + "\"";
      return out;
    }
    case ParamType::Vec2:
      return "an array of two numbers" + unit;
  }
  return {};
}

// Finite numbers inside the range; Ints also inside int; Choices from the list.
std::optional<std::string> checkParamValue(const ParamInfo& p, const ParamValue& v) {
  const std::string unit = p.unit == "-" ? "" : " " + p.unit;
  const std::string in_unit = p.unit == "-" ? "" : " (" + p.unit + ")";
  const auto outOfRange = [&](const std::string& got) -> std::optional<std::string> {
    return "out of range: got " + got + unit + ", allowed " + p.range.text() + unit;
  };
  switch (p.type) {
    case ParamType::Double: {
      const double x = std::get<double>(v);
      if (!std::isfinite(x))
        return "expected a finite number" + in_unit + ", got " + formatNumber(x);
      if (!p.range.contains(x)) return outOfRange(formatNumber(x));
      return std::nullopt;
    }
    case ParamType::Int: {
      const std::int64_t x = std::get<std::int64_t>(v);
      if (!p.range.contains(static_cast<double>(x))) return outOfRange(std::to_string(x));
      if (x < INT_MIN || x > INT_MAX)
        return "out of range: got " + std::to_string(x) + ", which does not fit a 32-bit integer";
      return std::nullopt;
    }
    case ParamType::Choice: {
      const std::string& x = std::get<std::string>(v);
      if (std::find(p.choices.begin(), p.choices.end(), x) != p.choices.end()) return std::nullopt;
      std::string allowed;
      for (std::size_t i = 0; i < p.choices.size(); ++i)
        allowed += (i ? ", \"" : "\"") + p.choices[i] + "\"";
      return "unknown value \"" + x + "\"; allowed: " + allowed;
    }
    case ParamType::Vec2: {
      const Vec2& x = std::get<Vec2>(v);
      if (!std::isfinite(x.x()) || !std::isfinite(x.y()))
        return "expected finite numbers" + in_unit + ", got [" + formatNumber(x.x()) + ", " +
               formatNumber(x.y()) + "]";
      return std::nullopt;
    }
    case ParamType::Bool:
    case ParamType::String:
      return std::nullopt;
  }
  return std::nullopt;
}

// std::to_chars without a precision is the shortest text that reads back to the same double.
std::string formatNumber(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// One case per alternative of ParamValue.
std::string formatTomlValue(const ParamValue& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, double>) return tomlFloat(x);
        if constexpr (std::is_same_v<T, std::int64_t>) return std::to_string(x);
        if constexpr (std::is_same_v<T, bool>) return x ? "true" : "false";
        if constexpr (std::is_same_v<T, std::string>) return tomlString(x);
        if constexpr (std::is_same_v<T, Vec2>) {
          std::string out = "[";  // appended piece by piece: GCC 12 misreports "[" + string
          out += tomlFloat(x.x());
          out += ", ";
          out += tomlFloat(x.y());
          return out + "]";
        }
      },
      v);
}

bool paramApplies(const ParamInfo& p, const SceneSpec& s) {
  const std::pair<const char*, const SideSpec*> sides[] = {{"boundary.left.velocity", &s.left},
                                                           {"boundary.right.velocity", &s.right},
                                                           {"boundary.bottom.velocity", &s.bottom},
                                                           {"boundary.top.velocity", &s.top}};
  for (const auto& [key, side] : sides)
    if (p.key == key) return side->type == SideType::Wall;
  if (p.key == "drive.body_force") return s.drive_mode == DriveMode::Uniform;
  if (p.key == "drive.pressure_drop" || p.key == "drive.band_width")
    return s.drive_mode == DriveMode::InletBand;
  if (p.key == "stenosis.length" || p.key == "stenosis.center") return s.stenosis_throat > 0;
  return true;
}

}  // namespace rbcflow
