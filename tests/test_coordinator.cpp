// The sweep's coordinator (rank 0 of rbcflow sweep) driven through a fake transport that plays
// the other ranks: which rank gets which job, a rank that dies, a sweep run again. Rank 0's own
// worker runs its jobs for real, on a one-step Poiseuille channel (milliseconds each). And the
// typed reader of sweep.json, on records a hand or another tool may have broken.
#include <gtest/gtest.h>

#include <deque>
#include <filesystem>
#include <fstream>
#include <set>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/run/exit_codes.hpp"
#include "app/studies/report.hpp"
#include "app/studies/sweep.hpp"
#include "app/studies/sweep_mpi.hpp"
#include "app/studies/sweep_record.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace rbcflow::app;

// Ranks 1..size-1 as scripted peers: each says hello at once and answers every job it is
// given with `answer(job)` at the next poll, unless it is `silent` (a rank that died).
class FakeRanks : public SweepTransport {
 public:
  explicit FakeRanks(int size) : size_(size) {
    for (int r = 1; r < size; ++r)
      inbox_.push_back({WorkerMessage::Hello, r, -1, 0, "fake-" + std::to_string(r), {}});
  }
  int rank() const override { return 0; }
  int size() const override { return size_; }
  std::optional<WorkerMessage> poll() override {
    if (inbox_.empty()) return std::nullopt;
    WorkerMessage m = inbox_.front();
    inbox_.pop_front();
    return m;
  }
  void assign(int rank, int job, bool, std::uint64_t) override {
    assigned.emplace_back(rank, job);
    if (!silent.count(rank))
      inbox_.push_back({WorkerMessage::Result, rank, job, 1, "", answer(job)});
  }
  void interrupt(int) override {}
  void stopAll(const std::vector<int>& ranks) override { stopped = ranks; }
  // The worker's side is not played here.
  void hello(const std::string&) override {}
  std::optional<SweepTask> nextTask(const std::atomic<bool>&) override { return std::nullopt; }
  void progress(int, double) override {}
  bool interruptRequested() override { return false; }
  void result(int, const json&) override {}

  std::function<json(int job)> answer = [](int) {
    return json{{"status", "complete"}, {"wall_seconds", 1.0}, {"start", "fresh"}, {"version", "fake"}};
  };
  std::set<int> silent;
  std::vector<std::pair<int, int>> assigned;  // (rank, job) in hand-out order
  std::vector<int> stopped;

 private:
  int size_;
  std::deque<WorkerMessage> inbox_;
};

// A plan of one-step runs of the Poiseuille channel, job k with expected cost costs[k]; each
// has a lattice seed of its own, so that no two share a folder.
SweepPlan planOf(const fs::path& out, const std::vector<double>& costs) {
  std::error_code ec;
  fs::remove_all(out, ec);
  SweepPlan plan;
  plan.out = out;
  plan.studies.push_back({"fake.toml", "fake", "fake study", ""});
  for (std::size_t k = 0; k < costs.size(); ++k) {
    SweepJob j;
    j.study = "fake";
    j.variation = "v" + std::to_string(k);
    j.scene = RBCFLOW_SOURCE_DIR "/assets/scenes/poiseuille.toml";
    j.overrides = {"time.end=2e-5", "output.interval=0", "domain.lattice_seed=" + std::to_string(k + 1)};
    j.dir = out / "fake" / j.variation;
    EXPECT_TRUE(prepareSweepJob(j, true, ""));
    j.cost = costs[k];
    plan.jobs.push_back(std::move(j));
  }
  return plan;
}

SweepOptions optionsFor(const SweepPlan& plan) {
  SweepOptions o;
  o.out = plan.out.string();
  o.threads = 1;
  o.checkpoint_seconds = 0;
  return o;
}

json readJson(const fs::path& file) {
  std::ifstream f(file);
  return json::parse(f);
}

json variation(const json& sweep, const std::string& name) {
  for (const json& v : sweep["variations"])
    if (v["variation"] == name) return v;
  return json();
}

const fs::path kRoot = fs::path(RBCFLOW_TEST_BINARY_DIR) / "coordinator";

}  // namespace

