// The interactive worker (app/interactive/sim_worker.hpp): commands at step boundaries, the mailbox, live
// edits in place, geometric edits as rebuilds, refused edits, divergence and shutdown.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <numbers>

#include "app/interactive/sim_worker.hpp"
#include "solver/model/membrane.hpp"
#include "tests/test_scenes.hpp"

using namespace rbcflow;
using namespace rbcflow::app;
using namespace std::chrono_literals;

namespace {

// Long enough for a loaded machine; a passing test never waits this long.
constexpr auto kTimeout = 20s;

using test::drivenCell;

// The published value a command's result points at.
std::shared_ptr<const Published> shown(const SimWorker& w, const CommandResult& r) {
  auto p = w.waitFor(r.sequence, kTimeout);
  EXPECT_GE(p->sequence, r.sequence);
  return p;
}

std::shared_ptr<const Published> untilStep(const SimWorker& w, std::uint64_t step) {
  auto p = w.waitUntil([step](const Published& q) { return q.frame.step >= step; }, kTimeout);
  EXPECT_GE(p->frame.step, step);
  return p;
}

Vec2 meanNode(const FrameSnapshot& f, std::size_t cell) {
  Vec2 sum(0, 0);
  for (const Vec2& x : f.membranes[cell].x) sum += x;
  return sum / static_cast<double>(f.membranes[cell].x.size());
}

bool namesKey(const CommandResult& r, const std::string& key) {
  for (const SceneError& e : r.errors)
    if (e.key == key) return true;
  return false;
}

}  // namespace

TEST(Worker, StartsPausedWithTheInitialStatePublished) {
  SimWorker w(drivenCell());
  const auto p = w.latest();
  ASSERT_TRUE(p);
  EXPECT_EQ(p->sequence, 1u);
  EXPECT_EQ(p->build, 1u);
  EXPECT_EQ(p->state, WorkerState::Paused);
  EXPECT_EQ(p->frame.step, 0u);
  EXPECT_EQ(p->frame.t, 0.0);
  EXPECT_EQ(p->frame.membranes.size(), 1u);
  EXPECT_GT(p->dt, 0.0);
  EXPECT_FALSE(p->failure);
}

// Single steps count one each; a pause stops stepping before the next command runs (the step
// after it lands exactly one further); reset goes back to step 0 and t = 0.
TEST(Worker, PauseRunSingleStepAndResetControlTheStepCount) {
  SimWorker w(drivenCell());
  for (std::uint64_t k = 1; k <= 3; ++k) {
    const auto p = shown(w, w.step().get());
    EXPECT_EQ(p->frame.step, k);
    EXPECT_EQ(p->state, WorkerState::Paused);
  }
  ASSERT_TRUE(w.run().get().ok);
  const auto running = untilStep(w, 8);
  EXPECT_EQ(running->state, WorkerState::Running);
  const auto paused = shown(w, w.pause().get());
  EXPECT_EQ(paused->state, WorkerState::Paused);
  EXPECT_EQ(w.latest()->frame.step, paused->frame.step);
  const auto one = shown(w, w.step().get());
  EXPECT_EQ(one->frame.step, paused->frame.step + 1);

  const CommandResult r = w.reset().get();
  EXPECT_TRUE(r.ok);
  EXPECT_TRUE(r.rebuilt);
  const auto reset = shown(w, r);
  EXPECT_EQ(reset->frame.step, 0u);
  EXPECT_EQ(reset->frame.t, 0.0);
  EXPECT_EQ(reset->build, 2u);
  EXPECT_EQ(reset->state, WorkerState::Paused);
}

// A reset while running publishes t = 0 before the next step and keeps running.
TEST(Worker, ResetWhileRunningRestartsFromTimeZeroAndKeepsRunning) {
  SimWorker w(drivenCell());
  ASSERT_TRUE(w.run().get().ok);
  untilStep(w, 5);
  const auto reset = shown(w, w.reset().get());
  EXPECT_EQ(reset->build, 2u);
  EXPECT_EQ(reset->frame.step, 0u);
  EXPECT_EQ(reset->state, WorkerState::Running);
  const auto again =
      w.waitUntil([](const Published& p) { return p.build == 2 && p.frame.step >= 3; }, kTimeout);
  EXPECT_GE(again->frame.step, 3u);
}

