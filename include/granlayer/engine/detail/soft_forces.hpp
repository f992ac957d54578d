#pragma once
/// \file
/// One force evaluation of the soft-sphere engine and the kick after it
/// (engine/time_stepped.hpp): the sphere–sphere contacts of the listed pairs, then per sphere
/// the plate contacts, the plates' work and the kick (and the next drift). On one thread over
/// all spheres; on a team each thread does its own pairs and spheres
/// (engine/detail/spatial_shares.hpp).

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "granlayer/collision/contact_kernels.hpp"
#include "granlayer/core/config.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/engine/detail/soft_lists.hpp"
#include "granlayer/engine/detail/soft_passes.hpp"
#include "granlayer/engine/detail/sphere_tally.hpp"
#include "granlayer/engine/detail/thread_team.hpp"
#include "granlayer/neighbor/verlet_list.hpp"

namespace granlayer::detail {

/// What a force pass does after the forces: nothing, half a kick (the end of a run), or a
/// full kick and the next drift.
inline constexpr int no_kick = 0;
inline constexpr int half_kick = 1;
inline constexpr int kick_and_drift = 2;

/// Functions on an `Engine`, a TimeSteppedEngine, whose friend this is.
template <class Engine>
struct SoftForces {
  using S = typename Engine::scalar_type;
  using Team = typename Engine::Team;
  using Lists = SoftLists<Engine>;
  using Tally = SphereTally<S>;
  static constexpr bool rotates = Engine::rotates;
  static constexpr bool shears = Engine::shears;
  static constexpr bool has_gravity = Engine::has_gravity;
  static constexpr bool probing = Engine::probing;
  static constexpr bool remembers = Engine::remembers;

  // Where the contact kernel puts forces and spin-ups: into `a` and `alpha`, but those of a
  // second sphere from `foreign_from` on into `foreign_a` and `foreign_alpha` (another
  // thread's spheres, see engine/detail/spatial_shares.hpp; the same arrays on one thread).
  struct ForceTargets {
    S* a;
    S* alpha;
    Index foreign_from;
    S* foreign_a;
    S* foreign_alpha;
  };

  // A force pass outside a run (the constructor, refresh_forces), on whichever crew the
  // engine has.
  template <bool Record, int Kick>
  static void pass(Engine& e) {
    if (e.team_) {
      e.team_->together([&](int t) { share<Record, Kick>(e, t); });
      return;
    }
    alone<Record, Kick>(e);
  }
  // The step's force pass: thread t's part of it.
  template <bool Record, int Kick>
  static void of_crew(Engine& e, SoloCrew&, int) {
    alone<Record, Kick>(e);
  }
  template <bool Record, int Kick>
  static void of_crew(Engine& e, Team&, int t) {
    share<Record, Kick>(e, t);
  }

  // The force pass on one thread.
  template <bool Record, int Kick>
  static void alone(Engine& e) {
    if constexpr (remembers) e.history_.begin_pass();
    Tally& tally = e.tallies_[0];
    tally.touching_pairs = find_touching(Lists::candidates(e), e.particles_.positions().data(),
                                         e.slab_.diameter, tally.pairs);
    S* alpha = nullptr;
    if constexpr (rotates) alpha = e.particles_.torques().data();
    S* a = e.particles_.forces().data();
    tally.clear_pair_findings();
    apply_pair_kernel<probing>(e, pair_kernel_of<Kick>(e), Lists::candidates(e),
                               tally.pairs.data(), tally.touching_pairs,
                               {a, alpha, e.particles_.size(), a, alpha}, tally);
    sphere_phase<Record, Kick>(e, 0, e.particles_.size(), tally);
  }