// The costliest pending job goes to the first free rank (rank 0's own worker first, then the
// others in rank order); a rank that returns takes the next.
TEST(Coordinator, HandsOutTheCostliestJobFirst) {
  const SweepPlan plan = planOf(kRoot / "order", {1, 4, 2, 3});
  FakeRanks ranks(3);
  EXPECT_EQ(executeSweep(plan, optionsFor(plan), &ranks), kExitOk);
  // Job 1 (cost 4) ran on rank 0, job 3 (cost 3) went to rank 1 and job 2 to rank 2; job 0
  // went to whichever was free first: rank 0's own run takes milliseconds, the fake ranks
  // answer at the next poll, so either may win.
  ASSERT_GE(ranks.assigned.size(), 2u);
  EXPECT_EQ(ranks.assigned[0], std::make_pair(1, 3));
  EXPECT_EQ(ranks.assigned[1], std::make_pair(2, 2));
  EXPECT_TRUE(fs::is_regular_file(plan.jobs[1].dir / "diagnostics.h5"));
  const bool job0_remote = ranks.assigned.size() == 3 && ranks.assigned[2].second == 0;
  EXPECT_EQ(job0_remote, !fs::exists(plan.jobs[0].dir / "diagnostics.h5"));
  EXPECT_LE(ranks.assigned.size(), 3u);
  const json sweep = readJson(plan.out / "sweep.json");
  for (const char* v : {"v0", "v1", "v2", "v3"}) EXPECT_EQ(variation(sweep, v)["status"], "complete") << v;
  EXPECT_EQ(variation(sweep, "v3")["host"], "fake-1");
  EXPECT_EQ(ranks.stopped, (std::vector<int>{1, 2}));
}

// A rank silent for longer than --rank-timeout is given up: its job goes back to the queue and
// runs elsewhere, and the record says where it was lost; no message goes to the lost rank.
TEST(Coordinator, ALostRanksJobRunsElsewhere) {
  const SweepPlan plan = planOf(kRoot / "lost", {2, 1});
  FakeRanks ranks(2);
  ranks.silent = {1};
  SweepOptions o = optionsFor(plan);
  o.rank_timeout = 0.3;  // s: the test waits at least this long for the lost rank
  EXPECT_EQ(executeSweep(plan, o, &ranks), kExitOk);
  EXPECT_EQ(ranks.assigned, (std::vector<std::pair<int, int>>{{1, 1}}));
  EXPECT_TRUE(ranks.stopped.empty());
  const json v1 = variation(readJson(plan.out / "sweep.json"), "v1");
  EXPECT_EQ(v1["status"], "complete");
  EXPECT_EQ(v1["lost_on"], json::array({"fake-1 rank 1"}));
  EXPECT_TRUE(fs::is_regular_file(plan.jobs[1].dir / "diagnostics.h5"));  // run by rank 0
}

// Run again, a sweep skips what is complete and keeps a failed job failed, with its cause,
// unless --retry-failed asks for it again.
TEST(Coordinator, ASweepRunAgainKeepsFailuresUnlessRetried) {
  const SweepPlan plan = planOf(kRoot / "resume", {2, 1});
  {
    FakeRanks ranks(2);
    ranks.answer = [](int) { return json{{"status", "failed"}, {"cause", "boom"}, {"wall_seconds", 1.0}}; };
    EXPECT_EQ(executeSweep(plan, optionsFor(plan), &ranks), kExitNumerical);
    EXPECT_EQ(ranks.assigned, (std::vector<std::pair<int, int>>{{1, 1}}));
  }
  {
    FakeRanks ranks(2);
    EXPECT_EQ(executeSweep(plan, optionsFor(plan), &ranks), kExitNumerical);
    EXPECT_TRUE(ranks.assigned.empty());  // v0 complete in its folder, v1 failed before
    const json sweep = readJson(plan.out / "sweep.json");
    EXPECT_EQ(variation(sweep, "v0")["status"], "complete");
    EXPECT_EQ(variation(sweep, "v1")["status"], "failed");
    EXPECT_EQ(variation(sweep, "v1")["cause"], "boom");
  }
  {
    FakeRanks ranks(2);
    SweepOptions o = optionsFor(plan);
    o.retry_failed = true;
    EXPECT_EQ(executeSweep(plan, o, &ranks), kExitOk);
    // The only pending job goes to the first free worker, rank 0's own.
    EXPECT_TRUE(ranks.assigned.empty());
    EXPECT_EQ(variation(readJson(plan.out / "sweep.json"), "v1")["status"], "complete");
  }
}

