#pragma once
/// \file
/// The paper's hot wall: a sphere that hits a plate gets a random kick in the x–y plane; the
/// kick is remembered, and the next sphere to hit a plate gets the opposite one (the opposite
/// impulse, in a mixture).
///
/// Collisions conserve momentum and the plates act along z only, so the in-plane momentum is
/// its initial value plus the kick still owed: exactly zero or one kick away from it, never
/// drifting (a test checks the equality).

#include <limits>
#include <string>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/forcing/concepts.hpp"
#include "granlayer/forcing/random_kicks.hpp"

namespace granlayer {

/// The hot wall as an event-driven forcing (EventForcing): in-plane kicks at plate collisions,
/// in pairs of opposite kicks (see the file comment). It acts only where there are plates (Slab).
class HotWall {
 public:
  HotWall() : HotWall(KickOptions{}) {}
  /// `options.kick`: standard deviation of each in-plane component, > 0. The hot wall kicks at
  /// every plate collision, so `options.per_collision` must be left at 1.
  explicit HotWall(KickOptions options) : kick_(options.kick) {
    require_in_range("kick", kick_, std::numeric_limits<double>::min(),
                     std::numeric_limits<double>::max(), "(0, inf)");
    if (options.per_collision != 1) {
      throw ParameterError("kicks_per_collision",
                           "granlayer: parameter 'kicks_per_collision' = " +
                               detail::format_value(options.per_collision) +
                               " does not apply to the hot wall, which kicks at every plate "
                               "collision; allowed: 1");
    }
  }

  template <class Context>
  void after_pair_collision(Context&, Index, Index) {}

  template <class Context>
  void after_wall_collision(Context& ctx, Index i, int) {
    if (owed_) {
      ctx.kick(i, pending_ / mass_in(ctx, i));
      owed_ = false;
      return;
    }
    const Vec3<double> dv(kick_ * ctx.random().normal(), kick_ * ctx.random().normal(), 0);
    ctx.kick(i, dv);
    pending_ = -dv * mass_in(ctx, i);
    owed_ = true;
  }

  [[nodiscard]] double kick() const { return kick_; }
  /// The impulse the next plate collision will give (zero if none is owed): the opposite of
  /// the last kick's, m Δv, so that a mixture's momentum is conserved too.
  [[nodiscard]] Vec3<double> owed_kick() const { return owed_ ? pending_ : Vec3<double>::Zero(); }

 public:
  /// What a checkpoint keeps (checkpoint/state_archive.hpp).
  template <class Archive>
  void visit_state(Archive& archive) {
    archive(kick_, owed_, pending_);
  }

 private:
  double kick_;
  bool owed_ = false;
  Vec3<double> pending_ = Vec3<double>::Zero();
};

}  // namespace granlayer