  // Thread t's part of a force pass on a team: the contacts of its own pairs, a barrier, then
  // its spheres: the other threads' contributions added in thread order, the plates, the
  // kick. Never with a law that remembers its contacts: the engine refuses it on a team.
  template <bool Record, int Kick>
  static void share(Engine& e, int t) {
    SpatialShares<S>& shares = e.team_->shares;
    Tally& mine = e.tallies_[std::size_t(t)];
    const VerletList<S>& list = Lists::candidates(e, t);
    // The state of the foreign partners was last written by their threads, and their buffer
    // columns last cleared by them: the lines are in other cores' caches. Asked for all at
    // once, before the search, their transfers overlap each other and the search.
    for (const std::int32_t j : shares.foreign[std::size_t(t)]) {
      prefetch_sphere</*write=*/false>(e, j);
      prefetch_for_write(shares.foreign_force[std::size_t(t)].data() + 3 * j);
      if constexpr (rotates) {
        prefetch_for_write(shares.foreign_spin[std::size_t(t)].data() + 3 * j);
      }
    }
    mine.touching_pairs =
        find_touching(list, e.particles_.positions().data(), e.slab_.diameter, mine.pairs);
    mine.clear_pair_findings();
    S* a = e.particles_.forces().data();
    S* alpha = nullptr;
    S* foreign_alpha = nullptr;
    if constexpr (rotates) {
      alpha = e.particles_.torques().data();
      foreign_alpha = shares.foreign_spin[std::size_t(t)].data();
    }
    apply_pair_kernel<probing, /*Shared=*/true>(
        e, pair_kernel_of<Kick>(e), list, mine.pairs.data(), mine.touching_pairs,
        {a, alpha, shares.end_of(t), shares.foreign_force[std::size_t(t)].data(), foreign_alpha},
        mine);
    e.team_->sync();
    // The other threads' contributions to the spheres this thread moves, in thread order;
    // their buffers are cleared here for the next step. The lines of these spheres were read
    // by the threads that computed them, and the drift will write them: asked for, for
    // writing, all at once first (as above).
    for (int u = 0; u < e.threads_; ++u) {
      for (const std::int32_t j : shares.foreign_moved_by(u, t)) {
        prefetch_sphere</*write=*/true>(e, j);
        prefetch_for_write(shares.foreign_force[std::size_t(u)].data() + 3 * j);
        if constexpr (rotates) {
          prefetch_for_write(shares.foreign_spin[std::size_t(u)].data() + 3 * j);
        }
      }
    }
    for (int u = 0; u < e.threads_; ++u) {
      Matrix3X<S>& force = shares.foreign_force[std::size_t(u)];
      for (const std::int32_t j : shares.foreign_moved_by(u, t)) {
        e.particles_.forces().col(j) += force.col(j);
        force.col(j).setZero();
        if constexpr (rotates) {
          Matrix3X<S>& spin = shares.foreign_spin[std::size_t(u)];
          e.particles_.torques().col(j) += spin.col(j);
          spin.col(j).setZero();
        }
      }
    }
    sphere_phase<Record, Kick>(e, shares.moved_begin(t), shares.moved_end(t), mine, t);
  }

  // The law's kernels for a pass that ends in `Kick`. A law with contact history gets the
  // step: a pass that ends in a kick is a step's, and moves each ξ on by v_t dt; the others
  // (the start, refresh_forces) evaluate the present state and leave ξ as it is (dt = 0).
  template <int Kick>
  static auto pair_kernel_of(const Engine& e) {
    if constexpr (remembers) {
      return e.collision_.pair_kernel(e.slab_.diameter, Kick == no_kick ? S(0) : e.dt_);
    } else {
      return e.collision_.pair_kernel(e.slab_.diameter);
    }
  }
  template <int Kick>
  static auto plate_kernel_of(const Engine& e) {
    if constexpr (remembers) {
      return e.collision_.plate_kernel(e.slab_.diameter, Kick == no_kick ? S(0) : e.dt_);
    } else {
      return e.collision_.plate_kernel(e.slab_.diameter);
    }
  }

