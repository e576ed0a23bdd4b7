#include "app/interactive/sim_worker.hpp"

#include <algorithm>
#include <exception>

#include <omp.h>

#include "solver/scene/scene_check.hpp"
#include "solver/scene/scene_parse.hpp"
#include "solver/scene/scene_write.hpp"

namespace rbcflow::app {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A refusal with one error about `key` ("" when it is not about one key).
CommandResult refused(const std::string& key, const std::string& reason) {
  CommandResult r;
  r.ok = false;
  r.errors.push_back({"", 0, 0, key, reason});
  return r;
}

// Blanks trimmed from both ends.
std::string trim(std::string_view s) {
  const std::size_t b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  return std::string(s.substr(b, s.find_last_not_of(" \t") - b + 1));
}

// Whether `v` holds the alternative of `type`.
bool holdsType(ParamType type, const ParamValue& v) {
  switch (type) {
    case ParamType::Double:
      return std::holds_alternative<double>(v);
    case ParamType::Int:
      return std::holds_alternative<std::int64_t>(v);
    case ParamType::Bool:
      return std::holds_alternative<bool>(v);
    case ParamType::String:
    case ParamType::Choice:
      return std::holds_alternative<std::string>(v);
    case ParamType::Vec2:
      return std::holds_alternative<Vec2>(v);
  }
  return false;
}

std::string joined(const std::vector<std::string>& keys) {
  std::string out;
  for (const std::string& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

}  // namespace

const char* workerStateName(WorkerState s) {
  switch (s) {
    case WorkerState::Paused:
      return "paused";
    case WorkerState::Running:
      return "running";
    case WorkerState::Failed:
      return "failed";
  }
  return "?";
}

SimWorker::SimWorker(SceneSpec spec, SimWorkerOptions options) : options_(options) {
  rebuild(std::move(spec), "started");
  publish();
  publish_seconds_ = 0;  // the share counts publishes while stepping, not the first (~20 ms)
  thread_ = std::thread([this] { loop(); });
}

SimWorker::~SimWorker() {
  {
    std::lock_guard lock(queue_m_);
    stop_ = true;
  }
  queue_cv_.notify_all();
  thread_.join();
}

std::future<CommandResult> SimWorker::run() {
  return post(Command(CommandKind::Run));
}
std::future<CommandResult> SimWorker::pause() {
  return post(Command(CommandKind::Pause));
}
std::future<CommandResult> SimWorker::step() {
  return post(Command(CommandKind::Step));
}
std::future<CommandResult> SimWorker::reset() {
  return post(Command(CommandKind::Reset));
}
std::future<CommandResult> SimWorker::set(const std::string& assignment) {
  return set(std::vector<std::string>{assignment});
}
std::future<CommandResult> SimWorker::set(std::vector<std::string> assignments) {
  Command c(CommandKind::SetText);
  c.assignments = std::move(assignments);
  return post(std::move(c));
}
std::future<CommandResult> SimWorker::set(const std::string& key, const ParamValue& value) {
  Command c(CommandKind::SetValue);
  c.key = key;
  c.value = value;
  return post(std::move(c));
}

std::future<CommandResult> SimWorker::post(Command c) {
  std::future<CommandResult> f = c.done.get_future();
  {
    std::lock_guard lock(queue_m_);
    queue_.push_back(std::move(c));
  }
  queue_cv_.notify_all();
  return f;
}

std::shared_ptr<const Published> SimWorker::latest() const {
  std::lock_guard lock(mail_m_);
  return mail_;
}

std::shared_ptr<const Published> SimWorker::waitUntil(
    const std::function<bool(const Published&)>& pred, std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mail_m_);
  mail_cv_.wait_for(lock, timeout, [&] { return pred(*mail_); });
  return mail_;
}

std::shared_ptr<const Published> SimWorker::waitFor(std::uint64_t seq,
                                                    std::chrono::milliseconds timeout) const {
  return waitUntil([seq](const Published& p) { return p.sequence >= seq; }, timeout);
}

// The worker: commands between steps (all that are queued, in order, then one publish that
// shows them, then their results), else one step while running, else sleep until a command.
void SimWorker::loop() {
  // The thread count is a per-thread OpenMP setting: set it on the thread that steps.
  if (options_.threads > 0) omp_set_num_threads(options_.threads);
  while (true) {
    std::deque<Command> batch;
    {
      std::unique_lock lock(queue_m_);
      if (state_ != WorkerState::Running)
        queue_cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) break;
      batch.swap(queue_);
    }
    if (!batch.empty()) {
      std::vector<CommandResult> results;
      for (Command& c : batch) {
        try {
          results.push_back(apply(c));
        } catch (const std::exception& e) {
          results.push_back(refused("", e.what()));  // a Simulation that could not be built
        }
      }
      publish();
      for (std::size_t i = 0; i < batch.size(); ++i) {
        results[i].sequence = sequence_;
        batch[i].done.set_value(std::move(results[i]));
      }
      continue;
    }
    // One step; a failure is published at once, other steps when the interval (stretched to
    // keep within the cost budget) has passed.
    advance();
    const double wait =
        options_.publish_interval <= 0
            ? 0.0
            : std::max(options_.publish_interval, last_publish_cost_ / options_.max_publish_share);
    if (state_ == WorkerState::Failed || secondsSince(last_publish_) >= wait) publish();
  }
  // Commands nobody will apply are answered, not dropped.
  std::lock_guard lock(queue_m_);
  for (Command& c : queue_)
    c.done.set_value(refused("", "the worker stopped before applying the command"));
}

