#pragma once
// The fixtures folder every suite reads (tests/data/shared unless the build
// sets R3M_SHARED_DATA elsewhere).
#include <string>

namespace r3m::testing {

inline const std::string kData = R3M_SHARED_DATA;

}  // namespace r3m::testing
