#pragma once
/// \file
/// The event-driven engine's event queue: the ParticleEventQueue concept, its two models, and
/// the default the engine uses.
///
/// | model            | next() | schedule / cancel        | when to prefer it                     |
/// |------------------|--------|--------------------------|---------------------------------------|
/// | `IndexedHeap<d>` | O(1)   | O(log N)                 | simple, no tuning, any time pattern   |
/// | `CalendarQueue`  | O(1)   | O(1) expected, amortised | large N (see the benchmark)           |

#include "granlayer/engine/calendar_queue.hpp"
#include "granlayer/engine/indexed_heap.hpp"
#include "granlayer/engine/queue_concepts.hpp"

namespace granlayer {

/// The queue the event-driven engine uses unless told otherwise.
using DefaultEventQueue = CalendarQueue;

static_assert(ParticleEventQueue<IndexedHeap<2>>);
static_assert(ParticleEventQueue<IndexedHeap<4>>);
static_assert(ParticleEventQueue<CalendarQueue>);

}  // namespace granlayer
