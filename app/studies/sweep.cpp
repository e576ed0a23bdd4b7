// rbcflow sweep: planning, run folders, one job, and the coordinator that hands jobs to workers
// (see sweep.hpp). Under mpirun the messages between ranks go through app/studies/sweep_mpi.hpp.
#include "app/studies/sweep.hpp"

#include <H5Cpp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "app/run/folder_lock.hpp"
#include "app/run/run_driver.hpp"
#include "app/studies/ensemble.hpp"
#include "app/studies/study.hpp"
#include "app/studies/sweep_mpi.hpp"
#include "app/studies/sweep_record.hpp"
#include "rbcflow_version.hpp"
#include "render/plots.hpp"
#include "solver/base/file_io.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/io/diagnostics.hpp"
#include "solver/io/h5_text.hpp"
#include "solver/io/snapshot.hpp"
#include "solver/scene/derived.hpp"
#include "solver/scene/scene_check.hpp"
#include "solver/scene/scene_params.hpp"
#include "solver/scene/scene_parse.hpp"
#include "solver/scene/scene_write.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

std::string hostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string nowIso() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string formatDuration(double s) {
  char buf[64];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 90) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 5400) std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.0f h %02.0f min", std::floor(s / 3600),
                     std::fmod(s, 3600) / 60);
  return buf;
}

// A scene's identity: its resolved text without the comment that names where it was read from
// (a run restarted from its checkpoint says so there, and is still the same run).
std::string sceneIdentity(SceneSpec spec) {
  spec.source_file.clear();
  return writeSceneToml(spec);
}
std::string sceneIdentity(const std::string& resolved_text) {
  const ParseResult p = parseSceneString(resolved_text, "stored scene");
  return p.spec ? sceneIdentity(*p.spec) : std::string("unparsable");
}

}  // namespace

// The end-of-run keys of a folder summary or a job result, copied into a record.
void copyRunKeys(json& to, const json& from) {
  for (const char* k : {"steps", "t", "cells"})
    if (from.contains(k)) to[k] = from[k];
}

// ---- the plan -----------------------------------------------------------------------------

std::optional<SceneSpec> prepareSweepJob(SweepJob& j, bool print, const std::string& prefix) {
  const ParseResult p = parseSceneFile(j.scene, j.overrides);
  std::vector<SceneError> errors = p.errors;
  std::optional<SceneSpec> spec = p.spec;
  if (spec && j.dx > 0) spec = atResolution(*spec, j.dx);
  if (spec) {
    auto more = checkScene(*spec);
    errors.insert(errors.end(), more.begin(), more.end());
  }
  if (print) printErrors(errors, prefix);
  if (!errors.empty() || !spec) return std::nullopt;
  j.resolved = sceneIdentity(*spec);
  j.end_time = spec->end_time;
  const Derived d = derive(*spec);
  const double dt = spec->dt > 0 ? spec->dt : d.limits.smallest();
  j.cost = double(d.nx) * d.ny * spec->end_time / dt;
  return spec;
}

std::optional<SweepPlan> planSweep(const SweepOptions& o, bool print) {
  SweepPlan plan;
  plan.out = !o.out.empty() ? fs::path(o.out)
             : o.studies.size() == 1 ? fs::path("out") / fs::path(o.studies[0]).stem()
                                     : fs::path("out") / "sweep";
  // Every study parsed, every variation checked, before anything runs.
  int bad = 0;
  std::set<std::string> stems;
  for (const std::string& file : o.studies) {
    const StudyResult r = parseStudyFile(file);
    if (print) printErrors(r.errors);
    if (!r.ok()) {
      ++bad;
      continue;
    }
    const std::string stem = fs::path(file).stem().string();
    if (!stems.insert(stem).second) {
      if (print) std::fprintf(stderr, "%s: a study named '%s' is already in this sweep (its runs would share "
                   "DIR/%s)\n", file.c_str(), stem.c_str(), stem.c_str());
      ++bad;
      continue;
    }
    plan.studies.push_back({file, stem, r.study.title, r.study.findings});
    for (const Variation& v : r.study.variations) {
      // DIR/<study>/<variation> for one study or several, so that a later sweep of more studies
      // into the same DIR finds these runs where it looks.
      const fs::path dir = plan.out / stem / v.name;
      std::vector<std::string> overrides = v.overrides;
      overrides.insert(overrides.end(), o.overrides.begin(), o.overrides.end());
      // One job per replica: replica r is the scene with lattice seed (its own, after the
      // overrides) + r, in DIR/<study>/<variation>/replica_<r>; a variation of one run is its folder.
      int base_seed = 0;
      for (int rep = 0; rep < v.replicas; ++rep) {
        SweepJob j;
        j.study = stem;
        j.variation = v.name;
        j.scene = v.scene;
        j.overrides = overrides;
        if (rep > 0) j.overrides.push_back(replicaOverride(base_seed, rep));
        j.dx = o.dx;
        j.replica = v.replicas > 1 ? rep : -1;
        j.dir = v.replicas > 1 ? replicaDir(dir, rep) : dir;
        const std::optional<SceneSpec> spec = prepareSweepJob(j, print, stem + "/" + v.name + ": ");
        if (!spec) {
          ++bad;
          break;
        }
        if (rep == 0) base_seed = spec->lattice_seed;
        plan.jobs.push_back(std::move(j));
      }
    }
  }
  if (bad) {
    if (print) std::fprintf(stderr, "rbcflow sweep: %d invalid stud%s or variation%s; nothing run\n", bad,
                 bad == 1 ? "y" : "ies", bad == 1 ? "" : "s");
    return std::nullopt;
  }
  // A variation that resolves to the same scene as an earlier one (the shared two-cell case of
  // several studies) is run once; its folder is a link to the first one's.
  std::map<std::string, int> first;
  for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
    auto [it, inserted] = first.emplace(plan.jobs[i].resolved, int(i));
    if (!inserted) plan.jobs[i].same_as = it->second;
  }
  return plan;
}

