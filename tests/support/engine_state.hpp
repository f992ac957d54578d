#pragma once
// An engine's whole state as bytes (what a checkpoint holds), for comparing two runs bit for bit.
#include <string>

#include "granlayer/checkpoint/state_archive.hpp"

namespace granlayer::testing {

template <class Engine>
std::string state_of(const Engine& engine) {
  StateWriter writer;
  engine.save(writer);
  return writer.bytes();
}

/// A flag rather than the bytes, so that a failed check prints no kilobytes of binary.
template <class Engine>
bool same_state(const Engine& a, const Engine& b) {
  return state_of(a) == state_of(b);
}

}  // namespace granlayer::testing
