#include <catch2/catch.hpp>

#include "granlayer/core/random.hpp"

TEST_CASE("placeholder") { granlayer::Random r(1); CHECK(r.uniform() < 1.0); }
