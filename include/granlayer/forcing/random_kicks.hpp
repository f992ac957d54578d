#pragma once
/// \file
/// Random driving by momentum-conserving pair kicks, the paper's "global" and "local" kicking:
/// after sphere–sphere collisions, a random pair of spheres other than the colliding pair gets
/// equal and opposite velocity kicks, each Cartesian component drawn from N(0, kick²). Global
/// kicks pick the pair anywhere; local kicks pick a sphere anywhere and its partner among its
/// neighbours. Total momentum is conserved exactly (to rounding), and only the two kicked
/// spheres' events are re-predicted.
///
/// These are the event-driven engine's forcings. The time-stepped engine gives the same kicks
/// at a rate per unit time instead: TimedKicks<GlobalKick> and TimedKicks<LocalKick>
/// (forcing/timed_kicks.hpp), which draw their pairs through kick_one_pair below.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/forcing/concepts.hpp"

namespace granlayer {

/// How hard and how often the pair kicks come.
struct KickOptions {
  /// Standard deviation of each velocity component of a kick, > 0 (velocity units).
  double kick = 0.1;
  /// Kicks per sphere–sphere collision, > 0: 1 is the paper's; 0.5 kicks after every second
  /// collision, 3 gives three kicks after each.
  double per_collision = 1;

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(kick, per_collision);
  }

  void validate() const {
    require_in_range("kick", kick, std::numeric_limits<double>::min(),
                     std::numeric_limits<double>::max(), "(0, inf)");
    require_in_range("kicks_per_collision", per_collision, 1e-9, 1e9, "[1e-9, 1e9]");
  }
};

namespace detail {

// What both kick rules share: the options, how many kicks are due, the kick itself, and the
// hooks they leave empty. Each rule adds after_pair_collision, which picks the pair.
class PairKicking {
 public:
  explicit PairKicking(KickOptions options) : options_(options) { options_.validate(); }

  [[nodiscard]] const KickOptions& options() const { return options_; }

  template <class Context>
  void begin(Context& ctx) {
    // A pair other than the colliding one.
    if (ctx.size() < 4) {
      throw ParameterError("n", "granlayer: pair kicks need at least 4 spheres; the scene has " +
                                    std::to_string(ctx.size()));
    }
  }
  template <class Context>
  void after_wall_collision(Context&, Index, int) {}

 protected:
  /// Kicks owed after one more collision (fractions carry over to the next).
  int due() {
    credit_ += options_.per_collision;
    const double whole = std::floor(credit_);
    credit_ -= whole;
    return static_cast<int>(whole);
  }

  template <class Context>
  void kick_pair(Context& ctx, Index a, Index b) {
    Random& random = ctx.random();
    const Vec3<double> dv(options_.kick * random.normal(), options_.kick * random.normal(),
                          options_.kick * random.normal());
    // Unequal masses share one impulse, so momentum stays conserved: each sphere takes the
    // share of dv an equal pair would, 2μ/m (exactly 1 for equal masses).
    const double m_a = mass_in(ctx, a), m_b = mass_in(ctx, b);
    ctx.kick(a, dv * (2 * m_b / (m_a + m_b)));
    ctx.kick(b, -dv * (2 * m_a / (m_a + m_b)));
  }

  /// A uniformly random sphere other than i and j (−1: no sphere; there must be one left).
  template <class Context>
  static Index other_than(Context& ctx, Index i, Index j) {
    const auto n = static_cast<std::uint64_t>(ctx.size());
    while (true) {
      const auto a = static_cast<Index>(ctx.random().below(n));
      if (a != i && a != j) return a;
    }
  }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(options_, credit_);
  }

 private:
  KickOptions options_;
  double credit_ = 0;  // kicks owed, a fraction below one between collisions
};

}  // namespace detail

/// Global kicking: the kicked pair is any two spheres other than the colliding pair.
class GlobalKick : public detail::PairKicking {
 public:
  GlobalKick() : PairKicking(KickOptions{}) {}
  explicit GlobalKick(KickOptions options) : PairKicking(options) {}

  template <class Context>
  void after_pair_collision(Context& ctx, Index i, Index j) {
    for (int k = due(); k > 0; --k) kick_one_pair(ctx, i, j);
  }

  /// One pair kick, to two spheres drawn uniformly among those other than i and j (−1: none
  /// left out). The time-stepped engine's TimedKicks calls it with none left out.
  template <class Context>
  void kick_one_pair(Context& ctx, Index i = -1, Index j = -1) {
    const Index a = other_than(ctx, i, j);
    Index b = a;
    while (b == a) b = other_than(ctx, i, j);
    kick_pair(ctx, a, b);
  }
};

/// Local kicking: one sphere anywhere (other than the colliding pair), its partner drawn
/// uniformly from its neighbours in the engine's neighbour structure (the adjacent cells with
/// cell lists, the shell list with neighbour lists), also other than the colliding pair.
class LocalKick : public detail::PairKicking {
 public:
  LocalKick() : PairKicking(KickOptions{}) {}
  explicit LocalKick(KickOptions options) : PairKicking(options) {}

  /// Partners come from the context's `for_each_neighbour`.
  static constexpr bool draws_neighbours = true;

  template <class Context>
  void after_pair_collision(Context& ctx, Index i, Index j) {
    for (int k = due(); k > 0; --k) kick_one_pair(ctx, i, j);
  }

  /// One pair kick: a sphere drawn uniformly among those other than i and j (−1: none left
  /// out), its partner uniformly among its neighbours other than i and j. The time-stepped
  /// engine's TimedKicks calls it with none left out.
  template <class Context>
  void kick_one_pair(Context& ctx, Index i = -1, Index j = -1) {
    // A sphere with no neighbour other than i and j is redrawn. Only a very dilute gas has
    // many such spheres; one with none at all is refused rather than looped over forever.
    for (int attempt = 0;; ++attempt) {
      if (attempt == max_attempts) {
        throw RuntimeError("granlayer: local kicks found no sphere with a neighbour in " +
                           std::to_string(max_attempts) + " draws; the gas is too dilute "
                           "for local kicking");
      }
      const Index a = other_than(ctx, i, j);
      near_.clear();
      ctx.for_each_neighbour(a, [&](Index b) {
        if (b != i && b != j) near_.push_back(b);
      });
      if (near_.empty()) continue;
      const Index b = near_[ctx.random().below(near_.size())];
      kick_pair(ctx, a, b);
      return;
    }
  }

 private:
  static constexpr int max_attempts = 10000;
  std::vector<Index> near_;  // scratch: the drawn sphere's eligible neighbours
};

}  // namespace granlayer