// ---- run folders --------------------------------------------------------------------------

namespace {
// The scene (parsed, if it parses), its identity and the status of the closed diagnostics file
// in dir, if it has one.
struct ClosedRun {
  std::optional<SceneSpec> spec;
  std::string identity, status;
};
std::optional<ClosedRun> closedRun(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "diagnostics.h5", ec)) return std::nullopt;
  try {
    const RunSeries d = readRunSeries(dir / "diagnostics.h5");
    std::optional<SceneSpec> spec = parseSceneString(d.scene, "stored scene").spec;
    const std::string identity = spec ? sceneIdentity(*spec) : std::string("unparsable");
    return ClosedRun{std::move(spec), identity, d.status};
  } catch (const std::exception&) {
    return std::nullopt;
  }
}
}  // namespace

FolderState inspectRunFolder(const fs::path& dir, const SweepJob& job) {
  FolderState s;
  std::error_code ec;
  H5::Exception::dontPrint();
  // A closed diagnostics file of this scene says how the run ended.
  const auto run = closedRun(dir);
  if (run && run->identity == job.resolved) {
    s.status = run->status;
    if (s.status == "complete") s.kind = FolderState::Complete;
    else if (s.status.rfind("diverged", 0) == 0) s.kind = FolderState::Failed;
    if (s.kind != FolderState::Fresh) return s;
  }
  // A complete run of this scene to an earlier end: the scene it ran, with the job's end time,
  // is the job's.
  const SceneSpec* earlier = nullptr;
  if (run && run->status == "complete" && run->spec && run->spec->end_time < job.end_time) {
    SceneSpec longer = *run->spec;
    longer.end_time = job.end_time;
    if (sceneIdentity(longer) == job.resolved) earlier = &*run->spec;
  }
  // Otherwise a checkpoint of this scene is where it continues; of the earlier run, at its end,
  // where the longer run continues.
  if (fs::is_regular_file(dir / "checkpoint.h5", ec)) {
    try {
      const Checkpoint c = readCheckpoint((dir / "checkpoint.h5").string());
      const std::string identity = sceneIdentity(c.scene);
      if (identity == job.resolved) s.kind = FolderState::Resumable;
      else if (earlier && identity == run->identity && c.state.t >= earlier->end_time)
        s.kind = FolderState::Extendable;
      if (s.kind != FolderState::Fresh) {
        s.status = c.status;
        s.step = c.state.step;
        s.t = c.state.t;
      }
    } catch (const std::exception&) {
    }
  }
  return s;
}

json summariseRunFolder(const fs::path& dir) {
  json j = json::object();
  std::error_code ec;
  if (!fs::is_regular_file(dir / "diagnostics.h5", ec)) return j;
  try {
    const RunSeries d = readRunSeries(dir / "diagnostics.h5");
    j["status"] = d.status;
    if (!d.step.empty()) j["steps"] = d.step.back();
    if (!d.t.empty()) j["t"] = d.t.back();
    j["cells"] = json::array();
    for (const RunSeries::Cell& c : d.cells) {
      if (c["di"].empty()) continue;
      json cell = {{"index", c.index}, {"role", c.role}};
      for (const char* name : {"di", "velocity_x", "centroid_x", "next_distance", "dp"})
        cell[name] = c[name].back();
      j["cells"].push_back(std::move(cell));
    }
  } catch (const std::exception& e) {
    j["summary_error"] = e.what();
  }
  return j;
}

