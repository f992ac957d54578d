#pragma once
/// \file
/// The event-driven engine's event queue: the ParticleEventQueue concept, its two models, and
/// the default the engine uses.
///
/// | model            | next() | schedule / cancel        | when to prefer it                    |
/// |------------------|--------|--------------------------|--------------------------------------|
/// | `CalendarQueue`  | O(1)   | O(1) expected, amortised | the default: fastest at every N in   |
/// |                  |        |                          | the hold benchmark                   |
/// | `IndexedHeap<d>` | O(1)   | O(log N)                 | a simple reference, no assumption on |
/// |                  |        |                          | how the times are spread             |
///
/// `benchmarks/event_queue_benchmark.cpp` measures both against the textbook lazy-deletion
/// std::priority_queue.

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
