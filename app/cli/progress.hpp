// Progress reporting: a live line on a terminal, plain lines otherwise.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>

namespace rbcflow::app {

class Progress {
 public:
  // A run from (t0, step0), e.g. a restart, to t_end: rates and ETA count from there.
  Progress(double t_end, double t0, std::uint64_t step0, std::FILE* out = stderr);
  // Called after every step; prints at most a few times per second (every 10 % when not a tty).
  void update(double t, std::uint64_t step);
  // Ends the live line.
  void finish(double t, std::uint64_t step);

 private:
  void print(double t, std::uint64_t step, bool final);
  double t_end_, t0_;
  std::uint64_t step0_;
  std::FILE* out_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
  std::uint64_t last_step_ = 0;
  int next_decile_ = 1;
};

}  // namespace rbcflow::app