CommandResult SimWorker::apply(Command& c) {
  switch (c.kind) {
    case CommandKind::Run:
      if (state_ == WorkerState::Failed)
        return refused("", "the simulation failed (" + sim_->failure()->message() +
                               "): reset or edit the scene first");
      state_ = WorkerState::Running;
      return {};
    case CommandKind::Pause:
      if (state_ == WorkerState::Running) state_ = WorkerState::Paused;
      return {};
    case CommandKind::Step: {
      if (state_ == WorkerState::Failed)
        return refused("", "the simulation failed (" + sim_->failure()->message() +
                               "): reset or edit the scene first");
      state_ = WorkerState::Paused;
      advance();
      return {};
    }
    case CommandKind::Reset: {
      CommandResult r;
      rebuild(*spec_, "reset");
      r.rebuilt = true;
      return r;
    }
    case CommandKind::SetText:
    case CommandKind::SetValue:
      return edit(c);
  }
  return {};
}

// One timed step. A failed health check moves to Failed with the failure as the event; the
// Simulation keeps the failed state and its last good one.
void SimWorker::advance() {
  const Clock::time_point t0 = Clock::now();
  const bool ok = sim_->step();
  step_seconds_ += secondsSince(t0);
  ++steps_since_publish_;
  if (!ok) {
    state_ = WorkerState::Failed;
    event_ = "diverged: " + sim_->failure()->message();
  }
}