// Publishing after every step: the reader may skip values (latest wins) but never sees one out
// of order, and each is a whole step (its diagnostics agree with its step and time).
TEST(Worker, SnapshotsArriveInOrderAndWhole) {
  SimWorker w(drivenCell(), {0.0, 1.0});
  ASSERT_TRUE(w.run().get().ok);
  auto last = w.latest();
  for (int k = 0; k < 20; ++k) {
    const std::uint64_t seq = last->sequence;
    const auto p = w.waitFor(seq + 1, kTimeout);
    ASSERT_GT(p->sequence, seq);
    EXPECT_GT(p->frame.step, last->frame.step);
    EXPECT_GT(p->frame.t, last->frame.t);
    EXPECT_EQ(p->frame.global.step, p->frame.step);
    EXPECT_EQ(p->frame.global.t, p->frame.t);
    EXPECT_EQ(p->frame.x.size(), last->frame.x.size());
    last = p;
  }
  EXPECT_GT(last->steps_per_second, 0.0);
}

// K_b while paused: applied in place, same step and state, and the bending energy of the same
// shape doubles with K_b (E_b = 1/2 K_b sum tan^2, paper Eq. 2; only rounding differs).
TEST(Worker, LiveEditAppliesInPlaceAtTheStepBoundary) {
  SimWorker w(drivenCell());
  for (int k = 0; k < 3; ++k) w.step().get();
  const auto before = w.latest();
  const CommandResult r = w.set("cells[0].bending_stiffness=1e-9").get();
  ASSERT_TRUE(r.ok) << (r.errors.empty() ? "" : r.errors[0].format());
  EXPECT_FALSE(r.rebuilt);
  const auto after = shown(w, r);
  EXPECT_EQ(after->build, 1u);
  EXPECT_EQ(after->frame.step, before->frame.step);
  EXPECT_EQ(after->scene->cells[0].k_b, 1e-9);
  EXPECT_EQ(after->cell_params[0].k_b, 1e-9);
  EXPECT_NEAR(after->frame.cells[0].energy.bend / before->frame.cells[0].energy.bend, 2.0, 1e-12);
  EXPECT_NE(after->frame.scene_fingerprint, before->frame.scene_fingerprint);
  EXPECT_EQ(after->frame.x, before->frame.x);
}

// Typed edits while running: the next published value carries them, time goes on.
TEST(Worker, LiveEditWhileRunningShowsInTheNextSnapshot) {
  SimWorker w(drivenCell());
  ASSERT_TRUE(w.run().get().ok);
  const auto early = untilStep(w, 3);
  const CommandResult a = w.set("cells[0].stretching_stiffness", 1e-7).get();
  const CommandResult b = w.set("drive.body_force", Vec2(1e4, 0)).get();
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_FALSE(a.rebuilt || b.rebuilt);
  const auto p = shown(w, b);
  EXPECT_EQ(p->build, 1u);
  EXPECT_GE(p->frame.step, early->frame.step);
  EXPECT_EQ(p->cell_params[0].k_l, 1e-7);
  EXPECT_EQ(p->scene->body_force, Vec2(1e4, 0));
  const auto later = untilStep(w, p->frame.step + 3);
  EXPECT_EQ(later->build, 1u);
  EXPECT_EQ(later->state, WorkerState::Running);
}

