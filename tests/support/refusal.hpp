#pragma once
// Checks that a constructor or call refuses its input with a ParameterError naming `parameter`.
#include <catch2/catch.hpp>

#include "granlayer/core/error.hpp"

namespace granlayer::testing {

template <class Make>
void check_refused_naming(Make make, const char* parameter) {
  try {
    make();
    FAIL("accepted: expected a ParameterError naming '" << parameter << "'");
  } catch (const ParameterError& e) {
    CHECK(e.parameter() == parameter);
  }
}

}  // namespace granlayer::testing
