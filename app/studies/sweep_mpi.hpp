// The messages of a sweep between MPI ranks (Open MPI): rank 0 hands out jobs by index (every
// rank builds the same plan from the same files) and collects their results; the other ranks
// say hello, report progress and return each job's record. Only the thread that called MPI_Init
// (the main thread of each rank) calls MPI (MPI_THREAD_FUNNELED). In a build without MPI, or
// outside mpirun, fromEnvironment() returns null and the sweep runs in one process.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rbcflow::app {

struct WorkerMessage {
  enum Kind { Hello, Progress, Result } kind;
  int rank = 0;
  int job = -1;
  double fraction = 0;
  std::string host;
  nlohmann::json result;
};

struct SweepTask {
  int job;
  bool fresh;
  std::uint64_t fingerprint;  // sceneFingerprint of the job's resolved scene, as rank 0 planned it
};

class SweepTransport {
 public:
  // MPI_Init when started by mpirun (or srun) in an MPI build, else null. Throws
  // std::runtime_error under a launcher with more than one rank in a build without MPI.
  static std::unique_ptr<SweepTransport> fromEnvironment();
  virtual ~SweepTransport() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;

  // Rank 0.
  virtual std::optional<WorkerMessage> poll() = 0;  // a message if one is waiting
  virtual void assign(int rank, int job, bool fresh, std::uint64_t fingerprint) = 0;
  virtual void interrupt(int rank) = 0;                  // stop its run as on Ctrl-C
  virtual void stopAll(const std::vector<int>& ranks) = 0;  // no more work: they return

  // The other ranks.
  virtual void hello(const std::string& host) = 0;
  // The next job, waiting for it; empty when told to stop or when `stop` is set.
  virtual std::optional<SweepTask> nextTask(const std::atomic<bool>& stop) = 0;
  virtual void progress(int job, double fraction) = 0;
  virtual bool interruptRequested() = 0;  // rank 0 asked this rank to stop its run
  virtual void result(int job, const nlohmann::json& record) = 0;

  // Every rank: the exit code this process ends with if MPI_Finalize does not return (see the
  // transport's destructor).
  void setExitCode(int code) { exit_code_ = code; }

 protected:
  int exit_code_ = 0;
};

}  // namespace rbcflow::app