// A rebuild key (the sound-speed factor: it changes c0 and the EOS, not the particles) builds a
// new Simulation and restores the state into it, as a restart from a checkpoint does: the step,
// time and positions go on, the run stays the same run (build 1), and the next step is bitwise
// the step of a Simulation of the edited scene restored from the same state.
TEST(Worker, RebuildEditContinuesTheRunLikeARestart) {
  const SceneSpec scene = drivenCell();
  SimWorker w(scene);
  for (int k = 0; k < 3; ++k) w.step().get();
  const auto before = w.latest();
  const CommandResult r = w.set("sph.sound_speed_factor=25").get();
  ASSERT_TRUE(r.ok) << (r.errors.empty() ? "" : r.errors[0].format());
  EXPECT_TRUE(r.continued);
  EXPECT_FALSE(r.rebuilt);
  const auto after = shown(w, r);
  EXPECT_EQ(after->build, 1u);
  EXPECT_EQ(after->frame.step, 3u);
  EXPECT_EQ(after->frame.t, before->frame.t);
  EXPECT_EQ(after->frame.x, before->frame.x);
  EXPECT_NE(after->event.find("continuing at step 3"), std::string::npos) << after->event;
  const auto stepped = shown(w, w.step().get());

  Simulation reference(scene);
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(reference.step());
  SceneSpec edited = scene;
  edited.sound_speed_factor = 25;
  Simulation restarted(edited);
  restarted.restore(reference.dynamicState());
  ASSERT_TRUE(restarted.step());
  EXPECT_EQ(stepped->frame.x, restarted.particles().x);
  EXPECT_EQ(stepped->frame.step, 4u);
}

// Moving the centre reseeds: t = 0, step 0, and the ring's mean node moved by the set amount
// (the same rest shape, translated; 1e-12 m is rounding on 5e-6 m coordinates).
TEST(Worker, GeometricEditRebuildsAtTimeZero) {
  SimWorker w(drivenCell());
  const Vec2 start = meanNode(w.latest()->frame, 0);
  for (int k = 0; k < 3; ++k) w.step().get();
  const CommandResult r = w.set("cells[0].center=[5.5e-6, 3.5e-6]").get();
  ASSERT_TRUE(r.ok) << (r.errors.empty() ? "" : r.errors[0].format());
  EXPECT_TRUE(r.rebuilt);
  const auto p = shown(w, r);
  EXPECT_EQ(p->build, 2u);
  EXPECT_EQ(p->frame.step, 0u);
  EXPECT_EQ(p->frame.t, 0.0);
  EXPECT_NE(p->event.find("rebuilt"), std::string::npos);
  const Vec2 moved = meanNode(p->frame, 0) - start;
  EXPECT_NEAR(moved.x(), 0.5e-6, 1e-12);
  EXPECT_NEAR(moved.y(), 0.0, 1e-12);

  // A larger radius: a ring of perimeter 2 pi r_c (its springs start near rest length: within
  // 1e-8 m, 0.1 %, far below the 0.3 um the old radius would give).
  const CommandResult bigger = w.set("cells[0].radius", 2.0e-6).get();
  ASSERT_TRUE(bigger.ok) << (bigger.errors.empty() ? "" : bigger.errors[0].format());
  const auto q = shown(w, bigger);
  EXPECT_EQ(q->build, 3u);
  EXPECT_EQ(q->scene->cells[0].radius, 2.0e-6);
  const auto& ring = q->frame.membranes[0].x;
  EXPECT_NEAR(ringPerimeter(ring.data(), ring.size()), 2 * std::numbers::pi * 2.0e-6, 1e-8);
  // And the rebuilt scene steps.
  EXPECT_EQ(shown(w, w.step().get())->frame.step, 1u);
}

// Refused edits leave everything as it was and name the key.
TEST(Worker, RefusedEditChangesNothingAndNamesTheKey) {
  SimWorker w(drivenCell());
  w.step().get();
  const auto before = w.latest();
  const auto expectRefused = [&](const CommandResult& r, const std::string& key) {
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(namesKey(r, key)) << (r.errors.empty() ? "no error" : r.errors[0].format());
    const auto p = shown(w, r);
    EXPECT_EQ(p->build, 1u);
    EXPECT_EQ(p->frame.step, before->frame.step);
    EXPECT_EQ(p->frame.scene_fingerprint, before->frame.scene_fingerprint);
    EXPECT_EQ(p->scene->cells[0].radius, 1.95e-6);
    EXPECT_EQ(p->scene->cells[0].center, Vec2(5e-6, 3.5e-6));
  };
  expectRefused(w.set("cells[0].radius=-1e-6").get(), "cells[0].radius");  // table range
  expectRefused(w.set("cells[0].bending_stiffness", -1.0).get(), "cells[0].bending_stiffness");
  expectRefused(w.set("cells[0].center=[5e-6, 2.5e-6]").get(), "cells[0].center");    // wall
  expectRefused(w.set("cells[0].radius", std::int64_t{2}).get(), "cells[0].radius");  // type
  expectRefused(w.set("cells[1].radius=1e-6").get(), "cells[1].radius");  // no such cell
  const CommandResult typo = w.set("cells[0].raduis=1e-6").get();
  expectRefused(typo, "cells[0].raduis");
  EXPECT_NE(typo.errors[0].reason.find("cells[0].radius"), std::string::npos);
}

