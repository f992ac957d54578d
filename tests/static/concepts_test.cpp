#include <catch2/catch.hpp>

#include "granlayer/core/random.hpp"

TEST_CASE("placeholder static") { granlayer::Random r(1); CHECK(r.uniform() < 1.0); }
