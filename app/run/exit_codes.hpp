// The process exit codes of every rbcflow command (docs/cli.md, "Exit codes").
#pragma once

namespace rbcflow::app {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;        // I/O or other runtime error
constexpr int kExitBadInput = 2;       // the scene or the command line is wrong
constexpr int kExitNumerical = 3;      // the run diverged (health watchdog)
constexpr int kExitInterrupted = 130;  // Ctrl-C: stopped cleanly, files closed

}  // namespace rbcflow::app