// The typed reader names the file and the field of every mismatch.
TEST(SweepRecord, AWronglyTypedFieldIsNamed) {
  const fs::path dir = kRoot / "record";
  fs::create_directories(dir);
  auto refusal = [&](const std::string& text) {
    std::ofstream(dir / "sweep.json") << text;
    try {
      readSweepRecord(dir / "sweep.json");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string file = (dir / "sweep.json").string();
  EXPECT_EQ(refusal(R"({"studies": [], "variations": [{"study": 5}]})"),
            file + ": variations[0].study: is a number, expected a string");
  EXPECT_EQ(refusal(R"({"studies": [], "variations": [{"study": "a", "variation": "..", "dir": "x"}]})"),
            file + ": variations[0].variation: '..' is '..', which names a folder, not a run");
  EXPECT_EQ(refusal(R"({"studies": [], "variations": [{"study": "a", "variation": "b", "dir": "../../x"}]})"),
            file + ": variations[0].dir: '../../x' leaves the sweep folder");
  EXPECT_EQ(refusal(R"({"studies": [{"name": "a/b"}], "variations": []})"),
            file + ": studies[0].name: 'a/b' holds a '/'");
  EXPECT_EQ(refusal(R"({"studies": [], "variations": [{"study": "a", "variation": "b", "steps": -1}]})"),
            file + ": variations[0].steps: is -1, expected a whole number");
  EXPECT_EQ(refusal(R"({"studies": []})"), file + ": no studies or variations (not a sweep record)");
  EXPECT_EQ(refusal("{"), file + ": not JSON (" + [] {
              try {
                (void)json::parse("{");
              } catch (const std::exception& e) {
                return std::string(e.what());
              }
              return std::string();
            }() + ")");
  // A well-formed record reads into its fields.
  std::ofstream(dir / "sweep.json") << R"({"version": "v", "ranks": 2, "studies": [{"name": "s"}],
      "variations": [{"study": "s", "variation": "a", "replica": 1, "dir": "s/a/replica_1",
                      "status": "complete", "t": 4e-4, "steps": 10, "versions": [null, "x"]}]})";
  const SweepRecord r = readSweepRecord(dir / "sweep.json");
  EXPECT_EQ(r.ranks, 2);
  ASSERT_EQ(r.variations.size(), 1u);
  EXPECT_EQ(r.variations[0].replica, 1);
  EXPECT_EQ(r.variations[0].t, 4e-4);
  EXPECT_EQ(r.variations[0].steps, 10u);
  EXPECT_EQ(r.variations[0].versions, (std::vector<std::string>{"", "x"}));
}

// A sweep.json with a wrongly typed field: the report refuses the folder naming the file and
// the field (rbcflow report exits 2), and a sweep into it says so, keeps it aside and starts
// its record anew.
TEST(SweepRecord, AWronglyTypedRecordStopsTheReportAndIsReplacedByASweep) {
  const SweepPlan plan = planOf(kRoot / "bad_record", {1});
  fs::create_directories(plan.out);
  std::ofstream(plan.out / "sweep.json") << R"({"studies": [], "variations": [{"study": 5}]})";
  try {
    writeReport({{plan.out.string()}, (plan.out / "r.html").string()});
    ADD_FAILURE() << "the report accepted the record";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              (plan.out / "sweep.json").string() + ": variations[0].study: is a number, expected a string");
  }
  FakeRanks ranks(1);
  EXPECT_EQ(executeSweep(plan, optionsFor(plan), &ranks), kExitOk);
  EXPECT_EQ(readSweepRecord(plan.out / "sweep.json").variations.at(0).status, "complete");
  EXPECT_TRUE(fs::exists(plan.out / "sweep.json.unreadable"));  // kept aside, not lost
}
