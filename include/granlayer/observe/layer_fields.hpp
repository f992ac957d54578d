#pragma once
/// \file
/// Maps of the layer in the x–y plane, sampled from snapshots: number density, horizontal
/// granular temperature and local square order, binned as the paper's maps are.

#include <cmath>
#include <algorithm>
#include <complex>
#include <limits>
#include <vector>

#include "granlayer/core/types.hpp"
#include "granlayer/observe/xy_bins.hpp"

namespace granlayer {

/// Accumulates snapshots into x–y bins. The temperature of a bin is ⟨(v_x² + v_y²)/2⟩ per unit
/// mass over the spheres seen in it, with each snapshot's centre-of-mass velocity removed.
template <class S = double>
class LayerFields {
 public:
  /// One bin over a unit square: fields a checkpoint is read into.
  LayerFields() : LayerFields(XYBins<S>(1, 1, 1)) {}
  explicit LayerFields(const XYBins<S>& bins)
      : bins_(bins),
        count_(std::size_t(bins.count())),
        energy_(std::size_t(bins.count())),
        order_(std::size_t(bins.count())) {}

  /// Adds one snapshot; `psi8`, if not empty, holds each sphere's complex ψ8_i (Psi8Meter's
  /// per-sphere values), binned as |mean ψ8| per bin.
  void sample(const Matrix3X<S>& positions, const Matrix3X<S>& velocities,
              const std::vector<std::complex<double>>& psi8 = {}) {
    const Index n = positions.cols();
    const Vec3<S> mean = n > 0 ? Vec3<S>(velocities.rowwise().mean()) : Vec3<S>::Zero();
    for (Index i = 0; i < n; ++i) {
      const auto bin = std::size_t(bins_.bin_of(positions(0, i), positions(1, i)));
      const S vx = velocities(0, i) - mean.x();
      const S vy = velocities(1, i) - mean.y();
      count_[bin] += 1;
      energy_[bin] += (vx * vx + vy * vy) / 2;
      if (!psi8.empty()) order_[bin] += psi8[std::size_t(i)];
    }
    ++samples_;
  }

  /// Starts a new averaging window.
  void reset() {
    std::fill(count_.begin(), count_.end(), 0.0);
    std::fill(energy_.begin(), energy_.end(), S(0));
    std::fill(order_.begin(), order_.end(), std::complex<double>(0));
    samples_ = 0;
  }

  [[nodiscard]] const XYBins<S>& bins() const { return bins_; }
  [[nodiscard]] Index samples() const { return samples_; }
  /// Mean number of spheres per unit area in `bin`.
  [[nodiscard]] S number_density(Index bin) const {
    return samples_ > 0 ? S(count_[std::size_t(bin)] / double(samples_)) / bins_.bin_area()
                        : S(0);
  }
  /// Horizontal temperature in `bin` (length²/time²); NaN where no sphere was ever seen.
  [[nodiscard]] S temperature_horizontal(Index bin) const {
    const double seen = count_[std::size_t(bin)];
    return seen > 0 ? S(energy_[std::size_t(bin)] / seen) : std::numeric_limits<S>::quiet_NaN();
  }
  /// |mean ψ8| of the spheres seen in `bin`; NaN where none was seen.
  [[nodiscard]] double order(Index bin) const {
    const double seen = count_[std::size_t(bin)];
    return seen > 0 ? std::abs(order_[std::size_t(bin)]) / seen
                    : std::numeric_limits<double>::quiet_NaN();
  }
  /// Spheres seen in `bin` over all snapshots.
  [[nodiscard]] double visits(Index bin) const { return count_[std::size_t(bin)]; }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(bins_, count_, energy_, order_, samples_);
  }

 private:
  XYBins<S> bins_;
  std::vector<double> count_;
  std::vector<S> energy_;
  std::vector<std::complex<double>> order_;
  Index samples_ = 0;
};

}  // namespace granlayer
