// Verlet lists from the cell grid agree with brute force, including the periodic wrap; so do the
// cluster pairs of the fluid pair passes, each pair exactly once.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "solver/step/cluster_pairs.hpp"
#include "solver/step/neighbor_list.hpp"

using namespace rbcflow;

namespace {

Box makeBox(Vec2 size, bool periodic_x, bool periodic_y) {
  Box box;
  box.size = size;
  box.periodic[0] = periodic_x;
  box.periodic[1] = periodic_y;
  return box;
}

// n points scattered uniformly over the box.
std::vector<Vec2> scatter(const Box& box, std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0, box.size.x()), uy(0, box.size.y());
  std::vector<Vec2> x(n);
  for (auto& p : x) p = Vec2(ux(rng), uy(rng));
  return x;
}

void expectMatchesBruteForce(bool periodic_x, bool periodic_y) {
  const Box box = makeBox(Vec2(3.0, 2.0), periodic_x, periodic_y);
  const std::vector<Vec2> x = scatter(box, 600, 7);
  const std::size_t n_fluid = 500;  // the last 100 act as walls
  const double r = 0.35;
  NeighborList nl;
  nl.build(x, n_fluid, box, r);
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::set<std::uint32_t> expect, got(nl.nbr().begin() + nl.begin(i), nl.nbr().begin() + nl.end(i));
    for (std::size_t j = 0; j < x.size(); ++j) {
      if (j == i || (i >= n_fluid && j >= n_fluid)) continue;
      if (box.separation(x[i], x[j]).norm() < r) expect.insert(static_cast<std::uint32_t>(j));
    }
    ASSERT_EQ(got, expect) << "particle " << i;
    ASSERT_EQ(got.size(), nl.end(i) - nl.begin(i)) << "duplicates in list of " << i;
    // walls sit at the end of every list
    for (std::uint32_t k = nl.begin(i); k < nl.end(i); ++k)
      EXPECT_EQ(nl.nbr()[k] >= n_fluid, k >= nl.wallBegin(i));
  }
}

}  // namespace

TEST(NeighborList, MatchesBruteForceWithoutPeriodicity) { expectMatchesBruteForce(false, false); }
TEST(NeighborList, MatchesBruteForceAcrossPeriodicX) { expectMatchesBruteForce(true, false); }
TEST(NeighborList, MatchesBruteForceAcrossBothPeriodicAxes) { expectMatchesBruteForce(true, true); }

// A periodic axis only twice the list radius long has two grid cells; each neighbour must still
// be listed once.
TEST(NeighborList, PeriodicAxisOfTwoCellsListsEachNeighbourOnce) {
  const Box box = makeBox(Vec2(0.8, 3.0), true, false);
  const std::vector<Vec2> x = scatter(box, 300, 9);
  NeighborList nl;
  nl.build(x, x.size(), box, 0.39);
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::set<std::uint32_t> got(nl.nbr().begin() + nl.begin(i), nl.nbr().begin() + nl.end(i));
    ASSERT_EQ(got.size(), nl.end(i) - nl.begin(i)) << "duplicates in list of " << i;
    std::size_t expect = 0;
    for (std::size_t j = 0; j < x.size(); ++j)
      expect += j != i && box.separation(x[i], x[j]).norm() < 0.39;
    ASSERT_EQ(got.size(), expect) << i;
  }
}

TEST(NeighborList, RebuildsOnlyAfterHalfTheSkin) {
  Box box;
  box.size = Vec2(1, 1);
  std::vector<Vec2> x = {Vec2(0.2, 0.2), Vec2(0.5, 0.5)};
  NeighborList nl;
  nl.build(x, 2, box, 0.3);
  x[0].x() += 0.049;
  EXPECT_FALSE(nl.needsRebuild(x, box, 0.1));
  x[0].x() += 0.002;
  EXPECT_TRUE(nl.needsRebuild(x, box, 0.1));
}

// Particles [n_full, n_fluid) list only particles below n_full and walls; the rest as before.
TEST(NeighborList, FluidBeyondTheFullRangeListsOnlyItAndTheWalls) {
  const Box box = makeBox(Vec2(3.0, 2.0), true, false);
  const std::vector<Vec2> x = scatter(box, 600, 11);
  const std::size_t n_full = 50, n_fluid = 500;
  const double r = 0.35;
  NeighborList nl;
  nl.build(x, n_fluid, box, r, n_full);
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::set<std::uint32_t> expect, got(nl.nbr().begin() + nl.begin(i), nl.nbr().begin() + nl.end(i));
    for (std::size_t j = 0; j < x.size(); ++j) {
      if (j == i || (i >= n_fluid && j >= n_fluid)) continue;
      if (i >= n_full && i < n_fluid && j >= n_full && j < n_fluid) continue;
      if (box.separation(x[i], x[j]).norm() < r) expect.insert(static_cast<std::uint32_t>(j));
    }
    ASSERT_EQ(got, expect) << "particle " << i;
  }
}

