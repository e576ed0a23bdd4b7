// Verlet lists from the cell grid agree with brute force, including the periodic wrap.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "solver/neighbor_list.hpp"

using namespace rbcflow;

namespace {

void expectMatchesBruteForce(bool periodic_x, bool periodic_y) {
  Box box;
  box.size = Vec2(3.0, 2.0);
  box.periodic[0] = periodic_x;
  box.periodic[1] = periodic_y;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0, 3.0), uy(0, 2.0);
  std::vector<Vec2> x(600);
  for (auto& p : x) p = Vec2(ux(rng), uy(rng));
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
  Box box;
  box.size = Vec2(0.8, 3.0);
  box.periodic[0] = true;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ux(0, 0.8), uy(0, 3.0);
  std::vector<Vec2> x(300);
  for (auto& p : x) p = Vec2(ux(rng), uy(rng));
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
