// SimWorker: the interactive mode's worker thread (ARCHITECTURE.md, "Interactive worker"). It
// owns a Simulation outright; other threads send it commands through a queue and read what it
// publishes from a mailbox, so nobody else ever touches solver memory.
//
// Commands are applied by the worker in the order they were posted, only between two steps. Each
// returns a future CommandResult that is fulfilled after the command's effect has been published,
// so `result.sequence` names a Published that shows it. A scene edit (set) is validated exactly
// as a scene file is: the value through the parameter table, then the whole edited scene through
// checkScene(); a refused edit changes nothing and carries the errors.
// An accepted edit goes by the table's edit policy of the keys it changes (sceneDiff): live keys
// apply in place; a rebuild key builds a new Simulation from the edited scene with the current
// state restored into it, and time goes on; a fixed key rebuilds from t = 0.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "solver/io/snapshot.hpp"
#include "solver/scene/scene_error.hpp"
#include "solver/scene/scene_params.hpp"
#include "solver/step/simulation.hpp"

namespace rbcflow::app {

// Running steps flat out; paused (the initial state); failed: paused after a failed health check,
// with the Failure and the Simulation's last good state kept, until a reset or an edit rebuilds.
enum class WorkerState { Paused, Running, Failed };
const char* workerStateName(WorkerState s);

// What one command did, once the worker has applied or refused it.
struct CommandResult {
  bool ok = true;
  std::vector<SceneError> errors;  // why it was refused (key paths named); empty when ok
  bool rebuilt = false;            // the Simulation was rebuilt from the scene; t restarted at 0
  bool continued = false;          // rebuilt with the current state restored; t went on
  std::uint64_t sequence = 0;      // the first Published that shows the command's effect
};

// One mailbox value: a whole step's snapshot and the worker's status at that instant.
struct Published {
  std::uint64_t sequence = 0;  // 1, 2, 3, ... in publishing order
  std::uint64_t build = 0;  // runs so far: 1 at start, +1 whenever simulated time restarts at 0
  WorkerState state = WorkerState::Paused;
  FrameSnapshot frame;  // a whole step: particles, rings, walls, diagnostics; when failed, the
                        // state that failed the check (the last good one stays in the Simulation)
  std::shared_ptr<const SceneSpec> scene;   // the scene in effect (shared until the next edit)
  std::vector<MembraneParams> cell_params;  // the stiffnesses the Simulation's cells step with
  double dt = 0;                            // the time step the next step takes [s]
  DtLimit dt_limit = DtLimit::Fixed;        // the limit that sets it (dtLimitName())
  double steps_per_second = 0;              // wall-clock stepping rate since the previous publish
  double publish_share = 0;        // time publishing / (stepping + publishing), since construction
  std::optional<Failure> failure;  // set in the Failed state
  std::string event;  // the last thing that happened besides stepping, for a status line
};

struct SimWorkerOptions {
  // While running, publish when this much wall time has passed since the last publish, and
  // never sooner than the last publish's cost divided by max_publish_share, so that publishing
  // stays below that share of the worker's time however large the scene. A publish_interval of
  // 0 publishes after every step (tests, benchmarks). Commands, pauses and failures always
  // publish at once.
  double publish_interval = 1.0 / 60.0;  // [s]
  double max_publish_share = 0.02;       // [-]
  // OpenMP threads the worker steps with; 0: the OpenMP default.
  int threads = 0;
};

class SimWorker {
 public:
  // Builds the Simulation (on the calling thread, so its exceptions reach the caller), publishes
  // sequence 1 and starts the worker, paused. `spec` must have passed checkScene().
  explicit SimWorker(SceneSpec spec, SimWorkerOptions options = {});
  // Stops the thread between two steps, also while running; unapplied commands are refused.
  ~SimWorker();
  SimWorker(const SimWorker&) = delete;
  SimWorker& operator=(const SimWorker&) = delete;

  // Commands, from any thread. step() takes one step and leaves the worker paused; run() and
  // step() are refused in the Failed state; reset() rebuilds from the current scene (t = 0) and
  // keeps running or paused, a failed worker becoming paused.
  std::future<CommandResult> run();
  std::future<CommandResult> pause();
  std::future<CommandResult> step();
  std::future<CommandResult> reset();
  // A scene edit: "key.path=value" as rbcflow run --set reads it ("cells[1].bending_stiffness=
  // 1e-9"), or a key path and a typed value of the key's type. An element index must name an
  // existing element. While failed, every accepted edit rebuilds.
  std::future<CommandResult> set(const std::string& assignment);
  std::future<CommandResult> set(const std::string& key, const ParamValue& value);
  // Several assignments as one edit: checked and applied together (one rebuild at most), so a
  // move of two cells is judged on the final positions, not on a half-moved scene.
  std::future<CommandResult> set(std::vector<std::string> assignments);

  // The latest value of the mailbox (never null). Holds a lock only for a pointer copy.
  std::shared_ptr<const Published> latest() const;
  // The first value for which `pred` holds, waiting at most `timeout` for new ones; the latest
  // value when the time is up (check it again). `pred` runs under the mailbox lock: keep it to
  // a few comparisons, the worker waits for it to publish.
  std::shared_ptr<const Published> waitUntil(const std::function<bool(const Published&)>& pred,
                                             std::chrono::milliseconds timeout) const;
  // waitUntil(sequence >= seq).
  std::shared_ptr<const Published> waitFor(std::uint64_t seq,
                                           std::chrono::milliseconds timeout) const;

 private:
  enum class CommandKind { Run, Pause, Step, Reset, SetText, SetValue };
  struct Command {
    explicit Command(CommandKind k) : kind(k) {}
    CommandKind kind;
    std::vector<std::string> assignments;  // SetText: "key=value", one or more
    std::string key;                       // SetValue: the key path
    ParamValue value;
    std::promise<CommandResult> done;
  };

  std::future<CommandResult> post(Command c);
  void loop();
  CommandResult apply(Command& c);
  void advance();
  CommandResult edit(const Command& c);
  void rebuild(SceneSpec spec, const std::string& why);
  void publish();

  SimWorkerOptions options_;

  // Worker-thread state: touched only by the worker once it runs.
  std::shared_ptr<const SceneSpec> spec_;
  std::unique_ptr<Simulation> sim_;
  std::uint64_t fingerprint_ = 0;
  std::uint64_t build_ = 0;
  WorkerState state_ = WorkerState::Paused;
  std::string event_;
  double step_seconds_ = 0, publish_seconds_ = 0;  // totals [s]
  std::uint64_t steps_since_publish_ = 0;
  std::chrono::steady_clock::time_point last_publish_;
  double last_publish_cost_ = 0;  // [s]

  // The command queue.
  std::mutex queue_m_;
  std::condition_variable queue_cv_;
  std::deque<Command> queue_;
  bool stop_ = false;

  // The mailbox.
  mutable std::mutex mail_m_;
  mutable std::condition_variable mail_cv_;
  std::shared_ptr<const Published> mail_;
  std::uint64_t sequence_ = 0;

  std::thread thread_;
};

}  // namespace rbcflow::app
