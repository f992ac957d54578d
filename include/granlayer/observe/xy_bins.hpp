#pragma once
/// \file
/// A regular grid of bins over the periodic x–y plane, for maps of density, temperature and
/// energy input, and profiles along a straight line through such a map.

#include <cmath>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/geometry/periodic_axis.hpp"

namespace granlayer {

/// `nx` × `ny` bins covering [0, lx) × [0, ly); positions outside fold in periodically.
template <class S = double>
class XYBins {
 public:
  /// Bins no longer than `max_bin_size` (length) on a box of sides `lx` × `ly`.
  XYBins(S lx, S ly, S max_bin_size) : lx_(lx), ly_(ly) {
    require_positive("lx", lx);
    require_positive("ly", ly);
    require_positive("bin_size", max_bin_size);
    require_in_range("bin_size", max_bin_size, S(0), std::min(lx, ly),
                     "(0, min(lx, ly)] (length units)");
    // Counted in floating point first: a tiny bin would overflow the product of the counts.
    const S nx = std::ceil(lx / max_bin_size);
    const S ny = std::ceil(ly / max_bin_size);
    if (!(nx * ny <= S(most_bins))) {
      throw ParameterError("bin_size", "granlayer: parameter 'bin_size' = " +
                                           detail::format_value(max_bin_size) + " makes " +
                                           detail::format_value(nx) + " x " +
                                           detail::format_value(ny) +
                                           " bins; allowed: at most 2^26 bins, a bin size of "
                                           "at least about sqrt(lx ly / 2^26) = " +
                                           detail::format_value(std::sqrt(lx * ly / S(most_bins))));
    }
    nx_ = Index(nx);
    ny_ = Index(ny);
  }

  /// The most bins a grid has (a map of doubles of 512 MiB).
  static constexpr Index most_bins = Index(1) << 26;

  [[nodiscard]] Index nx() const { return nx_; }
  [[nodiscard]] Index ny() const { return ny_; }
  [[nodiscard]] Index count() const { return nx_ * ny_; }
  [[nodiscard]] S bin_width_x() const { return lx_ / S(nx_); }
  [[nodiscard]] S bin_width_y() const { return ly_ / S(ny_); }
  [[nodiscard]] S bin_area() const { return bin_width_x() * bin_width_y(); }

  /// Flat index (ix + nx·iy) of the bin holding (x, y).
  [[nodiscard]] Index bin_of(S x, S y) const {
    Index ix = Index(detail::fold_into_box(x, lx_) / lx_ * S(nx_));
    Index iy = Index(detail::fold_into_box(y, ly_) / ly_ * S(ny_));
    if (ix >= nx_) ix = nx_ - 1;  // a coordinate a rounding below lx
    if (iy >= ny_) iy = ny_ - 1;
    return ix + nx_ * iy;
  }
  /// Centre of bin `bin`.
  [[nodiscard]] Vec2<S> center(Index bin) const {
    return {(S(bin % nx_) + S(0.5)) * bin_width_x(), (S(bin / nx_) + S(0.5)) * bin_width_y()};
  }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(lx_, ly_, nx_, ny_);
  }

 private:
  S lx_;
  S ly_;
  Index nx_ = 1;
  Index ny_ = 1;
};

/// One point of a profile: distance along the line from its start, and the value there.
template <class S>
struct ProfilePoint {
  S distance;
  S value;
};

/// `samples` equally spaced values along the segment from `start` to `end` (which may cross the
/// periodic boundary), each the value of the bin holding the point: `value_of(bin)`.
template <class S, class F>
std::vector<ProfilePoint<S>> profile_along_line(const XYBins<S>& bins, const Vec2<S>& start,
                                                const Vec2<S>& end, Index samples, F&& value_of) {
  require_in_range<Index>("samples", samples, 2, Index(1) << 24, "[2, 2^24]");
  std::vector<ProfilePoint<S>> profile;
  profile.reserve(static_cast<std::size_t>(samples));
  const Vec2<S> step = (end - start) / S(samples - 1);
  for (Index k = 0; k < samples; ++k) {
    const Vec2<S> p = start + S(k) * step;
    profile.push_back({S(k) * step.norm(), S(value_of(bins.bin_of(p.x(), p.y())))});
  }
  return profile;
}

}  // namespace granlayer
