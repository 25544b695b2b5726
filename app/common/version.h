#pragma once
/// The version both executables print for --version.

namespace r3m::app {

/// "0.1.0 (git 1a2b3c4d5e6f)" from the CMake project version and, when built
/// from a git checkout, its commit ("-dirty" with uncommitted changes).
const char* version();

}  // namespace r3m::app
