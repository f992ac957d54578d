#pragma once
// A stand-in for an engine's view (a KickContext): n spheres on a ring, the neighbours of a
// being a − 1 and a + 1, every kick recorded, and a time step for the time-stepped forcings.
#include <cstdint>
#include <vector>

#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"

namespace granlayer::testing {

class KickRecorder {
 public:
  using scalar_type = double;
  KickRecorder(Index n, std::uint64_t seed, double dt = 0) : n_(n), dt_(dt), random_(seed) {}
  [[nodiscard]] Index size() const { return n_; }
  [[nodiscard]] double dt() const { return dt_; }
  [[nodiscard]] Vec3<double> velocity(Index) const { return Vec3<double>::Zero(); }
  void kick(Index i, const Vec3<double>& dv) { kicks.push_back({i, dv}); }
  Random& random() { return random_; }
  template <class F>
  void for_each_neighbour(Index a, F&& f) const {
    f((a + n_ - 1) % n_);
    f((a + 1) % n_);
  }
  struct Kick {
    Index who;
    Vec3<double> dv;
  };
  std::vector<Kick> kicks;

 private:
  Index n_;
  double dt_;
  Random random_;
};

}  // namespace granlayer::testing