json runSweepJob(const SweepJob& job, const SweepOptions& o, bool fresh,
                 const std::atomic<bool>& stop,
                 const std::function<void(double fraction)>& on_progress) {
  std::error_code ec;
  fs::create_directories(job.dir, ec);
  const FolderState state = fresh ? FolderState{} : inspectRunFolder(job.dir, job);
  RunRequest run;
  run.out = job.dir;
  run.threads = o.threads;
  run.checkpoint_seconds = o.checkpoint_seconds;
  json r;
  if (state.kind == FolderState::Resumable || state.kind == FolderState::Extendable) {
    run.restart = (job.dir / "checkpoint.h5").string();
    char buf[128];
    if (state.kind == FolderState::Resumable)
      std::snprintf(buf, sizeof buf, "resumed at step %llu (t = %.6g s)",
                    static_cast<unsigned long long>(state.step), state.t);
    else
      std::snprintf(buf, sizeof buf, "extended from its end at step %llu (t = %.6g s) to t = %.6g s",
                    static_cast<unsigned long long>(state.step), state.t, job.end_time);
    r["start"] = buf;
    // The run to an earlier end goes on to this job's (the checkpoint's scene, otherwise the same).
    if (state.kind == FolderState::Extendable) run.overrides = {"time.end=" + formatNumber(job.end_time)};
  } else {
    // From the start: a checkpoint or journal left by another scene, or by a failed run that is
    // retried, must not be continued.
    fs::remove(job.dir / "checkpoint.h5", ec);
    fs::remove(job.dir / "diagnostics.h5.ckpt", ec);
    fs::remove(job.dir / "diagnostics.h5", ec);  // a failed run's: this run's replaces it
    run.scene = job.scene;
    run.overrides = job.overrides;
    run.dx = job.dx;
    run.existing = RunRequest::Existing::Replace;  // the folder holds no run of this job that could continue
    r["start"] = "fresh";
  }
  // The sweep's log gets what a run says: its scene errors, its notes, why it failed.
  const auto t0 = Clock::now();
  RunResult result;
  if (const std::unique_ptr<RunDriver> driver = RunDriver::open(run, result)) {
    const double t_start = driver->simulation().time(), t_end = driver->spec().end_time;
    Clock::time_point last_report = Clock::now();
    result = driver->advance(stop, [&](double t, std::uint64_t step) {
      // About every second (the clock read every 64 steps): the fraction of this run done.
      if (!on_progress || (step & 63) != 0) return;
      const Clock::time_point now = Clock::now();
      if (now - last_report < std::chrono::seconds(1)) return;
      on_progress((t - t_start) / (t_end - t_start));
      last_report = now;
    });
  }
  printErrors(result.errors, result.errors_prefix);
  for (const std::string& note : result.notes) std::fprintf(stderr, "rbcflow: %s\n", note.c_str());
  if (!result.message.empty())
    std::fprintf(stderr, "rbcflow: %s: %s\n", job.label().c_str(), result.message.c_str());
  const int code = exitCode(result.status);
  r["wall_seconds"] = std::chrono::duration<double>(Clock::now() - t0).count();
  r["exit_code"] = code;
  json s = summariseRunFolder(job.dir);
  const std::string status = s.value("status", "");
  r["status"] = result.status == RunStatus::Complete      ? "complete"
                : result.status == RunStatus::Interrupted ? "interrupted"
                                                          : "failed";
  // Why it failed: the run's own message (a bad scene, an I/O error), or for a divergence the
  // status its diagnostics were closed with (which cell, which term, when).
  const bool file_says = result.status == RunStatus::Diverged && !status.empty() && status != "running";
  if (code != kExitOk && code != kExitInterrupted)
    r["cause"] = file_says                 ? status
                 : !result.message.empty() ? result.message
                                           : "exit code " + std::to_string(code);
  r["version"] = RBCFLOW_VERSION;  // the binary that ran this attempt
  copyRunKeys(r, s);
  return r;
}

// ---- the coordinator ----------------------------------------------------------------------

namespace {

std::atomic<bool> g_stop{false};
extern "C" void onStopSignal(int) { g_stop.store(true); }

// The record of one job in sweep.json, and what the coordinator knows of it.
struct JobRecord {
  std::string status = "pending";  // pending, running, complete, failed, interrupted, same
  json record = json::object();   // the last result, plus history
  double fraction = 0;
  bool fresh = false;             // start it from scratch (--retry-failed)
};

class Coordinator {
 public:
  Coordinator(const SweepPlan& plan, const SweepOptions& o, SweepTransport* mpi)
      : plan_(plan), o_(o), mpi_(mpi), jobs_(plan.jobs.size()),
        tty_(isatty(fileno(stderr)) != 0), start_(Clock::now()) {}
  ~Coordinator() {
    // After an exception in run(): the local run stops at its next step, then is joined.
    g_stop = true;
    if (local_thread_.joinable()) local_thread_.join();
  }

