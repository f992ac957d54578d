#pragma once
// Benchmark scenes shared by the cell-grid and Ψ8 benchmarks: the paper's slab (H = 1.75σ) at a
// size N, filled either as the two-layer lattice at ρ = 0.75 or at random at ρ = 0.40 (random
// insertion cannot reach 0.5 in this slab).

#include <cstdint>
#include <map>

#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/geometry/slab.hpp"
#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/random_placement.hpp"

namespace bench {

using granlayer::Index;

template <class S>
struct Scene {
  granlayer::Slab<S> slab;
  granlayer::Matrix3X<S> positions;
};

struct Lattice {
  static constexpr double density = 0.75;
  template <class S>
  static granlayer::Matrix3X<S> place(const granlayer::Slab<S>& slab, Index n,
                                      granlayer::Random& random) {
    return granlayer::lattice_placement(slab, n, random);
  }
};

struct Disordered {
  static constexpr double density = 0.4;
  template <class S>
  static granlayer::Matrix3X<S> place(const granlayer::Slab<S>& slab, Index n,
                                      granlayer::Random& random) {
    return granlayer::random_placement(slab, n, random);
  }
};

// Built once per size and kept: random insertion of 65536 spheres takes longer than the timed
// loop, and repetitions must time the same configuration.
template <class S, class Start>
const Scene<S>& scene(Index n) {
  static std::map<Index, Scene<S>> cache;
  auto found = cache.find(n);
  if (found == cache.end()) {
    const auto slab = granlayer::square_slab_for_density<S>(n, Start::density);
    granlayer::Random random(2009, static_cast<std::uint64_t>(n));
    found = cache.emplace(n, Scene<S>{slab, Start::place(slab, n, random)}).first;
  }
  return found->second;
}

}  // namespace bench
