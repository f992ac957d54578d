#pragma once
// What the event-driven tests share: both neighbour schemes as policy sets (every test runs
// both: they must give the same physics), and a thermal start from a lattice.
#include <cstdint>
#include <utility>

#include "granlayer/engine/event_driven.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/velocities.hpp"

namespace granlayer::testing {

struct CellPolicies : HardSpherePolicies {
  using neighbors = CellCrossing;
};
struct ListPolicies : HardSpherePolicies {
  using neighbors = ShellLists;
};

/// N spheres on `g`'s lattice with Maxwellian velocities at kT/m = `temperature` (m = 1), from
/// `seed`, with the scene's plates and body force (the policies' defaults unless given). The
/// engine's own generator keeps its default seed: only forcings draw from it.
template <class Policies, class G>
EventDrivenEngine<G, Policies> thermal_start(const G& g, Index n, std::uint64_t seed,
                                             typename Policies::collision rule = {},
                                             EventDrivenOptions options = {},
                                             double temperature = 1.0,
                                             typename Policies::plates plates = {},
                                             typename Policies::body_force body_force = {},
                                             typename Policies::probe probe = {}) {
  Random random(seed);
  const Matrix3X<double> r = lattice_placement(g, n, random);
  Matrix3X<double> v(3, n);
  thermal_velocities(v, temperature, random);
  return EventDrivenEngine<G, Policies>({.geometry = g,
                                         .positions = r,
                                         .velocities = v,
                                         .collision = rule,
                                         .options = options,
                                         .plates = plates,
                                         .body_force = body_force,
                                         .probe = std::move(probe)});
}

}  // namespace granlayer::testing
