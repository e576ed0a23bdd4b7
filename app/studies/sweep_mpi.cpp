// SweepTransport over MPI (see sweep_mpi.hpp). Messages are short texts: a tag says what they
// are, the body carries the job index and, for a result, its JSON record.
#include "app/studies/sweep_mpi.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#ifdef RBCFLOW_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only: no C++ bindings to link
#include <mpi.h>
#endif

namespace rbcflow::app {

namespace {

// Launched by mpirun or srun: the launcher's environment names this process's rank.
int launcherSize() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS"})
    if (const char* s = std::getenv(v)) return std::atoi(s);
  return std::getenv("PMIX_RANK") || std::getenv("PMI_RANK") ? 2 : 0;
}

#ifdef RBCFLOW_HAVE_MPI

enum Tag : int { kHello = 1, kProgress, kResult, kJob, kStop, kInterrupt };

class MpiTransport final : public SweepTransport {
 public:
  MpiTransport() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    if (provided < MPI_THREAD_FUNNELED)
      throw std::runtime_error("this MPI library cannot be used with threads (MPI_THREAD_FUNNELED)");
    // A rank that died must not take the others with it through an error handler.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  // Open MPI 4.1 can wait for ever in MPI_Finalize after a rank was killed (PMIx's fence waits
  // on the dead process; open-mpi/ompi#9434 describes it): seen in 2 of 8 runs of the killed-
  // rank test under load, after the sweep had completed and written sweep.json. Every file is
  // closed by now, so a finalize that has not returned after kFinalizeSeconds ends the process
  // with the sweep's exit code (mpirun --enable-recovery then exits with the others' status).
  ~MpiTransport() override {
    constexpr int kFinalizeSeconds = 20;
    std::atomic<bool> done{false};
    std::thread watchdog([&] {
      for (int i = 0; i < kFinalizeSeconds * 10 && !done; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (done) return;
      std::fprintf(stderr, "rbcflow sweep: rank %d: MPI_Finalize did not return in %d s (a lost "
                   "rank); every file is closed, exiting\n", rank_, kFinalizeSeconds);
      std::fflush(stdout);
      std::fflush(stderr);
      std::_Exit(exit_code_);
    });
    MPI_Finalize();
    done = true;
    watchdog.join();
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  std::optional<WorkerMessage> poll() override {
    MPI_Status st;
    std::string body;
    if (!receive(MPI_ANY_SOURCE, st, body)) return std::nullopt;
    WorkerMessage m;
    m.rank = st.MPI_SOURCE;
    if (st.MPI_TAG == kHello) {
      m.kind = WorkerMessage::Hello;
      m.host = body;
    } else if (st.MPI_TAG == kProgress) {
      m.kind = WorkerMessage::Progress;
      std::sscanf(body.c_str(), "%d %lf", &m.job, &m.fraction);
    } else {
      m.kind = WorkerMessage::Result;
      try {
        m.result = nlohmann::json::parse(body);
        m.job = m.result.value("job", -1);
      } catch (const std::exception&) {
        m.job = -1;
      }
    }
    return m;
  }
  void assign(int rank, int job, bool fresh, std::uint64_t fingerprint) override {
    send(rank, kJob, std::to_string(job) + " " + (fresh ? "1" : "0") + " " + std::to_string(fingerprint));
  }
  void interrupt(int rank) override { send(rank, kInterrupt, ""); }
  void stopAll(const std::vector<int>& ranks) override {
    for (int r : ranks) send(r, kStop, "");
  }

  void hello(const std::string& host) override { send(0, kHello, host); }
  std::optional<SweepTask> nextTask(const std::atomic<bool>& stop) override {
    while (!stop) {
      MPI_Status st;
      std::string body;
      if (!receive(0, st, body)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      if (st.MPI_TAG == kStop) return std::nullopt;
      if (st.MPI_TAG == kJob) {
        SweepTask t{-1, false, 0};
        int fresh = 0;
        unsigned long long fingerprint = 0;
        std::sscanf(body.c_str(), "%d %d %llu", &t.job, &fresh, &fingerprint);
        t.fresh = fresh != 0;
        t.fingerprint = fingerprint;
        return t;
      }
      // An interrupt while idle has nothing to stop.
    }
    return std::nullopt;
  }
  void progress(int job, double fraction) override {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%d %.6f", job, fraction);
    send(0, kProgress, buf);
  }
  bool interruptRequested() override {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(0, kInterrupt, MPI_COMM_WORLD, &flag, &st);
    if (!flag) return false;
    std::string body;
    receive(0, st, body);
    return true;
  }
  void result(int job, const nlohmann::json& record) override {
    nlohmann::json r = record;
    r["job"] = job;
    send(0, kResult, r.dump());
  }

 private:
  void send(int to, int tag, const std::string& body) {
    MPI_Send(body.data(), int(body.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
  }
  // A waiting message from `from` (or any rank), if there is one.
  bool receive(int from, MPI_Status& st, std::string& body) {
    int flag = 0;
    if (MPI_Iprobe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st) != MPI_SUCCESS || !flag)
      return false;
    int n = 0;
    MPI_Get_count(&st, MPI_CHAR, &n);
    body.assign(std::size_t(n), '\0');
    MPI_Recv(body.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, &st);
    return true;
  }
  int rank_ = 0, size_ = 1;
};

#endif

}  // namespace

std::unique_ptr<SweepTransport> SweepTransport::fromEnvironment() {
  const int n = launcherSize();
  if (n <= 1) return nullptr;
#ifdef RBCFLOW_HAVE_MPI
  auto t = std::make_unique<MpiTransport>();
  if (t->size() > 1) return t;
  return nullptr;
#else
  throw std::runtime_error("started by an MPI launcher with " + std::to_string(n) +
                           " ranks, but this rbcflow was built without MPI (install "
                           "libopenmpi-dev and build again); every rank would run the whole "
                           "sweep into the same folders");
#endif
}

}  // namespace rbcflow::app
