#pragma once
/// \file
/// Number density across the gap of a slab, per species: how the spheres of each size fill the
/// height between the plates. A sphere of diameter d can only put its centre in
/// [d/2, H − d/2], so in a mixture the small spheres reach closer to the plates, and the layers
/// of a dense layer sit at heights that depend on size.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/species_labels.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/slab.hpp"

namespace granlayer {

/// Accumulates snapshots of the centres' heights into bins over [0, H], one row per species.
class GapProfile {
 public:
  /// `bins` bins (in [1, 1e6]) across the gap of `slab`, for `species` species (in [1, 1e4]).
  GapProfile(const Slab<double>& slab, Index bins, int species = 1)
      : height_(slab.height), area_(slab.lx * slab.ly), bins_(bins), species_(species) {
    slab.validate();
    require_in_range<Index>("bins", bins, 1, 1000000, "[1, 1e6]");
    require_in_range("species", species, 1, 10000, "[1, 1e4]");
    counts_.assign(std::size_t(bins) * std::size_t(species), 0);
  }

  /// Adds one snapshot of `positions` (3 × N); sphere i belongs to species `species[i]`, or all
  /// to species 0 when `species` is empty. Heights outside [0, H] (by rounding) go to the
  /// nearest bin. Throws ParameterError naming "species" for a label list of the wrong length
  /// or a label out of range.
  void add(const Matrix3X<double>& positions, const std::vector<int>& species = {}) {
    const Index n = positions.cols();
    if (!species.empty() && species.size() != std::size_t(n)) {
      throw ParameterError("species", "granlayer: 'species' has " +
                                          std::to_string(species.size()) +
                                          " labels; it must be empty or have one per sphere (" +
                                          std::to_string(n) + ")");
    }
    require_species_labels(species, std::size_t(species_));
    const double per_height = double(bins_) / height_;
    for (Index i = 0; i < n; ++i) {
      const int k = species.empty() ? 0 : species[std::size_t(i)];
      const double at = std::floor(positions(2, i) * per_height);
      const Index bin = at < 0 ? 0 : at >= double(bins_) ? bins_ - 1 : Index(at);
      ++counts_[std::size_t(k) * std::size_t(bins_) + std::size_t(bin)];
    }
    ++snapshots_;
  }

  /// Mean number of species-k centres per unit volume in `bin` (0 … bins − 1), over the
  /// snapshots added: ∫ density dz over the gap is N_k / (lx ly). 0 before any snapshot.
  [[nodiscard]] double density(int k, Index bin) const {
    if (snapshots_ == 0) return 0;
    const double volume = area_ * height_ / double(bins_);
    return double(counts_[std::size_t(k) * std::size_t(bins_) + std::size_t(bin)]) /
           (double(snapshots_) * volume);
  }

  /// The height of the middle of `bin`.
  [[nodiscard]] double height_of(Index bin) const { return (double(bin) + 0.5) * height_ / double(bins_); }
  [[nodiscard]] Index bins() const { return bins_; }
  [[nodiscard]] int species() const { return species_; }
  [[nodiscard]] std::int64_t snapshots() const { return snapshots_; }

  /// Starts a new averaging window.
  void reset() {
    std::fill(counts_.begin(), counts_.end(), 0);
    snapshots_ = 0;
  }

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(height_, area_, bins_, species_, counts_, snapshots_);
  }

 private:
  double height_, area_;
  Index bins_;
  int species_;
  std::vector<std::int64_t> counts_;  // species-major: counts_[k × bins + bin]
  std::int64_t snapshots_ = 0;
};

}  // namespace granlayer
