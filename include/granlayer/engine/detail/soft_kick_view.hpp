#pragma once
/// \file
/// The soft-sphere engine's view for its forcing (a KickContext, forcing/concepts.hpp), between
/// the drift and the forces of a step (engine/time_stepped.hpp). Velocities and kicks are the
/// half-step ones the step holds then (see that file's comment).

#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/neighbor/verlet_list.hpp"

namespace granlayer::detail {

/// `Engine` is a TimeSteppedEngine, whose friend this is.
template <class Engine>
class SoftKickView {
  using S = typename Engine::scalar_type;

 public:
  using scalar_type = double;
  explicit SoftKickView(Engine& engine) : engine_(engine) {}
  [[nodiscard]] Index size() const { return engine_.particles_.size(); }
  [[nodiscard]] double dt() const { return double(engine_.dt_); }
  [[nodiscard]] Vec3<double> velocity(Index i) const {
    return engine_.particles_.velocities().col(i).template cast<double>();
  }
  /// v_i += dv, and its energy into the accounts.
  void kick(Index i, const Vec3<double>& dv_in) {
    auto v = engine_.particles_.velocities().col(i);
    const Vec3<S> dv = dv_in.template cast<S>();
    // Δ(|v|²/2) written so that no large |v|² cancels.
    if constexpr (Engine::probing) {
      engine_.accounts_.injected_by_kicks += dv.dot(v) + dv.squaredNorm() / 2;
    }
    v += dv;
  }
  Random& random() { return engine_.random_; }
  /// Calls f(j) for each sphere j the Verlet list pairs with i: those within (1 + skin) σ
  /// when the list was last built, every sphere touching i among them.
  template <class F>
  void for_each_neighbour(Index i, F&& f) {
    if (!engine_.team_) {
      const VerletList<S>& list = engine_.list_;
      engine_.partners_.update(size(), list.firsts(), list.seconds(), list.builds());
    } else {
      auto& team = *engine_.team_;
      team.join_pairs();
      engine_.partners_.update(size(), team.joined_firsts, team.joined_seconds,
                               team.shares.outer[0].builds());
    }
    engine_.partners_.for_each(i, f);
  }

 private:
  Engine& engine_;
};

}  // namespace granlayer::detail