  int run() {
    loadPrevious();
    classify();
    writeJson();
    // The local worker: a thread of this process (rank 0 under mpirun).
    workers_.push_back({0, hostName(), true});
    if (mpi_)
      for (int r = 1; r < mpi_->size(); ++r) workers_.push_back({r, "", false});
    while (true) {
      pollMessages();
      pollLocal();
      checkLostRanks();
      if (g_stop) interruptRemote();
      else assignWork();
      printProgress(false);
      if (allIdle() && (g_stop || nothingToAssign())) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (mpi_) {
      std::vector<int> live;
      for (const Worker& w : workers_)
        if (w.rank != 0 && !w.lost) live.push_back(w.rank);
      mpi_->stopAll(live);
    }
    // Every variation whose replicas are all complete, also those completed by earlier sweeps.
    for (std::size_t i = 0; i < plan_.jobs.size(); ++i)
      if (plan_.jobs[i].replica == 0) writeEnsembleIfComplete(i);
    printProgress(true);
    writeJson();
    return summary();
  }

 private:
  struct Worker {
    int rank;
    std::string host;
    bool ready;  // has said hello (remote) or is the local thread
    int job = -1;
    bool lost = false;
    Clock::time_point last_heard = Clock::now();
  };

  // Failed runs recorded by an earlier sweep stay failed (its cause kept) unless --retry-failed.
  void loadPrevious() {
    const fs::path file = plan_.out / "sweep.json";
    std::error_code ec;
    if (!fs::exists(file, ec)) return;
    SweepRecord old;
    try {
      old = readSweepRecord(file);
    } catch (const std::exception& e) {
      // Kept aside, not overwritten: it may hold other studies' records and failure causes.
      const fs::path aside = file.string() + ".unreadable";
      fs::rename(file, aside, ec);
      std::fprintf(stderr, "rbcflow sweep: %s; kept as %s, starting the record anew\n", e.what(),
                   aside.c_str());
      return;
    }
    // A study this sweep does not run keeps its records, so that a sweep of one study into the
    // folder of several leaves the others' in sweep.json.
    auto planned = [&](const std::string& study) {
      return std::any_of(plan_.studies.begin(), plan_.studies.end(),
                         [&](const SweepStudy& s) { return s.stem == study; });
    };
    for (const SweepRecord::Study& s : old.studies)
      if (!planned(s.name)) other_studies_.push_back(s.raw);
    for (const SweepRecord::Variation& v : old.variations) {
      if (!planned(v.study)) other_variations_.push_back(v.raw);
      for (std::size_t i = 0; i < jobs_.size(); ++i)
        if (v.study == plan_.jobs[i].study && v.variation == plan_.jobs[i].variation) {
          // A study that gained replicas: its one run's record goes to replica 0 (its scene).
          const int want = plan_.jobs[i].replica;
          if (v.replica == want || (v.replica < 0 && want == 0 && !jobs_[i].record.contains("study")))
            jobs_[i].record = v.raw;
        }
    }
    for (JobRecord& r : jobs_) r.record.erase("progress");  // "status" says what failed before
  }

  // Each job's state from its folder: complete runs are skipped, failed ones kept as failed.
  void classify() {
    adoptEarlierLayouts();
    for (std::size_t i = 0; i < jobs_.size(); ++i) {
      const SweepJob& j = plan_.jobs[i];
      JobRecord& r = jobs_[i];
      if (j.same_as >= 0) {
        r.status = "same";
        continue;
      }
      FolderState s = inspectRunFolder(j.dir, j);
      const bool failed_before = r.record.value("status", "") == "failed";
      // Not run here yet (or a link made by an earlier sweep): a study outside this sweep may
      // have run the same scene in DIR (the shared two-cell case, swept one study at a time).
      std::error_code ec;
      if (s.kind == FolderState::Fresh || fs::is_symlink(j.dir, ec))
        if (const auto other = completeElsewhere(j.resolved)) {
          r.status = "complete";
          elsewhere_[i] = *other;
          continue;
        }
      if (fs::is_symlink(j.dir, ec) && s.kind != FolderState::Complete && s.kind != FolderState::Resumable)
        s = unlinkFolder(j, s);
      if (s.kind == FolderState::Complete) {
        r.status = "complete";
        // The folder's numbers, also over a record left by an interrupted attempt at this run.
        mergeSummary(i);
      } else if ((s.kind == FolderState::Failed || failed_before) && !o_.retry_failed) {
        r.status = "failed";
        if (s.kind == FolderState::Failed) r.record["cause"] = s.status;
      } else {
        r.status = "pending";
        r.fresh = s.kind == FolderState::Failed || failed_before;
      }
    }
    for (std::size_t i = 0; i < jobs_.size(); ++i) linkShared(i);
  }

  // A job's folder that links to a run of another scene (made when both studies ran the same
  // scene, before one of them changed: a longer time.end, another variation) is neither
  // continued nor cleared through the link, which would change the other study's run. The job
  // gets a folder of its own: a copy of that run when it extends it, else an empty one.
  FolderState unlinkFolder(const SweepJob& j, FolderState s) {
    std::error_code ec;
    const fs::path target = fs::canonical(j.dir, ec);
    fs::remove(j.dir, ec);  // the link only
    if (!ec && s.kind == FolderState::Extendable) {
      fs::copy(target, j.dir, fs::copy_options::recursive, ec);
      if (!ec) {
        std::fprintf(stderr, "rbcflow sweep: %s: linked to %s, a run to an earlier end; copied, "
                     "to be extended from its end\n", j.dir.c_str(), target.c_str());
        return s;
      }
      std::fprintf(stderr, "rbcflow sweep: %s: cannot copy %s (%s); its run starts from the "
                   "beginning\n", j.dir.c_str(), target.c_str(), ec.message().c_str());
      fs::remove_all(j.dir, ec);
    } else {
      std::fprintf(stderr, "rbcflow sweep: %s: linked to %s, a run of another scene; the link "
                   "goes and the job runs in its own folder\n", j.dir.c_str(), target.c_str());
    }
    return FolderState{};
  }

  // The folder (relative to DIR) of a complete run of scene `resolved` that a study outside
  // this sweep made in DIR, as its record in sweep.json names it; links are not followed (the
  // run they point to has a record of its own). Each such folder's scene is read once.
  std::optional<std::string> completeElsewhere(const std::string& resolved) {
    if (!elsewhere_scanned_) {
      elsewhere_scanned_ = true;
      std::error_code ec;
      for (const json& v : other_variations_) {
        if (v.value("status", "") != "complete" || !v.contains("dir") || !v["dir"].is_string()) continue;
        const std::string rel = v["dir"];
        const fs::path d = plan_.out / rel;
        if (fs::is_symlink(d, ec)) continue;
        if (const auto run = closedRun(d); run && run->status == "complete")
          runs_elsewhere_.emplace(run->identity, rel);
      }
    }
    const auto it = runs_elsewhere_.find(resolved);
    if (it == runs_elsewhere_.end()) return std::nullopt;
    return it->second;
  }

  // Runs kept from an earlier layout of the folder, moved to the folder of the job that runs
  // their scene (complete, failed or resumable), so that they are not started again:
  // - sweeps of one study before 2026-12-23 wrote DIR/<variation>[/replica_<r>];
  // - a study that gained replicas: its one run DIR/<study>/<variation> becomes replica_0, whose
  //   scene it is (lattice seed 0), and a shared variation's link there goes, to be made again
  //   per replica.
  // In two passes: every such folder first to a temporary name, then each into its place, since
  // a new folder may lie inside an old one (a variation named like its study: DIR/s becomes
  // DIR/s/s, and DIR/s/<other> must not land inside the old run).
  void adoptEarlierLayouts() {
    struct Move {
      std::size_t job;
      fs::path before, moving;
    };
    std::vector<Move> moves;
    std::error_code ec;
    for (std::size_t i = 0; i < jobs_.size(); ++i) {
      const SweepJob& j = plan_.jobs[i];
      const SweepJob& runner = plan_.jobs[j.same_as >= 0 ? std::size_t(j.same_as) : i];
      const fs::path var_before = plan_.out / j.variation;
      const fs::path var_dir = j.dir.parent_path();  // DIR/<study>/<variation> for a replica
      if (j.replica >= 0 && fs::is_symlink(var_dir, ec)) fs::remove(var_dir, ec);
      if (fs::exists(runner.dir, ec)) continue;
      if (std::any_of(moves.begin(), moves.end(), [&](const Move& m) {
            return plan_.jobs[m.job].dir == runner.dir;
          }))
        continue;  // a shared run: its folder is already on its way
      fs::path before = j.replica >= 0 ? var_before / j.dir.filename() : var_before;
      auto holdsRun = [&](const fs::path& d) {
        return d != runner.dir && !fs::is_symlink(d, ec) &&
               inspectRunFolder(d, runner).kind != FolderState::Fresh;
      };
      if (!holdsRun(before)) {
        if (j.replica != 0 || !holdsRun(var_dir)) continue;
        before = var_dir;
      }
      const fs::path moving = plan_.out / (".moving_" + std::to_string(i));
      fs::rename(before, moving, ec);
      if (ec) {
        std::fprintf(stderr, "rbcflow sweep: %s: cannot move it to %s (%s); its run starts again\n",
                     before.c_str(), runner.dir.c_str(), ec.message().c_str());
        continue;
      }
      moves.push_back({j.same_as >= 0 ? std::size_t(j.same_as) : i, before, moving});
      // A replica's old variation folder keeps only the replicas' ensemble, written anew beside
      // the moved runs once all are complete: it goes when its last replica has moved.
      if (j.replica >= 0 && before != var_dir) {
        bool others = false;
        for (fs::directory_iterator e(var_before, ec), end; !ec && e != end; e.increment(ec))
          others = others || e->path().filename().string().rfind("replica_", 0) == 0;
        if (!ec && !others) {
          fs::remove(var_before / "ensemble.h5", ec);
          fs::remove(var_before, ec);  // only if nothing else is left in it
        }
      }
    }
    for (const Move& m : moves) {
      const fs::path& to = plan_.jobs[m.job].dir;
      fs::create_directories(to.parent_path(), ec);
      if (!ec) fs::rename(m.moving, to, ec);
      if (ec) {
        // Back where it was if that place is free, else left under its temporary name.
        std::error_code back;
        fs::create_directories(m.before.parent_path(), back);
        if (!fs::exists(m.before, back)) fs::rename(m.moving, m.before, back);
        std::fprintf(stderr, "rbcflow sweep: %s: cannot move it to %s (%s); left in %s, and its "
                     "run starts again\n", m.before.c_str(), to.c_str(), ec.message().c_str(),
                     fs::exists(m.moving, back) ? m.moving.c_str() : m.before.c_str());
        continue;
      }
      std::fprintf(stderr, "rbcflow sweep: moved %s (an earlier layout of this folder) to %s\n",
                   m.before.c_str(), to.c_str());
    }
  }

  // A shared variation's folder is a relative link to the first one's.
  void linkShared(std::size_t i) {
    const SweepJob& j = plan_.jobs[i];
    const auto other = elsewhere_.find(i);
    if (j.same_as < 0 && other == elsewhere_.end()) return;
    const fs::path target = other != elsewhere_.end() ? plan_.out / other->second
                                                      : plan_.jobs[std::size_t(j.same_as)].dir;
    std::error_code ec;
    if (fs::is_symlink(j.dir, ec)) return;
    if (fs::exists(j.dir, ec)) {
      std::fprintf(stderr, "rbcflow sweep: %s: is the same run as %s but already exists; left "
                   "as it is\n", j.dir.c_str(), target.c_str());
      return;
    }
    fs::create_directories(j.dir.parent_path(), ec);
    fs::create_directory_symlink(fs::relative(target, j.dir.parent_path(), ec), j.dir, ec);
  }

  // A job's status; a shared run's is the first one's.
  const std::string& statusOf(std::size_t i) const {
    const int first = plan_.jobs[i].same_as;
    return jobs_[first >= 0 ? std::size_t(first) : i].status;
  }

  // When every replica of job i's variation is complete: their summary, ensemble.h5 beside them.
  void writeEnsembleIfComplete(std::size_t i) {
    const SweepJob& job = plan_.jobs[i];
    if (job.replica < 0) return;
    std::vector<fs::path> dirs;
    for (std::size_t k = 0; k < plan_.jobs.size(); ++k) {
      const SweepJob& other = plan_.jobs[k];
      if (other.study != job.study || other.variation != job.variation) continue;
      if (statusOf(k) != "complete") return;
      dirs.push_back(other.dir);
    }
    try {
      writeEnsembleOf(job.dir.parent_path(), dirs);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%srbcflow sweep: %s\n", tty_ ? "\r\033[K" : "", e.what());
    }
  }

  void mergeSummary(std::size_t i) { copyRunKeys(jobs_[i].record, summariseRunFolder(plan_.jobs[i].dir)); }

  bool nothingToAssign() const {
    for (const JobRecord& r : jobs_)
      if (r.status == "pending") return false;
    return true;
  }
  bool allIdle() const {
    for (const Worker& w : workers_)
      if (w.job >= 0) return false;
    return true;
  }

  // The next job: the pending one with the largest expected cost.
  int nextJob() const {
    int best = -1;
    for (std::size_t i = 0; i < jobs_.size(); ++i)
      if (jobs_[i].status == "pending" &&
          (best < 0 || plan_.jobs[i].cost > plan_.jobs[std::size_t(best)].cost))
        best = int(i);
    return best;
  }

  // Ctrl-C on rank 0: every busy rank stops its run as on Ctrl-C (checkpointed) and reports.
  void interruptRemote() {
    if (!mpi_ || interrupted_) return;
    interrupted_ = true;
    for (const Worker& w : workers_)
      if (w.rank != 0 && w.job >= 0 && !w.lost) mpi_->interrupt(w.rank);
  }
  bool interrupted_ = false;

  void assignWork() {
    for (Worker& w : workers_) {
      if (w.job >= 0 || !w.ready || w.lost) continue;
      const int j = nextJob();
      if (j < 0) return;
      JobRecord& r = jobs_[std::size_t(j)];
      r.status = "running";
      r.fraction = 0;
      r.record["rank"] = w.rank;
      r.record["host"] = w.host;
      w.job = j;
      w.last_heard = Clock::now();  // its silence counts from now, not from its last job
      const bool fresh = r.fresh;
      r.fresh = false;
      if (w.rank == 0) startLocal(j, fresh);
      else mpi_->assign(w.rank, j, fresh, sceneFingerprint(plan_.jobs[std::size_t(j)].resolved));
      writeJson();
    }
  }

  // ---- the local worker thread
  struct Local {
    std::mutex m;
    double fraction = 0;
    bool done = false;
    json result;
  };
  std::shared_ptr<Local> local_;
  std::thread local_thread_;

  void startLocal(int j, bool fresh) {
    if (local_thread_.joinable()) local_thread_.join();
    local_ = std::make_shared<Local>();
    local_thread_ = std::thread([this, j, fresh, l = local_] {
      json r;
      try {
        r = runSweepJob(plan_.jobs[std::size_t(j)], o_, fresh, g_stop, [l](double f) {
          std::lock_guard<std::mutex> g(l->m);
          l->fraction = f;
        });
      } catch (...) {  // an HDF5 exception is no std::exception: the job fails, the sweep goes on
        r = {{"status", "failed"}, {"cause", "an exception in the run's thread"}};
      }
      std::lock_guard<std::mutex> g(l->m);
      l->result = std::move(r);
      l->done = true;
    });
  }

  void pollLocal() {
    Worker& w = workers_[0];
    if (w.job < 0 || !local_) return;
    std::unique_lock<std::mutex> g(local_->m);
    jobs_[std::size_t(w.job)].fraction = local_->fraction;
    if (!local_->done) return;
    json r = std::move(local_->result);
    g.unlock();
    local_thread_.join();
    finish(w, std::move(r));
  }

  // ---- remote ranks
  void pollMessages() {
    if (!mpi_) return;
    while (auto m = mpi_->poll()) {
      Worker* w = nullptr;
      for (Worker& x : workers_)
        if (x.rank == m->rank) w = &x;
      if (!w || w->lost) continue;  // a rank given up for lost stays out
      w->last_heard = Clock::now();
      if (m->kind == WorkerMessage::Hello) {
        w->ready = true;
        w->host = m->host;
      } else if (m->kind == WorkerMessage::Progress && w->job >= 0) {
        jobs_[std::size_t(w->job)].fraction = m->fraction;
      } else if (m->kind == WorkerMessage::Result && w->job >= 0 && m->job == w->job) {
        finish(*w, std::move(m->result));
      }
    }
  }

  // A rank that has not been heard of for rank_timeout seconds is lost: its run goes back to
  // the queue and continues from its last checkpoint on the next free rank.
  void checkLostRanks() {
    for (Worker& w : workers_) {
      if (w.rank == 0 || w.lost || w.job < 0) continue;
      const double silent = std::chrono::duration<double>(Clock::now() - w.last_heard).count();
      if (silent < o_.rank_timeout) continue;
      // No message goes to it any more: a send to a dead rank can block MPI_Finalize for ever.
      w.lost = true;
      JobRecord& r = jobs_[std::size_t(w.job)];
      std::fprintf(stderr, "\nrbcflow sweep: rank %d (%s) silent for %.0f s: given up; %s/%s goes "
                   "on from its checkpoint elsewhere\n", w.rank, w.host.c_str(), silent,
                   plan_.jobs[std::size_t(w.job)].study.c_str(),
                   plan_.jobs[std::size_t(w.job)].label().c_str());
      r.status = "pending";
      r.record["lost_on"].push_back(w.host + " rank " + std::to_string(w.rank));
      w.job = -1;
      writeJson();
    }
  }

  void finish(Worker& w, json result) {
    JobRecord& r = jobs_[std::size_t(w.job)];
    const SweepJob& job = plan_.jobs[std::size_t(w.job)];
    r.status = result.value("status", "failed");
    r.record["wall_seconds"] = r.record.value("wall_seconds", 0.0) + result.value("wall_seconds", 0.0);
    r.record["cpu_seconds"] = r.record.value("cpu_seconds", 0.0) +
                              result.value("wall_seconds", 0.0) * threadsOf(w);
    r.record["starts"].push_back(result.value("start", "fresh"));
    r.record["versions"].push_back(result.value("version", ""));  // the binary of each start
    copyRunKeys(r.record, result);
    r.record["exit_code"] = result.value("exit_code", -1);
    if (result.contains("cause")) r.record["cause"] = result["cause"];
    else r.record.erase("cause");
    const std::size_t finished = std::size_t(w.job);
    w.job = -1;
    if (r.status == "complete")
      for (std::size_t k = 0; k < plan_.jobs.size(); ++k)
        if (k == finished || plan_.jobs[k].same_as == int(finished)) writeEnsembleIfComplete(k);
    if (r.status == "failed" && !tty_)
      std::fprintf(stderr, "rbcflow sweep: %s/%s failed: %s\n", job.study.c_str(),
                   job.label().c_str(), r.record.value("cause", "").c_str());
    else if (r.status == "failed")
      std::fprintf(stderr, "\r\033[Krbcflow sweep: %s/%s failed: %s\n", job.study.c_str(),
                   job.label().c_str(), r.record.value("cause", "").c_str());
    writeJson();
  }

  int threadsOf(const Worker&) const {
    return o_.threads > 0 ? o_.threads : int(std::thread::hardware_concurrency());
  }

  // ---- reporting
  struct Counts {
    int done = 0, running = 0, failed = 0, pending = 0;
    double cost_done = 0, cost_left = 0;
  };
  Counts count() const {
    Counts c;
    for (std::size_t i = 0; i < jobs_.size(); ++i) {
      const std::string& s = jobs_[i].status;
      const double cost = plan_.jobs[i].cost;
      if (s == "same") continue;
      if (s == "complete") ++c.done;
      else if (s == "running") {
        ++c.running;
        c.cost_done += cost * jobs_[i].fraction;
        c.cost_left += cost * (1 - jobs_[i].fraction);
      } else if (s == "failed") ++c.failed;
      else {
        ++c.pending;
        c.cost_left += cost;
      }
      if (s == "complete" && ran_.count(i)) c.cost_done += cost;
    }
    return c;
  }

  void printProgress(bool final) {
    const auto now = Clock::now();
    if (!final && now - last_print_ < (tty_ ? std::chrono::milliseconds(500) : std::chrono::seconds(60)))
      return;
    last_print_ = now;
    for (std::size_t i = 0; i < jobs_.size(); ++i)
      if (jobs_[i].status == "running") ran_.insert(i);
    const Counts c = count();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = c.cost_done > 0 ? elapsed * c.cost_left / c.cost_done : NAN;
    std::string running;
    for (std::size_t i = 0; i < jobs_.size(); ++i)
      if (jobs_[i].status == "running") {
        char buf[128];
        std::snprintf(buf, sizeof buf, "%s%s %.0f%%", running.empty() ? "" : ", ",
                      plan_.jobs[i].label().c_str(), 100 * jobs_[i].fraction);
        running += buf;
      }
    std::fprintf(stderr, "%ssweep: %d done, %d running%s%s%s, %d failed, %d to go, %s elapsed%s%s%s",
                 tty_ ? "\r\033[K" : "", c.done, c.running, running.empty() ? "" : " (",
                 running.c_str(), running.empty() ? "" : ")", c.failed, c.pending,
                 formatDuration(elapsed).c_str(), final ? "" : ", ETA ",
                 final ? "" : formatDuration(eta).c_str(), tty_ && !final ? "" : "\n");
    std::fflush(stderr);
  }

  // sweep.json: the sweep and one object per variation, written via a rename.
  void writeJson() {
    json j;
    j["version"] = RBCFLOW_VERSION;
    j["out"] = plan_.out.string();
    j["updated"] = nowIso();
    j["ranks"] = mpi_ ? mpi_->size() : 1;
    j["threads_per_run"] = o_.threads;
    j["wall_seconds"] = std::chrono::duration<double>(Clock::now() - start_).count();
    j["studies"] = json::array();
    for (const SweepStudy& s : plan_.studies)
      j["studies"].push_back({{"file", fs::absolute(s.file).lexically_normal().string()},
                              {"name", s.stem},
                              {"title", s.title},
                              {"findings", s.findings}});
    for (const json& s : other_studies_) j["studies"].push_back(s);
    j["variations"] = json::array();
    double cpu = 0;
    for (std::size_t i = 0; i < jobs_.size(); ++i) {
      const SweepJob& job = plan_.jobs[i];
      json v = jobs_[i].record;
      v["study"] = job.study;
      v["variation"] = job.variation;
      if (job.replica >= 0) v["replica"] = job.replica;
      v["dir"] = job.dir.lexically_relative(plan_.out).string();  // a shared run's link, not its target
      v["scene"] = job.scene;
      v["set"] = job.overrides;
      if (job.dx > 0) v["dx"] = job.dx;
      v["expected_cost"] = job.cost;
      if (const auto other = elsewhere_.find(i); other != elsewhere_.end()) {
        v["same_as"] = other->second;  // a run of a study outside this sweep: its folder
        v["status"] = "complete";
      } else if (job.same_as >= 0) {
        const SweepJob& first = plan_.jobs[std::size_t(job.same_as)];
        v["same_as"] = first.study + "/" + first.label();
        v["status"] = jobs_[std::size_t(job.same_as)].status;
      } else {
        v.erase("same_as");  // a run of its own, also where an earlier sweep shared another's
        v["status"] = jobs_[i].status;
        cpu += v.value("cpu_seconds", 0.0);
      }
      if (jobs_[i].status == "running") v["progress"] = jobs_[i].fraction;
      j["variations"].push_back(std::move(v));
    }
    for (const json& v : other_variations_) {
      j["variations"].push_back(v);
      if (!v.contains("same_as")) cpu += v.value("cpu_seconds", 0.0);
    }
    j["cpu_seconds"] = cpu;
    try {
      writeTextAtomically(plan_.out / "sweep.json", j.dump(2) + "\n");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rbcflow sweep: %s\n", e.what());
    }
  }

  int summary() const {
    const Counts c = count();
    bool interrupted = g_stop.load();
    for (const JobRecord& r : jobs_) interrupted = interrupted || r.status == "interrupted";
    std::fprintf(stderr, "rbcflow sweep: %d complete, %d failed%s; %s\n", c.done, c.failed,
                 interrupted ? ", interrupted (run it again to continue)" : "",
                 (plan_.out / "sweep.json").c_str());
    if (interrupted) return kExitInterrupted;
    return c.failed ? kExitNumerical : kExitOk;
  }

  const SweepPlan& plan_;
  const SweepOptions& o_;
  SweepTransport* mpi_;
  std::vector<JobRecord> jobs_;
  std::vector<json> other_studies_, other_variations_;  // of studies this sweep does not run
  // Jobs whose scene a study outside this sweep has run in DIR: that run's folder (relative).
  std::map<std::size_t, std::string> elsewhere_;
  std::map<std::string, std::string> runs_elsewhere_;  // scene identity -> folder
  bool elsewhere_scanned_ = false;
  std::vector<Worker> workers_;
  std::set<std::size_t> ran_;  // jobs run in this sweep (their cost counts for the ETA)
  bool tty_;
  Clock::time_point start_, last_print_{};
};

}  // namespace

// A worker rank: runs what rank 0 hands it until told to stop. The run goes on a thread of its
// own, so that this (the MPI) thread reports every 2 s also while a run is set up or plotted:
// silence then means a dead or hung rank.
int sweepWorker(const SweepPlan& plan, const SweepOptions& o, SweepTransport& mpi) {
  mpi.hello(hostName());
  while (auto task = mpi.nextTask(g_stop)) {
    if (task->job < 0 || std::size_t(task->job) >= plan.jobs.size() ||
        sceneFingerprint(plan.jobs[std::size_t(task->job)].resolved) != task->fingerprint) {
      mpi.result(task->job, {{"status", "failed"},
                             {"cause", "rank " + std::to_string(mpi.rank()) + " on " + hostName() +
                                           " planned another job under this index: the study "
                                           "files differ between the hosts"}});
      continue;
    }
    std::atomic<double> fraction{0};
    std::atomic<bool> done{false};
    json r;
    std::thread run([&] {
      try {
        r = runSweepJob(plan.jobs[std::size_t(task->job)], o, task->fresh, g_stop,
                        [&](double f) { fraction = f; });
      } catch (...) {
        r = {{"status", "failed"}, {"cause", "an exception in the run's thread"}};
      }
      done = true;
    });
    auto last = Clock::now();
    while (!done) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (mpi.interruptRequested()) g_stop = true;
      if (Clock::now() - last >= std::chrono::seconds(2)) {
        mpi.progress(task->job, fraction);
        last = Clock::now();
      }
    }
    run.join();
    mpi.result(task->job, r);
  }
  return g_stop ? kExitInterrupted : kExitOk;
}

int sweepCommand(const SweepOptions& o) {
  std::unique_ptr<SweepTransport> mpi = SweepTransport::fromEnvironment();
  const bool coordinator = !mpi || mpi->rank() == 0;
  // Only rank 0 prints the plan's errors: every rank reads the same files.
  const std::optional<SweepPlan> plan = planSweep(o, coordinator);
  if (!plan) return kExitBadInput;
  if (o.check_only) {
    if (coordinator)
      std::fprintf(stderr, "rbcflow sweep: %zu variations of %zu stud%s are valid\n",
                   plan->jobs.size(), plan->studies.size(), plan->studies.size() == 1 ? "y" : "ies");
    return kExitOk;
  }
  return executeSweep(*plan, o, mpi.get());
}

bool transportForPlan(std::unique_ptr<SweepTransport>& mpi, bool& coordinator) {
  try {
    mpi = SweepTransport::fromEnvironment();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rbcflow: %s\n", e.what());
    return false;
  }
  coordinator = !mpi || mpi->rank() == 0;
  return true;
}

int executeSweep(const SweepPlan& plan_in, const SweepOptions& o, SweepTransport* mpi) {
  const bool coordinator = !mpi || mpi->rank() == 0;
  const SweepPlan* plan = &plan_in;
  std::error_code ec;
  fs::create_directories(plan->out, ec);
  if (ec) {
    std::fprintf(stderr, "%s: cannot create output folder (%s)\n", plan->out.c_str(),
                 ec.message().c_str());
    return kExitFailure;
  }
  // SIGINT, SIGTERM (mpirun, scancel) and SIGHUP stop every run between two steps, checkpointed.
  g_stop = false;
  for (int s : {SIGINT, SIGTERM, SIGHUP}) std::signal(s, onStopSignal);
  if (!coordinator) {
    const int code = sweepWorker(*plan, o, *mpi);
    mpi->setExitCode(code);
    return code;
  }
  // One coordinator per sweep folder: a second sweep into it is refused, naming the first.
  std::unique_ptr<FolderLock> lock;
  try {
    lock = FolderLock::take(plan->out, "sweep");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rbcflow sweep: %s\n", e.what());
    if (mpi) {  // the other ranks wait for work: they are sent home
      std::vector<int> ranks;
      for (int r = 1; r < mpi->size(); ++r) ranks.push_back(r);
      mpi->stopAll(ranks);
      mpi->setExitCode(kExitBadInput);
    }
    return kExitBadInput;
  }
  if (!lock->tookOverFrom().empty())
    std::fprintf(stderr, "rbcflow sweep: took over the folder's lock of %s (no longer running)\n",
                 lock->tookOverFrom().c_str());
  Coordinator c(*plan, o, mpi);
  const int code = c.run();
  if (mpi) mpi->setExitCode(code);
  return code;
}

}  // namespace rbcflow::app
