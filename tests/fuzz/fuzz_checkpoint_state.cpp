// libFuzzer target behind the checkpoint's checksums: the fuzzer's bytes are edits to the state of
// a valid checkpoint (a two-cell capillary at coarse resolution), which is then written with
// correct checksums, read back and, when reading accepts it, restored and stepped as
// `rbcflow run --restart` would. fuzz_checkpoint mutates the file itself, whose checksums stop
// almost every mutation before HDF5 or the state checks see it; this target reaches the checks
// of the values themselves (finite, densities positive, positions inside the domain, t and step
// consistent) and the restored run. Each edit is 11 bytes: the field (x, v, a, v_eval, rho, p,
// kappa, x_at_build, t, step, vmax, last_dt), a particle index (two bytes, modulo the count) and
// a double. Failures must be a std::runtime_error or a failed step, never a crash.
#include <omp.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "solver/io/checkpoint.hpp"
#include "solver/scene/derived.hpp"
#include "solver/scene/scene_parse.hpp"
#include "solver/scene/scene_write.hpp"

namespace {

const char* kScene = R"(
[domain]
length = 2e-5
height = 9.6e-6
dx = 4e-7
[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[boundary.bottom]
type = "wall"
[boundary.top]
type = "wall"
[sph]
expected_speed = 0.05
sound_speed_factor = 40
[time]
end = 1e-4
[drive]
mode = "inlet_band"
pressure_drop = 200
[[cells]]
center = [5e-6, 4.8e-6]
nodes = 44
[[cells]]
center = [13e-6, 4.8e-6]
nodes = 44
)";

struct Base {
  rbcflow::SceneSpec spec;
  rbcflow::Checkpoint checkpoint;
  rbcflow::Simulation fresh;  // built from the scene, as a restart builds it (copied per input)
};

const Base& base() {
  static const Base b = [] {
    omp_set_num_threads(1);  // one input at a time: idle OpenMP threads would only spin
    const rbcflow::ParseResult r = rbcflow::parseSceneString(kScene, "fuzz.toml");
    if (!r.spec) throw std::logic_error("the fuzz scene does not parse");
    rbcflow::Simulation sim(*r.spec);
    for (int k = 0; k < 3; ++k) sim.step();
    return Base{*r.spec, rbcflow::makeCheckpoint(sim, rbcflow::writeSceneToml(*r.spec), "periodic"),
                rbcflow::Simulation(*r.spec)};
  }();
  return b;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/rbcflow_fuzz_state_" + std::to_string(getpid()) + ".h5";
  rbcflow::Checkpoint c = base().checkpoint;
  rbcflow::DynamicState& s = c.state;
  const std::size_t n = s.x.size();
  for (std::size_t at = 0; at + 11 <= size && at < 11 * 64; at += 11) {
    const std::uint8_t field = data[at] % 12;
    const std::size_t i = (std::size_t(data[at + 1]) | std::size_t(data[at + 2]) << 8) % n;
    double value;
    std::memcpy(&value, data + at + 3, sizeof value);
    const int axis = data[at + 1] & 1;
    switch (field) {
      case 0: s.x[i][axis] = value; break;
      case 1: s.v[i][axis] = value; break;
      case 2: s.a[i][axis] = value; break;
      case 3: s.v_eval[i][axis] = value; break;
      case 4: s.rho[i] = value; break;
      case 5: s.p[i] = value; break;
      case 6: s.kappa[i] = value; break;
      case 7: s.x_at_build[i][axis] = value; break;
      case 8: s.t = value; break;
      case 9: std::memcpy(&s.step, &value, sizeof s.step); break;
      case 10: s.vmax = value; break;
      default: s.last_dt = value; break;
    }
  }
  try {
    rbcflow::writeCheckpoint(path, c);
    const rbcflow::Checkpoint read = rbcflow::readCheckpoint(path);
    rbcflow::Simulation sim = base().fresh;
    rbcflow::restoreCheckpoint(sim, read, path);
    sim.step();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
