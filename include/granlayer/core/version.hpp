#pragma once
/// \file
/// The library version as text, for the records programs keep of what produced their results.
#include <string>

#include "granlayer/core/config.hpp"

namespace granlayer {

/// "MAJOR.MINOR.PATCH" of the granlayer headers in use (GRANLAYER_VERSION_* in core/config.hpp).
inline std::string version_string() {
  return std::to_string(GRANLAYER_VERSION_MAJOR) + "." + std::to_string(GRANLAYER_VERSION_MINOR) +
         "." + std::to_string(GRANLAYER_VERSION_PATCH);
}

}  // namespace granlayer
