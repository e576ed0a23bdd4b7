#include "app/cli/progress.hpp"

#include <unistd.h>

namespace rbcflow::app {

Progress::Progress(double t_end, double t0, std::uint64_t step0, std::FILE* out)
    : t_end_(t_end), t0_(t0), step0_(step0), out_(out), tty_(isatty(fileno(out)) != 0) {
  while (next_decile_ < 10 && t0 >= next_decile_ * 0.1 * t_end_) ++next_decile_;
  start_ = last_ = std::chrono::steady_clock::now();
}

void Progress::update(double t, std::uint64_t step) {
  if ((step & 63) != 0) return;  // cheap gate: look at the clock every 64 steps
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_ < std::chrono::milliseconds(250)) return;
    print(t, step, false);
    last_ = now;
  } else if (t >= next_decile_ * 0.1 * t_end_) {
    while (t >= next_decile_ * 0.1 * t_end_) ++next_decile_;
    print(t, step, false);
  }
}

void Progress::finish(double t, std::uint64_t step) {
  // A plain-line log may already end with this very step.
  if (tty_ || step != last_step_) print(t, step, true);
}

void Progress::print(double t, std::uint64_t step, bool final) {
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = wall > 0 ? double(step - step0_) / wall : 0;
  const double eta = t > t0_ ? wall * (t_end_ - t) / (t - t0_) : 0;
  last_step_ = step;
  std::fprintf(out_, "%st = %.6g / %.6g s  (%.1f %%)  step %llu  %.0f steps/s  ETA %.0f s%s",
               tty_ ? "\r\033[K" : "", t, t_end_, 100.0 * t / t_end_,
               static_cast<unsigned long long>(step), rate, final ? 0.0 : eta,
               tty_ && !final ? "" : "\n");
  std::fflush(out_);
}

}  // namespace rbcflow::app
