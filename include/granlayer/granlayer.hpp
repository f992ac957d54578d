#pragma once
/// \file
/// Umbrella header: everything granlayer offers. Include single headers to compile less.

#include "granlayer/core/config.hpp"
#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"
#include "granlayer/core/types.hpp"
#include "granlayer/core/version.hpp"

#include "granlayer/checkpoint/checkpoint.hpp"
#include "granlayer/checkpoint/checkpoint_file.hpp"
#include "granlayer/checkpoint/state_archive.hpp"

#include "granlayer/io/extended_xyz.hpp"
#include "granlayer/io/lammps_dump.hpp"
#include "granlayer/io/trajectory.hpp"
#include "granlayer/io/trajectory_frame.hpp"

#include "granlayer/geometry/close_packing.hpp"
#include "granlayer/geometry/concepts.hpp"
#include "granlayer/geometry/density.hpp"
#include "granlayer/geometry/periodic_box.hpp"
#include "granlayer/geometry/slab.hpp"

#include "granlayer/store/concepts.hpp"
#include "granlayer/store/fields.hpp"
#include "granlayer/store/particle_store.hpp"

#include "granlayer/neighbor/brute_force.hpp"
#include "granlayer/neighbor/cell_grid.hpp"
#include "granlayer/neighbor/concepts.hpp"
#include "granlayer/neighbor/pairs_within.hpp"
#include "granlayer/neighbor/verlet_list.hpp"

#include "granlayer/collision/concepts.hpp"
#include "granlayer/collision/contact_kernels.hpp"
#include "granlayer/collision/frictional_kernels.hpp"
#include "granlayer/collision/frictional_spring_dashpot.hpp"
#include "granlayer/collision/hard_sphere.hpp"
#include "granlayer/collision/impact.hpp"
#include "granlayer/collision/restitution.hpp"
#include "granlayer/collision/spring_dashpot.hpp"

#include "granlayer/forcing/concepts.hpp"
#include "granlayer/forcing/gravity.hpp"
#include "granlayer/forcing/hot_wall.hpp"
#include "granlayer/forcing/make_forcing.hpp"
#include "granlayer/forcing/none.hpp"
#include "granlayer/forcing/random_kicks.hpp"
#include "granlayer/forcing/timed_kicks.hpp"
#include "granlayer/forcing/vibrated_plates.hpp"

#include "granlayer/dissipation/concepts.hpp"
#include "granlayer/dissipation/global_sink.hpp"
#include "granlayer/dissipation/inelastic.hpp"

#include "granlayer/engine/cell_crossing.hpp"
#include "granlayer/engine/event_driven.hpp"
#include "granlayer/engine/event_driven_setup.hpp"
#include "granlayer/engine/event_queue.hpp"
#include "granlayer/engine/free_flight.hpp"
#include "granlayer/engine/neighbor_scheme.hpp"
#include "granlayer/engine/plate_contact_time.hpp"
#include "granlayer/engine/shell_lists.hpp"
#include "granlayer/engine/time_stepped.hpp"
#include "granlayer/engine/time_stepped_setup.hpp"

#include "granlayer/init/lattice_placement.hpp"
#include "granlayer/init/random_placement.hpp"
#include "granlayer/init/velocities.hpp"

#include "granlayer/observe/block_average.hpp"
#include "granlayer/observe/collisional_pressure.hpp"
#include "granlayer/observe/energy_input.hpp"
#include "granlayer/observe/layer_fields.hpp"
#include "granlayer/observe/psi8.hpp"
#include "granlayer/observe/temperature.hpp"
#include "granlayer/observe/velocity_distribution.hpp"
#include "granlayer/observe/xy_bins.hpp"

#include "granlayer/analysis/three_segment_fit.hpp"
