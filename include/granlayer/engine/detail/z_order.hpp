#pragma once
/// \file
/// Z (Morton) order of points in a box: points close in space come close in the order, so
/// storing particles in it puts neighbours on nearby cache lines.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "granlayer/core/types.hpp"

namespace granlayer::detail {

/// The indices of `positions` (inside the box, coordinates >= 0) in Z order on a grid of
/// `cell`; ties keep the given order.
inline std::vector<Index> z_order(const Matrix3X<double>& positions, double cell) {
  auto spread = [](std::uint64_t x) {  // 21 bits → every third bit
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffULL;
    x = (x | x << 16) & 0x1f0000ff0000ffULL;
    x = (x | x << 8) & 0x100f00f00f00f00fULL;
    x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
    x = (x | x << 2) & 0x1249249249249249ULL;
    return x;
  };
  const Index n = positions.cols();
  std::vector<std::uint64_t> key(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) {
    const Vec3<double> p = positions.col(i) / cell;
    key[std::size_t(i)] = spread(std::uint64_t(p.x())) | spread(std::uint64_t(p.y())) << 1 |
                          spread(std::uint64_t(p.z())) << 2;
  }
  std::vector<Index> order(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) order[std::size_t(i)] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](Index a, Index b) { return key[std::size_t(a)] < key[std::size_t(b)]; });
  return order;
}

}  // namespace granlayer::detail
