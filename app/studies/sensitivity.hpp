// rbcflow bench --sensitivity [SCENE]: the reference scene, its replicas and one run per numerical
// knob (sound speed, smoothing length, spacing...) as one sweep plan, and the table of how far
// each moves each cell's DI and velocity (app/studies/sensitivity.cpp).
#pragma once

#include <string>
#include <vector>

namespace rbcflow::app {

struct SensitivityOptions {
  std::string scene;  // empty: assets/scenes/capillary_two_cells.toml
  std::string out;    // empty: out/sensitivity/<scene stem>
  std::vector<std::string> overrides;  // --set, in every run
  double dx = 0;   // > 0: the reference's spacing (atResolution); the dx knob is 3/4 of it [m]
  double end = 0;  // > 0: time.end of every run [s]
  int threads = 0;  // OpenMP threads per run; 0: all cores
  bool json = false;
};
int sensitivityCommand(const SensitivityOptions& o);

}  // namespace rbcflow::app
