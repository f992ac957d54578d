#pragma once
/// \file
/// Structure-of-arrays storage for identical spheres, holding exactly the fields a scene lists.

#include <cstddef>
#include <limits>
#include <span>
#include <tuple>
#include <utility>
#include <type_traits>

#include <Eigen/Core>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/store/fields.hpp"

namespace granlayer {

namespace detail {

template <class S, class Field>
using column_for = std::conditional_t<Field::components == 1, ArrayX<S>,
                                      Eigen::Matrix<S, Field::components, Eigen::Dynamic>>;

template <class... Ts>
constexpr bool all_distinct() {
  if constexpr (sizeof...(Ts) < 2) {
    return true;
  } else {
    return []<class First, class... Rest>(std::type_identity<First>, std::type_identity<Rest>...) {
      return (!std::is_same_v<First, Rest> && ...) && all_distinct<Rest...>();
    }(std::type_identity<Ts>{}...);
  }
}

}  // namespace detail

/// N identical spheres, one Eigen column per particle and field (`Fields...` are tags from
/// `granlayer::field`). `S` is the scalar type, float or double.
///
/// Only the listed fields are stored: `ParticleStore<double, field::Position, field::Velocity>`
/// has no spin array, and calling `angular_velocities()` on it does not compile. Column `i` of
/// every field belongs to particle `i`; `col(i)` gives a writable 3-vector without a copy, and
/// whole-field expressions vectorise.
template <class S, class... Fields>
class ParticleStore {
  static_assert(std::is_floating_point_v<S>, "ParticleStore: S must be float or double");
  static_assert(detail::all_distinct<Fields...>(), "ParticleStore: a field is listed twice");

 public:
  using scalar_type = S;

  /// True when the store holds field `F`.
  template <class F>
  static constexpr bool has = (std::is_same_v<F, Fields> || ...);

  /// Bytes each particle occupies across all fields.
  static constexpr std::size_t bytes_per_particle = ((Fields::components * sizeof(S)) + ... + 0);

  /// A store of `n` particles, every field zero.
  explicit ParticleStore(Index n = 0) { resize(n); }

  /// Number of particles.
  [[nodiscard]] Index size() const { return size_; }

  /// Changes the number of particles to `n`; the first min(n, size()) keep their values, new
  /// ones are zero.
  void resize(Index n) {
    require_in_range<Index>("n", n, 0, std::numeric_limits<Index>::max() / 8, "[0, 2^60)");
    std::apply([&](auto&... column) { (resize_column(column, n), ...); }, columns_);
    size_ = n;
  }

  /// Swaps every field of particles `i` and `j` (used to reorder particles for locality).
  void swap_particles(Index i, Index j) {
    std::apply([&](auto&... column) { (column.col(i).swap(column.col(j)), ...); }, columns_);
  }

  /// Particle k of this store becomes particle `source[k]` of `from`, every field, for k in
  /// [begin, end): a renumbering when `source` is a permutation. `from` is another store of the
  /// same size; disjoint ranges may be filled by different threads.
  void gather_from(const ParticleStore& from, std::span<const Index> source, Index begin,
                   Index end) {
    gather_columns(from, source, begin, end, std::index_sequence_for<Fields...>{});
  }

  /// All columns of field `F` (3 × N, or 1 × N for a scalar field). Several fields share a
  /// column type, so they are looked up by position in `Fields...`, not by type.
  template <class F>
    requires(has<F>)
  [[nodiscard]] detail::column_for<S, F>& get() {
    return std::get<index_of<F>()>(columns_);
  }
  template <class F>
    requires(has<F>)
  [[nodiscard]] const detail::column_for<S, F>& get() const {
    return std::get<index_of<F>()>(columns_);
  }

  [[nodiscard]] Matrix3X<S>& positions() requires(has<field::Position>) {
    return get<field::Position>();
  }
  [[nodiscard]] const Matrix3X<S>& positions() const requires(has<field::Position>) {
    return get<field::Position>();
  }
  [[nodiscard]] Matrix3X<S>& velocities() requires(has<field::Velocity>) {
    return get<field::Velocity>();
  }
  [[nodiscard]] const Matrix3X<S>& velocities() const requires(has<field::Velocity>) {
    return get<field::Velocity>();
  }
  [[nodiscard]] Matrix3X<S>& angular_velocities() requires(has<field::AngularVelocity>) {
    return get<field::AngularVelocity>();
  }
  [[nodiscard]] const Matrix3X<S>& angular_velocities() const
      requires(has<field::AngularVelocity>) {
    return get<field::AngularVelocity>();
  }
  [[nodiscard]] Matrix3X<S>& forces() requires(has<field::Force>) { return get<field::Force>(); }
  [[nodiscard]] const Matrix3X<S>& forces() const requires(has<field::Force>) {
    return get<field::Force>();
  }
  [[nodiscard]] Matrix3X<S>& torques() requires(has<field::Torque>) {
    return get<field::Torque>();
  }
  [[nodiscard]] const Matrix3X<S>& torques() const requires(has<field::Torque>) {
    return get<field::Torque>();
  }

 private:
  template <class F>
  static constexpr std::size_t index_of() {
    std::size_t index = 0;
    std::size_t found = 0;
    ((std::is_same_v<F, Fields> ? (found = index, ++index) : ++index), ...);
    return found;
  }

  template <std::size_t... Is>
  void gather_columns(const ParticleStore& from, std::span<const Index> source, Index begin,
                      Index end, std::index_sequence<Is...>) {
    (gather_column(std::get<Is>(columns_), std::get<Is>(from.columns_), source, begin, end), ...);
  }

  template <class Column>
  static void gather_column(Column& to, const Column& from, std::span<const Index> source,
                            Index begin, Index end) {
    for (Index k = begin; k < end; ++k) {
      to.col(k) = from.col(source[static_cast<std::size_t>(k)]);
    }
  }

  template <class Column>
  static void resize_column(Column& column, Index n) {
    const Index old = column.cols();
    column.conservativeResize(Eigen::NoChange, n);
    if (n > old) column.rightCols(n - old).setZero();
  }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp): every column.
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(size_);
    std::apply([&archive](auto&... columns) { archive(columns...); }, columns_);
  }

 private:
  Index size_ = 0;
  std::tuple<detail::column_for<S, Fields>...> columns_;
};

/// The store the event-driven engine needs: smooth hard spheres have no spin.
template <class S = double>
using HardSphereStore = ParticleStore<S, field::Position, field::Velocity>;

/// The store of the rough soft-sphere engine: positions, velocities, spins and the force and
/// torque accumulators.
template <class S = double>
using RoughSphereStore = ParticleStore<S, field::Position, field::Velocity, field::AngularVelocity,
                                       field::Force, field::Torque>;

/// The store of smooth soft spheres that do not rotate: positions, velocities and the force
/// accumulator, no spin.
template <class S = double>
using SoftSphereStore = ParticleStore<S, field::Position, field::Velocity, field::Force>;

}  // namespace granlayer