  // `kernel` (a copy, local to the loop, so that no store through `a` can alias its constants)
  // on the pairs found[0, count) of `list`, into `into` (`Shared`: a second sphere may be
  // foreign). The deepest of them goes to `tally` (pair_r2, pair): a select per
  // contact, no branch, hidden behind the kernel's square root and division.
  template <bool Dissipation, bool Shared = false, class Kernel>
  static void apply_pair_kernel(Engine& e, const Kernel kernel, const VerletList<S>& list,
                                const std::int32_t* found, std::size_t count,
                                const ForceTargets& into, Tally& tally) {
    const S* x = e.particles_.positions().data();
    const S* v = e.particles_.velocities().data();
    const S* w = nullptr;
    if constexpr (rotates) w = e.particles_.angular_velocities().data();
    const std::int32_t* firsts = list.firsts().data();
    const std::int32_t* seconds = list.seconds().data();
    const std::uint8_t* codes = list.shift_codes().data();
    S* const a = into.a;
    S* const alpha = into.alpha;
    S lost_normal = 0;
    S lost_tangential = 0;
    S deepest_r2 = tally.pair_r2;
    std::int32_t deepest = tally.pair;
    for (std::size_t m = 0; m < count; ++m) {
      const Index k = found[m];
      const Index i = firsts[k];
      const Index j = seconds[k];
      const Vec3<S>& shift = list.shift(codes[k]);
      const S d[3] = {x[3 * i] - x[3 * j] + shift[0], x[3 * i + 1] - x[3 * j + 1] + shift[1],
                      x[3 * i + 2] - x[3 * j + 2] + shift[2]};
      const S r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      const bool deeper = r2 < deepest_r2;
      deepest_r2 = deeper ? r2 : deepest_r2;
      deepest = deeper ? found[m] : deepest;
      const S dv[3] = {v[3 * i] - v[3 * j], v[3 * i + 1] - v[3 * j + 1],
                       v[3 * i + 2] - v[3 * j + 2]};
      S spin_sum[3] = {0, 0, 0};
      if constexpr (rotates) {
        for (int c = 0; c < 3; ++c) spin_sum[c] = w[3 * i + c] + w[3 * j + c];
      }
      ContactResult<S> contact{};
      if constexpr (remembers) {
        kernel.template apply<rotates, Dissipation>(d, r2, dv, spin_sum,
                                                    e.history_.pair(std::size_t(k)), contact);
      } else {
        kernel.template apply<rotates, Dissipation>(d, r2, dv, spin_sum, contact);
      }
      // Only a team's kernel selects the partner's arrays: a select here costs the one-thread
      // loop a measurable part of the step.
      bool foreign = false;
      if constexpr (Shared) foreign = j >= into.foreign_from;
      S* const a_j = foreign ? into.foreign_a : a;
      for (int c = 0; c < 3; ++c) {
        a[3 * i + c] += contact.force[c];
        a_j[3 * j + c] -= contact.force[c];
      }
      if constexpr (rotates) {
        S* const alpha_j = foreign ? into.foreign_alpha : alpha;
        for (int c = 0; c < 3; ++c) {
          alpha[3 * i + c] += contact.spin_up[c];
          alpha_j[3 * j + c] += contact.spin_up[c];
        }
      }
      if constexpr (Dissipation) {
        lost_normal += contact.dissipated_normal;
        if constexpr (shears) lost_tangential += contact.dissipated_tangential;
      }
    }
    tally.pair_lost_normal += lost_normal;
    tally.pair_lost_tangential += lost_tangential;
    tally.pair_r2 = deepest_r2;
    tally.pair = deepest;
  }

