#pragma once
/// Where the executables find their data (default_config.json, meshes/).
#include <filesystem>

namespace r3m::app {

/// An installed copy (the executable outside the build tree) reads
/// <exe>/../share/textr3mesh; a build-tree executable reads the source
/// tree's assets/. Throws FileNotFoundError naming the folder when it is
/// missing (a broken install).
std::filesystem::path data_dir();

}  // namespace r3m::app
