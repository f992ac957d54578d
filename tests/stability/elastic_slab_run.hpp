#pragma once
// A long elastic slab run checked against what rounding alone may change: shared by the
// stability suite (2·10⁷ collisions) and the long suite (10⁸).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "granlayer/engine/event_driven.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"

namespace stability {

using namespace granlayer;

inline constexpr double epsilon = std::numeric_limits<double>::epsilon();

/// Largest relative change of the kinetic energy that rounding explains after `collisions`
/// elastic collisions among `n` spheres.
///
/// A collision changes the pair's energy by the rounding of the contact normal (|n̂|² is off 1
/// by a few ulps) and of the velocity updates: about ε/2 of the pair's energy on average. That
/// error has a sign: dividing by the rounded √|r|² leaves |n̂|² above 1 more often than below
/// (by ε/4 on average for random contacts), and the drift measured in an elastic slab is linear
/// in the collision count at ≈ 0.4 ε of the pair energy per collision. So the honest bound is
/// linear, not a random walk: 4ε of the pair's energy per collision, eight times the error's
/// mean size. A colliding pair carries
/// 7/3 of the mean energy per sphere (3.5 T: collisions favour fast approach, ⟨g²⟩ = 8T, not
/// 6T), and summing the energy afresh, twice, rounds by at most N ε.
inline double energy_rounding_bound(std::int64_t collisions, Index n) {
  return 4 * epsilon * double(collisions) * (7.0 / 3.0) / double(n) + double(n) * epsilon;
}

/// Σ v summed in extended precision, so that comparing two momenta measures the dynamics'
/// rounding and not the summation's.
inline Vec3<double> summed_momentum(const Matrix3X<double>& velocities) {
  long double sum[3] = {0, 0, 0};
  for (Index i = 0; i < velocities.cols(); ++i) {
    for (int a = 0; a < 3; ++a) sum[a] += velocities(a, i);
  }
  return {double(sum[0]), double(sum[1]), double(sum[2])};
}

/// Runs `collisions` elastic collisions of 1000 spheres in the slab at ρ = 0.8, rebasing the
/// clock every `rebase_interval` events, and checks energy, in-plane momentum, overlaps, the
/// engine's invariants and the elapsed time against rounding bounds.
inline void check_long_elastic_slab_run(std::int64_t collisions, std::int64_t rebase_interval) {
  constexpr Index n = 1000;
  const Slab<> slab = square_slab_for_density<double>(n, 0.8);
  Random random(27);
  const Matrix3X<double> start = lattice_placement(slab, n, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, 1.0, random);
  // A common in-plane drift is a Galilean boost (flat plates, periodic x and y): it changes no
  // collision, and the centre of mass then moves at P/N for good, so its displacement measures
  // the elapsed time without the engine's clock.
  v.colwise() += Vec3<double>(0.3, 0.2, 0);
  EventDrivenEngine<Slab<>> engine({.geometry = slab,
                                    .positions = start,
                                    .velocities = v,
                                    .options = {.rebase_interval = rebase_interval}});
  const double e0 = engine.kinetic_energy();
  const Vec3<double> p0 = summed_momentum(engine.velocities());
  const double speed = std::sqrt(2 * e0 / double(n));  // rms speed

  // Σ_i of the unwrapped in-plane displacements. Samples are eight collisions per sphere
  // apart, 0.3 time units at this density: a sphere would need 25 times the rms speed to cover
  // half the box between two of them and be unwrapped wrongly.
  Vec2<double> displacement = Vec2<double>::Zero();
  Matrix3X<double> previous = engine.positions();
  std::int64_t samples = 0;
  while (engine.counts().collisions < collisions) {
    engine.run_collisions(std::min<std::int64_t>(4 * n, collisions - engine.counts().collisions));
    const Matrix3X<double> now = engine.positions();
    for (int a = 0; a < 2; ++a) {
      const double length = slab.lengths()[a];
      Eigen::ArrayXd step = (now.row(a) - previous.row(a)).transpose().array();
      step -= length * (step / length).round();
      displacement[a] += step.sum();
    }
    previous = now;
    ++samples;
  }
  REQUIRE(engine.counts().collisions == collisions);

  const double energy_change = engine.kinetic_energy() / e0 - 1;
  const double energy_bound = energy_rounding_bound(collisions, n);
  INFO("relative energy change " << energy_change << ", bound " << energy_bound);
  CHECK(std::abs(energy_change) <= energy_bound);

  // Momentum: each collision rounds v_i + Δv and v_j − Δv, half an ulp each with no preferred
  // sign (nothing like the |n̂|² bias enters), so the error is a random walk of steps below
  // ε times the speed; five standard deviations of it.
  const Vec3<double> p_change = summed_momentum(engine.velocities()) - p0;
  const double momentum_bound = 5 * std::sqrt(double(collisions)) * epsilon * speed;
  INFO("momentum change " << p_change.x() << ", " << p_change.y() << "; bound "
                           << momentum_bound);
  CHECK(std::abs(p_change.x()) <= momentum_bound);
  CHECK(std::abs(p_change.y()) <= momentum_bound);

  CHECK(engine.largest_overlap() < 1e-9);
  CHECK_NOTHROW(engine.check_invariants());

  // Elapsed time from the centre of mass: Σ_i Δx_i = P_x t. Every update of a coordinate rounds
  // by at most ε (|x| + σ) ≤ ε (L + σ): two spheres per event, all of them at each rebase, and
  // two readings per sample; the clock's offset rounds by ε t at each rebase. Worst case, added
  // up linearly; the momentum's random walk shifts the centre of mass by far less.
  const double t = engine.time();
  const double events = double(engine.counts().events());
  const double rebases = std::floor(events / double(rebase_interval));
  const double updates = 2 * events + double(n) * (rebases + 2 * double(samples));
  for (int a = 0; a < 2; ++a) {
    const double expected = p0[a] * t;
    const double reach = slab.lengths()[a] + slab.diameter;
    const double bound = epsilon * reach * updates / std::abs(expected) + epsilon * rebases;
    INFO("axis " << a << ": Σ displacement " << displacement[a] << ", P t " << expected
                 << ", relative difference " << displacement[a] / expected - 1 << ", bound " << bound);
    CHECK(std::abs(displacement[a] / expected - 1) <= bound);
  }
}

}  // namespace stability