  // Spheres [begin, end) of thread t, their pair forces summed: the plate forces added, then by
  // `Kick` nothing, half a kick (the end of a run), or a full kick and the next drift with its
  // displacement checks. When `Record`, the work each plate does goes to the tally.
  template <bool Record, int Kick>
  static void sphere_phase(Engine& e, Index begin, Index end, Tally& tally, int t = 0) {
    const Index n = end - begin;
    S* x = e.particles_.positions().data();
    S* v = e.particles_.velocities().data();
    S* a = e.particles_.forces().data();
    S* w = nullptr;
    S* alpha = nullptr;
    if constexpr (rotates) {
      w = e.particles_.angular_velocities().data();
      alpha = e.particles_.torques().data();
    }
    const S sigma = e.slab_.diameter;
    const S radius = sigma / 2;
    const S bottom = e.plates_.offset(e.time_);
    const S top = bottom + e.slab_.height;
    const S plate_speed = e.plates_.velocity(e.time_);
    const S half = e.dt_ / 2;
    const auto plate_law = plate_kernel_of<Kick>(e);
    bool escaped = false;
    S deepest_overlap = 0;
    std::int32_t deepest = -1;
    int deepest_plate = -1;
    S work[2] = {0, 0};
    S drive = 0;
    S lost_normal = 0;
    S lost_tangential = 0;
    // The spheres touching a plate (about one in ten, at random: a branch on each would be
    // mispredicted often) are collected without branches, then the kernel runs on those alone.
    // A NaN height is collected too, and counts as escaped. With AVX2 or better the test is a
    // separate loop writing a flag per sphere, which vectorises, and the collection reads the
    // flags; without (plain SSE2) GCC keeps that loop scalar, and one scan that tests and
    // collects is cheaper.
    tally.touching.resize(std::size_t(n));
    std::int32_t* found = tally.touching.data();
    std::size_t count = 0;
#if defined(__AVX2__)
    tally.flags.resize(std::size_t(n));
    flag_plate_contacts(n, x + 3 * begin, tally.flags.data(), radius, bottom, top);
    const std::uint8_t* flags = tally.flags.data();
    for (Index i = 0; i < n; ++i) {
      found[count] = std::int32_t(begin + i);
      count += flags[i];
    }
#else
    for (Index i = begin; i < end; ++i) {
      const S z = x[3 * i + 2];
      const S low = radius - (z - bottom);
      const S high = z + radius - top;
      found[count] = std::int32_t(i);
      count += std::size_t(!(low <= 0) | !(high <= 0));
    }
#endif
    for (std::size_t m = 0; m < count; ++m) {
      const Index i = found[m];
      const S z = x[3 * i + 2];
      const S low = radius - (z - bottom);
      const S high = z + radius - top;
      // Written so that NaN positions count as escaped too.
      escaped |= !(low < radius && high < radius);
      const int plate = low > 0 ? 0 : 1;
      const S up = plate == 0 ? S(1) : S(-1);
      const S overlap = plate == 0 ? low : high;
      const bool deeper = overlap > deepest_overlap;  // false for NaN
      deepest_overlap = deeper ? overlap : deepest_overlap;
      deepest = deeper ? found[m] : deepest;
      deepest_plate = deeper ? plate : deepest_plate;
      ContactResult<S> contact{};
      if constexpr (remembers) {
        plate_law.template apply<rotates, Record>(up, overlap, v + 3 * i,
                                                  w ? w + 3 * i : nullptr, plate_speed,
                                                  e.history_.plate(i, plate), contact);
      } else {
        plate_law.template apply<rotates, Record>(up, overlap, v + 3 * i,
                                                  w ? w + 3 * i : nullptr, plate_speed, contact);
      }
      for (int c = 0; c < 3; ++c) a[3 * i + c] += contact.force[c];
      if constexpr (rotates) {
        for (int c = 0; c < 3; ++c) alpha[3 * i + c] += contact.spin_up[c];
      }
      if constexpr (Record) {
        // F·v(t) dt, with v(t) the full-step velocity the coming half kick gives, is exactly
        // the kinetic energy this force adds over the two half kicks around its evaluation.
        S full[3];
        for (int c = 0; c < 3; ++c) full[c] = v[3 * i + c] + half * a[3 * i + c];
        if constexpr (has_gravity) full[2] -= half * e.gravity_.acceleration;
        S p = contact.force[0] * full[0] + contact.force[1] * full[1] +
              contact.force[2] * full[2];
        if constexpr (rotates) {
          const S inertia = sigma * sigma / 10;  // I / m
          for (int c = 0; c < 3; ++c) {
            p += inertia * contact.spin_up[c] * (w[3 * i + c] + half * alpha[3 * i + c]);
          }
        }
        const S done = p * e.dt_;
        work[plate] += done;
        // Thread 0 hands its own to the probe at once, the others to their copies of it, or,
        // for a probe that cannot add copies, to thread 0 after the step (in thread order):
        // no probe is required to take calls from two threads.
        if (t == 0) {
          e.probe_.add_plate_work(Vec3<S>(x[3 * i], x[3 * i + 1], z), plate, done);
        } else if constexpr (Engine::probe_merges) {
          e.team_->thread_probes[std::size_t(t - 1)].add_plate_work(
              Vec3<S>(x[3 * i], x[3 * i + 1], z), plate, done);
        } else {
          tally.records.push_back({Vec3<S>(x[3 * i], x[3 * i + 1], z), plate, done});
        }
        drive += contact.force[2] * plate_speed * e.dt_;
        lost_normal += contact.dissipated_normal * e.dt_;
        if constexpr (shears) lost_tangential += contact.dissipated_tangential * e.dt_;
      }
    }
    tally.escaped = escaped;
    tally.plate_overlap = deepest_overlap;
    tally.plate_sphere = deepest;
    tally.plate = deepest_plate;
    if constexpr (Record) {
      tally.work[0] = work[0];
      tally.work[1] = work[1];
      tally.drive = drive;
      tally.lost_normal = lost_normal;
      tally.lost_tangential = lost_tangential;
    } else {
      (void)half;
    }
    if constexpr (Kick != no_kick) {
      const S h = Kick == half_kick ? half : e.dt_;
      if constexpr (Kick == half_kick) {
        S fall = S(0);
        if constexpr (has_gravity) fall = h * e.gravity_.acceleration;
        kick_pass<S, has_gravity, rotates>(n, v + 3 * begin, a + 3 * begin,
                                           w ? w + 3 * begin : nullptr,
                                           alpha ? alpha + 3 * begin : nullptr, h, fall);
      } else {
        const std::array<bool, 2> moved = Lists::kick_drift_range(e, begin, end, h, t);
        tally.moved_beyond_skin = moved[0];
        tally.moved_beyond_margin = moved[1];
      }
    }
  }

  // Asks for the cache lines of sphere j's position, velocity and spin.
  template <bool Write>
  static void prefetch_sphere(const Engine& e, Index j) {
    const auto ask = [](const S* line) {
      if constexpr (Write) {
        prefetch_for_write(line);
      } else {
        prefetch(line);
      }
    };
    ask(e.particles_.positions().data() + 3 * j);
    ask(e.particles_.velocities().data() + 3 * j);
    if constexpr (rotates) ask(e.particles_.angular_velocities().data() + 3 * j);
  }
};

}  // namespace granlayer::detail
