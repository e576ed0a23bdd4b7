// SceneSpec: the typed, fully defaulted description of a scene.
// A scene file is parsed into a SceneSpec (scene_parse), checked (scene_check), and only then
// built into a Simulation. Every field here has exactly one entry in the parameter table
// (scene_params.cpp), which carries its key path, unit, range, default and documentation.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "solver/base/types.hpp"

namespace rbcflow {

// Where a key was written in the scene file, so a check can point at it.
struct SourcePos {
  int line = 0;
  int column = 0;
};

// One side of the rectangular domain: periodic, or a no-slip wall with its own velocity.
enum class SideType { Periodic, Wall };

struct SideSpec {
  SideType type = SideType::Wall;
  Vec2 velocity{0.0, 0.0};  // wall velocity [m/s]; only for walls
};

// Material of one fluid phase.
struct PhaseSpec {
  double density = 1025.0;   // rest density rho0 [kg/m^3]
  double viscosity = 1e-3;   // dynamic viscosity mu [Pa s]
};

// Nodes of every membrane ring (paper §2.1).
constexpr int kMembraneNodes = 88;

// One red blood cell (model.md §3): a ring of membrane nodes on its rest shape, cytoplasm inside.
struct CellSpec {
  Vec2 center{0.0, 0.0};         // centre of the rest shape [m]
  double orientation = 90.0;     // angle of the long axis from +x [deg]; 90 = upright
  double radius = 2.8e-6;        // initial circle radius r_c [m]
  double area_ratio = 0.54;      // s* = target area / circle area [-]
  double k_l = 5e-8;             // stretching constant K_l (paper Eq. 1) [J/m]
  double k_b = 5e-10;            // bending constant K_b (paper Eq. 2) [J/m]
  double k_s = 1e-5;             // area penalty K_s (paper Eq. 3) [J/m]
  int nodes = kMembraneNodes;    // membrane nodes in the ring (paper: 88)
};

// How the plasma is driven (model.md §4).
enum class DriveMode { Uniform, InletBand };

// How the density of a particle is obtained (model.md §2): by summation for every particle, or
// by summation for the fluid and from the neighbouring fluid's pressure for membrane nodes.
enum class DensityMode { Summation, MembraneFromFluid };

struct SceneSpec {
  // [scene]
  std::string name = "scene";  // used in output metadata

  // [domain]: the rectangle [0, length] x [0, height]; walls sit exactly on its edges
  double length = 0.0;  // x extent [m]
  double height = 0.0;  // y extent [m]
  double dx = 0.0;      // initial particle spacing [m]
  int lattice_seed = 0; // seed of the 1e-6 dx jitter of the fluid lattice (replicas); 0 = none

  // [boundary.left|right|bottom|top]
  SideSpec left{SideType::Periodic, {0, 0}};
  SideSpec right{SideType::Periodic, {0, 0}};
  SideSpec bottom{SideType::Wall, {0, 0}};
  SideSpec top{SideType::Wall, {0, 0}};

  // [stenosis]: both walls narrow smoothly to a throat (model.md §4); none when throat = 0.
  // Wall half-gap: D/2 - (D - d)/4 (1 + cos(2 pi (x - center) / length)) for |x - center| < length/2.
  double stenosis_throat = 0.0;  // throat diameter d [m]; 0 = straight channel
  double stenosis_length = 0.0;  // length of the constriction along x [m]
  double stenosis_center = 0.0;  // x of the throat [m]

  // [fluid.plasma], [fluid.cytoplasm]
  PhaseSpec plasma{1025.0, 1e-3};
  PhaseSpec cytoplasm{1050.0, 1e-3};

  // [fluid.membrane]: membrane nodes are SPH particles too
  PhaseSpec membrane{1098.0, 1e-3};

  // [drive]
  DriveMode drive_mode = DriveMode::Uniform;
  Vec2 body_force{0.0, 0.0};   // uniform mode: body force per unit mass on the plasma [m/s^2]
  double pressure_drop = 0.0;  // inlet_band mode: inlet pressure, outlet 0 [Pa]
  double band_width = 1e-6;    // inlet_band mode: width of the band at x = 0 [m]

  // [repulsion]: Lennard-Jones repulsion of paper Eq. 8 (fluid-membrane, membrane-membrane of
  // different cells, membrane-wall)
  double repulsion_strength = 0.0;  // D [m^2/s^2]; 0 = expected_speed^2
  double repulsion_range = 0.0;     // r0 [m]; 0 = dx

  // [[cells]]
  std::vector<CellSpec> cells;

  // [sph]
  double h_factor = 1.2;            // smoothing length h = h_factor * dx [-]
  double expected_speed = 0.0;      // largest speed the flow is expected to reach [m/s]
  double sound_speed_factor = 10.0; // c0 = sound_speed_factor * expected_speed [-]
  DensityMode density_mode = DensityMode::MembraneFromFluid;
  bool viscous_correction = true;   // normalise the Morris sum by its discrete second moment
  double particle_shifting = 4.0;   // shifting coefficient A of docs/model.md; 0 = off [-]
  double transport_velocity = 0.0;  // background pressure p_b / (rho0 c0^2) of the transport velocity; 0 = off [-]
  double neighbor_skin = 0.3;       // Verlet skin as a fraction of dx [-]

  // [time]
  double end_time = 0.0;  // simulated end time [s]
  double dt = 0.0;        // fixed time step [s]; 0 = adaptive from the stability limits
  double cfl = 1.0;       // multiplier on every adaptive limit, <= 1 [-]
  int membrane_substeps = 1;  // ring-force sub-steps per step; 0 = as many as the fluid's step needs

  // [output]
  double output_interval = 0.0;  // simulated time between diagnostics rows [s]; 0 = end only
  int frame_every = 1;           // a frame (.vtp, fields.h5, PNG) every k-th diagnostics row
  bool vtk = true;               // write the .vtp/.pvd series
  std::string fields = "velocity,pressure,density";  // particle fields in frames, comma-separated
  bool h5_fields = false;        // also write the frames' particle fields to fields.h5
  int checkpoint_interval = 0;   // steps between checkpoints; 0 = only at the end, Ctrl-C, failure
  bool plots = true;             // plots of the per-cell diagnostics at the end (scenes with cells)

  // [render]
  bool render_frames = false;    // PNG frames of every frame (rbcflow run --frames)
  bool render_movie = false;     // encode the PNG frames into movie.mp4 (rbcflow run --movie)
  int render_width = 1280;       // frame width [pixels]
  int render_height = 0;         // frame height [pixels]; 0 = from the domain's aspect ratio
  std::string render_color_by;   // particle field to colour the fluid by; "" = phase colours
  int render_fps = 10;           // frames per second of the movie

  // [health]
  double max_density_deviation = 0.05;  // stop when any |rho/rho0 - 1| exceeds this [-]
  int check_interval = 10;               // steps between health checks [-]

  // Set by the parser: file the scene came from, and where each key path was written.
  std::string source_file;
  std::map<std::string, SourcePos> positions;
};

}  // namespace rbcflow
