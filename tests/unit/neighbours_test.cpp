// The Verlet list must never miss a contact: compare the engine's contacts
// with a brute-force O(N²) search while grains move, rebuild and collide.
#include <gtest/gtest.h>

#include <set>
#include <utility>

#include "core/engine.hpp"
#include "core/rng.hpp"

using namespace jamlab::core;

namespace {
/// Brute-force set of overlapping pairs (storage indices, i < j).
std::set<std::pair<std::size_t, std::size_t>> brute_force_pairs(const GrainState& s) {
  std::set<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const double d = norm(s.position[j] - s.position[i]);
      if (d < s.radius[i] + s.radius[j]) out.insert({i, j});
    }
  return out;
}

/// Polydisperse grains (R from 4 to 6 mm) on a jittered lattice of spacing
/// 12.5 mm (so none overlap at the start) with random velocities, in a closed box.
std::vector<GrainSpec> cloud(int n, std::uint64_t seed) {
  const CounterRng rng(seed, RngPurpose::Perturbation);
  std::vector<GrainSpec> g;
  for (int k = 0; k < n; ++k) {
    const auto w = rng.words(0, k, 0);
    const auto u = rng.words(0, k, 1);
    GrainSpec s;
    s.radius = 0.004 + 0.002 * CounterRng::to_unit(u.w[0]);
    const double a = 0.0125, j = 0.0002;
    s.position = {a * (0.5 + k % 8) + j * (CounterRng::to_unit(w.w[0]) - 0.5),
                  a * (0.5 + (k / 8) % 8) + j * (CounterRng::to_unit(w.w[1]) - 0.5),
                  a * (0.5 + k / 64) + j * (CounterRng::to_unit(w.w[2]) - 0.5)};
    s.velocity = {CounterRng::to_unit(u.w[1]) - 0.5, CounterRng::to_unit(u.w[2]) - 0.5,
                  CounterRng::to_unit(u.w[3]) - 0.5};
    g.push_back(s);
  }
  return g;
}
}  // namespace

TEST(Neighbours, ContactsMatchBruteForceThroughRebuilds) {
  Scene sc;
  sc.law.friction = 0.3;
  sc.walls = {Wall::floor(0.0), Wall::plane({0, 0, 0}, {1, 0, 0}), Wall::plane({0.1, 0, 0}, {-1, 0, 0}),
              Wall::plane({0, 0, 0}, {0, 1, 0}), Wall::plane({0, 0.1, 0}, {0, -1, 0})};
  Engine e(sc, cloud(400, 5));
  std::int64_t checked = 0;
  for (int round = 0; round < 24; ++round) {
    e.step(250);
    const auto expect = brute_force_pairs(e.grains());
    std::set<std::pair<std::size_t, std::size_t>> got;
    for (const auto& c : e.contacts())
      if (c.j >= 0) got.insert({c.i, static_cast<std::size_t>(c.j)});
    ASSERT_EQ(got, expect) << "after " << e.step_count() << " steps";
    // A spring exists only on a touching pair: history is reset when a
    // contact opens, including across list rebuilds.
    for (const auto& sp : e.checkpoint().pair_springs) {
      const auto pr = std::make_pair(*e.index_of(sp.id_a), *e.index_of(sp.id_b));
      ASSERT_TRUE(expect.count(pr)) << "stale spring on open pair " << sp.id_a << "-" << sp.id_b
                                    << " after " << e.step_count() << " steps";
    }
    checked += static_cast<std::int64_t>(expect.size());
  }
  EXPECT_GT(checked, 100);  // the scene really had contacts to check
  EXPECT_GT(e.diagnostics().list_builds, 3);  // and the list was rebuilt
}