namespace {

// Every pair of fluid particles within r_list appears in exactly one lane of one cluster pair,
// and the lane's separation (relative positions plus the pair's offset) is the minimum-image
// one; no lane pairs padding, a particle with itself, or a pair counted before.
void expectClusterPairsMatchBruteForce(Vec2 size, bool periodic_x, bool periodic_y, double r,
                                       std::size_t n) {
  const Box box = makeBox(size, periodic_x, periodic_y);
  const std::vector<Vec2> x = scatter(box, n + 40, 5);  // the last 40 act as walls
  const double spacing = std::sqrt(size.x() * size.y() / n), unit = 0.5 * r;
  ClusterPairs cl;
  cl.build(x, n, box, r, spacing, unit);
  constexpr std::size_t M = ClusterPairs::kM;
  // Each slot once, each particle in one slot.
  std::vector<int> seen(n, 0);
  for (std::size_t s = 0; s < cl.slots(); ++s)
    if (cl.particle()[s] != ClusterPairs::kEmpty) {
      ASSERT_LT(cl.particle()[s], n);
      ++seen[cl.particle()[s]];
      EXPECT_EQ(cl.slotOf()[cl.particle()[s]], s);
    }
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i], 1) << i;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> lanes;
  for (std::size_t ci = 0; ci < cl.clusters(); ++ci)
    for (std::size_t k = cl.pairBegin(ci); k < cl.pairBegin(ci + 1); ++k) {
      const std::uint32_t cj = cl.pairJ()[k];
      const Vec2 off(cl.pairOffsetX()[k], cl.pairOffsetY()[k]);
      for (std::size_t b = 0; b < M; ++b)
        for (std::size_t a = 0; a < M; ++a) {
          const std::uint32_t i = cl.particle()[M * ci + b], j = cl.particle()[M * cj + a];
          if (i == ClusterPairs::kEmpty || j == ClusterPairs::kEmpty) continue;
          if (k == cl.ownPair(ci) && a <= b) continue;  // the lanes the passes mask
          // r_ij from the lane: (x_i - ref_i) - (x_j - ref_j) - offset, minimum image inside
          // each cluster as the passes take it.
          const Vec2 di = box.separation(x[i], cl.ref()[ci]), dj = box.separation(x[j], cl.ref()[cj]);
          const Vec2 rij = di - dj - unit * off;
          const Vec2 expect = box.separation(x[i], x[j]);
          // A lane beyond the list radius pairs nothing (the kernel is zero there): another
          // periodic image of the same clusters, or a corner of the two clusters.
          if (rij.norm() >= r * (1 + 1e-6)) continue;
          // The offset is stored in single precision.
          EXPECT_NEAR((rij - expect).norm(), 0.0, 1e-6 * r) << i << " " << j;
          ++lanes[{std::min(i, j), std::max(i, j)}];
        }
    }
  std::size_t expected_pairs = 0;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j)
      if (box.separation(x[i], x[j]).norm() < r) {
        ++expected_pairs;
        const auto it = lanes.find({i, j});
        ASSERT_TRUE(it != lanes.end()) << "pair " << i << " " << j << " missing";
        ASSERT_EQ(it->second, 1) << "pair " << i << " " << j << " counted twice";
      }
  EXPECT_EQ(lanes.size(), expected_pairs);
  // Every slot a chunk writes is covered: the chunks' windows hold both sides of their pairs.
  for (std::size_t c = 0; c < cl.chunks(); ++c)
    for (std::size_t ci = cl.chunkBegin(c); ci < cl.chunkBegin(c + 1); ++ci)
      for (std::size_t k = cl.pairBegin(ci); k < cl.pairBegin(ci + 1); ++k) {
        const std::size_t off = cl.windowSlot(c, cl.pairJ()[k]) - cl.bufferOffset(c);
        ASSERT_LT(off, M * cl.windowLength(c));
      }
}

}  // namespace

TEST(ClusterPairs, MatchBruteForceWithoutPeriodicity) {
  expectClusterPairsMatchBruteForce(Vec2(3.0, 2.0), false, false, 0.35, 500);
}
TEST(ClusterPairs, MatchBruteForceAcrossPeriodicX) {
  expectClusterPairsMatchBruteForce(Vec2(3.0, 2.0), true, false, 0.35, 500);
}
TEST(ClusterPairs, MatchBruteForceAcrossBothPeriodicAxes) {
  expectClusterPairsMatchBruteForce(Vec2(3.0, 2.0), true, true, 0.35, 500);
}
// A box only twice the list radius across: a cluster pair can need two periodic images, and a
// cluster meets its own image.
TEST(ClusterPairs, MatchBruteForceInABoxTwiceTheListRadius) {
  expectClusterPairsMatchBruteForce(Vec2(0.8, 0.8), true, true, 0.4, 120);
}
