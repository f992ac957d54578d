#pragma once
/// \file
/// Pair kicks for the time-stepped engine: the paper's global and local kicking
/// (forcing/random_kicks.hpp), paced by the clock instead of by collisions. Each step of length
/// dt owes rate × N × dt pair kicks; the whole ones are given and the fraction is carried to the
/// next step, so over any run the count is rate × N × elapsed time to within one kick. A pair
/// kick gives two spheres equal and opposite velocity changes, each component drawn from
/// N(0, kick²): total momentum is conserved to rounding, and on average a kick puts in
/// 3 kick² (per unit sphere mass).
///
/// `TimedKicks<GlobalKick>` draws the pair anywhere; `TimedKicks<LocalKick>` draws one sphere
/// anywhere and its partner among the spheres the engine lists as its neighbours. The pair
/// choice is the event-driven rule's own (`kick_one_pair`), with no colliding pair to leave out.
/// The engine decides where in the step the kicks fall (engine/time_stepped.hpp).
///
/// A model of StepForcing (forcing/concepts.hpp) on a KickContext that also has `dt()` (and
/// `for_each_neighbour` for local kicks).

#include <cmath>
#include <limits>
#include <string>

#include "granlayer/core/error.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/forcing/random_kicks.hpp"

namespace granlayer {

/// How hard and how often the pair kicks of a time-stepped run come.
struct TimedKickOptions {
  /// Standard deviation of each velocity component of a kick, > 0 (velocity units).
  double kick = 0.1;
  /// Pair kicks per unit time per sphere, > 0 (1/time). A layer of N spheres gets N × rate
  /// pair kicks per unit time, each sphere takes part in 2 × rate of them on average, and they
  /// put in 3 kick² × rate per sphere per unit time on average (energy per unit sphere mass).
  /// Per sphere, so that the same rate heats a larger layer alike. At most 1/dt (see
  /// validate_step).
  double rate = 1;

  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(kick, rate);
  }

  void validate() const {
    require_in_range("kick", kick, std::numeric_limits<double>::min(),
                     std::numeric_limits<double>::max(), "(0, inf)");
    require_in_range("kick_rate", rate, std::numeric_limits<double>::min(),
                     std::numeric_limits<double>::max(), "(0, inf)");
  }

  /// Refuses more than one pair kick per sphere per step of length `dt` on average
  /// (rate × dt > 1): kicks within one step all act on the same forces, so a finer rate is not
  /// resolved, and a far larger one would spend the run drawing kicks.
  void validate_step(double dt) const {
    if (!(rate * dt <= 1)) {
      throw ParameterError("kick_rate",
                           "granlayer: parameter 'kick_rate' = " + detail::format_value(rate) +
                               " gives " + detail::format_value(rate * dt) +
                               " pair kicks per sphere per time step of " +
                               detail::format_value(dt) + "; allowed: (0, 1/dt] = (0, " +
                               detail::format_value(1 / dt) +
                               "] (at most one pair kick per sphere and step)");
    }
  }
};

/// Pair kicks at a steady rate per unit time, pairs drawn by `Rule`: GlobalKick or LocalKick.
template <class Rule>
class TimedKicks {
 public:
  /// Local kicks need the engine to list each sphere's neighbours (`ctx.for_each_neighbour`).
  static constexpr bool draws_neighbours = requires { requires Rule::draws_neighbours; };

  TimedKicks() : TimedKicks(TimedKickOptions{}) {}
  explicit TimedKicks(TimedKickOptions options) : options_(options), rule_(rule_for(options)) {
    options_.validate();
  }

  [[nodiscard]] const TimedKickOptions& options() const { return options_; }
  /// Pair kicks given since the start.
  [[nodiscard]] Index kicks() const { return kicks_; }
  /// The fraction of a kick owed, [0, 1): rate × N × elapsed time = kicks() + credit().
  [[nodiscard]] double credit() const { return credit_; }

  /// Checks the scene once, before the first step: two spheres at least, and the rate against
  /// the engine's time step.
  template <class Context>
  void begin(Context& ctx) {
    if (ctx.size() < 2) {
      throw ParameterError("n", "granlayer: pair kicks need at least 2 spheres; the scene has " +
                                    std::to_string(ctx.size()));
    }
    options_.validate_step(double(ctx.dt()));
  }

  /// The kicks owed after one more step of length `dt`.
  template <class Context>
  void apply(Context& ctx, double /*time*/, double dt) {
    credit_ += options_.rate * double(ctx.size()) * dt;
    const double whole = std::floor(credit_);
    credit_ -= whole;
    for (auto k = static_cast<Index>(whole); k > 0; --k) rule_.kick_one_pair(ctx);
    kicks_ += static_cast<Index>(whole);
  }

  /// What a checkpoint keeps (checkpoint/state_archive.hpp): the options, the credit and the
  /// count. The rule holds nothing of its own beyond the kick size (and scratch), so it is
  /// rebuilt from the options.
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(options_, credit_, kicks_);
    if constexpr (Archive::reading) {
      options_.validate();
      rule_ = Rule(rule_for(options_));
    }
  }

 private:
  // The rule's own pacing (kicks per collision) is never used: only its pair choice and kick.
  static KickOptions rule_for(const TimedKickOptions& options) {
    return KickOptions{.kick = options.kick};
  }

  TimedKickOptions options_;
  Rule rule_;
  double credit_ = 0;  // kicks owed, a fraction below one between steps
  Index kicks_ = 0;
};

}  // namespace granlayer