// A scene edit: the value through the table (via the --set parser for text), the element
// index against the scene, then the whole edited scene through the scene checks; only an edit
// that passes all of them is applied, in place when every changed key is live-editable.
CommandResult SimWorker::edit(const Command& c) {
  const std::shared_ptr<const SceneSpec> current = spec_;  // alive while spec_ is replaced
  const SceneSpec& now = *current;

  // The key paths: each must name a table key, and an existing element of an array.
  std::vector<std::string> keys;
  if (c.kind == CommandKind::SetText) {
    if (c.assignments.empty()) return refused("", "no assignment given");
    for (const std::string& a : c.assignments) {
      const std::size_t eq = a.find('=');
      if (eq == std::string::npos || trim(a.substr(0, eq)).empty())
        return refused("", "expected key.path=value, got '" + a + "'");
      keys.push_back(trim(a.substr(0, eq)));
    }
  } else {
    keys.push_back(c.key);
  }
  std::vector<std::string> element_keys;
  const ParamInfo* p = nullptr;  // the key's entry, for a typed value (SetValue: one key)
  std::size_t element = 0;
  for (const std::string& key : keys) {
    const ElementPath path = splitElementPath(key);
    p = findSceneParam(path.key);
    if (!p) {
      const std::string near = suggestScenePath(key);
      return refused(key, "unknown key" + (near.empty() ? "" : "; did you mean " + near + "?"));
    }
    element = path.index.value_or(0);
    if (!p->array().empty()) {
      const std::size_t n = paramElements(*p, now);
      if (!path.index) return refused(key, "name an element, e.g. " + p->elementKey(0));
      if (element >= n)
        return refused(key, "the scene has " + std::to_string(n) + " " + p->array() + "; " +
                                p->elementKey(element) + " does not exist");
    } else if (path.index) {
      return refused(key, p->key + " is not an array element");
    }
    element_keys.push_back(p->elementKey(element));
  }

  SceneSpec edited;
  if (c.kind == CommandKind::SetText) {
    // Exactly as rbcflow run --set: the resolved scene re-parsed with the overrides.
    ParseResult r = parseSceneString(writeSceneToml(now), now.source_file, c.assignments);
    if (!r.ok()) {
      CommandResult out;
      out.ok = false;
      out.errors = std::move(r.errors);
      return out;
    }
    edited = std::move(*r.spec);
  } else {
    const std::string& element_key = element_keys.front();
    if (!holdsType(p->type, c.value)) return refused(element_key, "expected " + expectedText(*p));
    if (const auto bad = checkParamValue(*p, c.value)) return refused(element_key, *bad);
    edited = now;
    p->set(edited, element, c.value);
  }
  // Errors point into the scene file the user loaded; the edited key no longer comes from it.
  edited.source_file = now.source_file;
  edited.positions = now.positions;
  for (const std::string& k : element_keys) edited.positions.erase(k);

  CommandResult out;
  out.errors = checkScene(edited);
  if (!out.errors.empty()) {
    out.ok = false;
    return out;
  }
  // What the edit needs, by the table's edit policy: in place, a new Simulation that continues
  // from the current state (as a restart does), or a new one from t = 0. A failed simulation
  // has no state worth continuing and always starts again.
  const SceneDiff diff = sceneDiff(now, edited);
  if (diff.empty()) {
    event_ = joined(element_keys) + " unchanged";
    return out;
  }
  const EditPolicy need = state_ == WorkerState::Failed ? EditPolicy::Fixed : diff.strictest();
  if (need == EditPolicy::Live) {
    sim_->applyLiveParameters(edited);
    spec_ = std::make_shared<const SceneSpec>(std::move(edited));
    fingerprint_ = sceneFingerprint(writeSceneToml(*spec_));
    event_ = diff.keys() + " applied in place at step " + std::to_string(sim_->stepCount());
    return out;
  }
  if (need == EditPolicy::Rebuild) {
    auto next = std::make_unique<Simulation>(edited);  // sim_ stays as it was if this throws
    next->restore(sim_->dynamicState());
    sim_ = std::move(next);
    spec_ = std::make_shared<const SceneSpec>(std::move(edited));
    fingerprint_ = sceneFingerprint(writeSceneToml(*spec_));
    event_ = diff.keys() + " changed; rebuilt, continuing at step " + std::to_string(sim_->stepCount());
    out.continued = true;
    return out;
  }
  rebuild(std::move(edited), diff.keys() + " changed");
  out.rebuilt = true;
  return out;
}

// A fresh Simulation from `spec` (reseeded, t = 0); a failed worker becomes paused.
void SimWorker::rebuild(SceneSpec spec, const std::string& why) {
  sim_ = std::make_unique<Simulation>(spec);  // sim_ stays as it was if this throws
  spec_ = std::make_shared<const SceneSpec>(std::move(spec));
  fingerprint_ = sceneFingerprint(writeSceneToml(*spec_));
  ++build_;
  if (state_ == WorkerState::Failed) state_ = WorkerState::Paused;
  event_ = why + (build_ > 1 ? "; rebuilt, t = 0" : "");
}

// Snapshot and status into a new value, then one pointer swap under the mailbox lock.
void SimWorker::publish() {
  const Clock::time_point t0 = Clock::now();
  auto pub = std::make_shared<Published>();
  pub->sequence = sequence_ + 1;
  pub->build = build_;
  pub->state = state_;
  pub->frame = takeSnapshot(*sim_, fingerprint_);
  pub->scene = spec_;
  for (const Cell& c : sim_->cells()) pub->cell_params.push_back(c.params);
  pub->dt = sim_->nextDt();
  pub->dt_limit = sim_->nextDtLimit();
  const double elapsed = sequence_ > 0 ? secondsSince(last_publish_) : 0.0;
  pub->steps_per_second = elapsed > 0 ? steps_since_publish_ / elapsed : 0.0;
  if (state_ == WorkerState::Failed) pub->failure = sim_->failure();
  pub->event = event_;
  last_publish_cost_ = secondsSince(t0);
  publish_seconds_ += last_publish_cost_;
  const double total = step_seconds_ + publish_seconds_;
  pub->publish_share = total > 0 ? publish_seconds_ / total : 0.0;
  {
    std::lock_guard lock(mail_m_);
    mail_ = std::move(pub);
    ++sequence_;
  }
  mail_cv_.notify_all();
  steps_since_publish_ = 0;
  last_publish_ = Clock::now();
}

}  // namespace rbcflow::app