// A density threshold below what the starting flow produces (as in test_cli.cpp) fails the first
// health check: the worker stops with the failure, refuses to run, and a reset or an edit of the
// threshold rebuilds a scene that runs again.
TEST(Worker, DivergencePausesWithTheFailureAndResetRunsAgain) {
  SceneSpec s = drivenCell();
  s.max_density_deviation = 1e-12;
  s.check_interval = 1;
  SimWorker w(s);
  ASSERT_TRUE(w.run().get().ok);
  const auto failed =
      w.waitUntil([](const Published& p) { return p.state == WorkerState::Failed; }, kTimeout);
  ASSERT_EQ(failed->state, WorkerState::Failed) << workerStateName(failed->state);
  ASSERT_TRUE(failed->failure);
  EXPECT_EQ(failed->failure->reason, "density deviation");
  EXPECT_EQ(failed->event, "diverged: " + failed->failure->message());
  EXPECT_FALSE(w.run().get().ok);
  const CommandResult step = w.step().get();
  EXPECT_FALSE(step.ok);
  EXPECT_EQ(shown(w, step)->frame.step, failed->frame.step);

  const auto reset = shown(w, w.reset().get());
  EXPECT_EQ(reset->state, WorkerState::Paused);
  EXPECT_FALSE(reset->failure);
  EXPECT_EQ(reset->frame.step, 0u);

  // A rebuild key after the reset: a new Simulation continues the reset state (step 0).
  const CommandResult relax = w.set("health.max_density_deviation=0.05").get();
  ASSERT_TRUE(relax.ok);
  EXPECT_TRUE(relax.continued);
  EXPECT_EQ(shown(w, relax)->frame.step, 0u);
  ASSERT_TRUE(w.run().get().ok);
  const auto again = untilStep(w, 5);
  EXPECT_EQ(again->state, WorkerState::Running);
  EXPECT_FALSE(again->failure);
}

// The destructor stops a worker stepping flat out, and answers commands it did not apply.
TEST(Worker, DestructorStopsARunningWorkerAndAnswersPendingCommands) {
  std::future<CommandResult> pending;
  {
    SimWorker w(drivenCell(), {0.0, 1.0});
    w.run().get();
    untilStep(w, 2);
    for (int k = 0; k < 5; ++k) pending = w.step();
  }
  EXPECT_NO_THROW(pending.get());
}

// Publishing at the default options is spaced by the interval (no more publishes than the
// elapsed wall time allows, plus the one the run command makes), and costs a few percent of the
// worker's time (measured by the worker itself: wall time in publish() over wall time in step()
// plus publish(); 1-2 % seen, the budget being 2 %; 5 % leaves room for a publish preempted on a
// loaded machine). Publishing after every step costs 25-35 % here and is printed for comparison.
TEST(Worker, PublishingIsSpacedAndCostsAFewPercentOfStepping) {
  double share[2];
  const double interval[2] = {SimWorkerOptions{}.publish_interval, 0.0};
  for (int k = 0; k < 2; ++k) {
    SimWorker w(drivenCell(), {interval[k], SimWorkerOptions{}.max_publish_share});
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t first = shown(w, w.run().get())->sequence;
    const auto p = untilStep(w, 1000);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    share[k] = p->publish_share;
    std::cout << "publish interval " << interval[k] << " s: publish share " << share[k] << ", "
              << p->steps_per_second << " steps/s, " << p->sequence - first << " publishes in "
              << p->frame.step << " steps, " << wall << " s\n";
    if (k == 0) {
      EXPECT_LE(p->sequence - first, wall / interval[k] + 1);
    }
  }
  EXPECT_LT(share[0], 0.05);
  EXPECT_GT(share[1], share[0]);
}
