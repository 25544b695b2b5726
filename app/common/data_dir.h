#pragma once
/// Where the executables find their data (default_config.json, meshes/).
#include <filesystem>

namespace r3m::app {

/// Names a data folder that overrides both defaults (a copied binary).
constexpr const char* kDataDirVariable = "TEXTR3MESH_DATA_DIR";

/// $TEXTR3MESH_DATA_DIR when set; else an installed copy (the executable
/// outside the build tree) reads <exe>/../share/textr3mesh and a build-tree
/// executable the source tree's assets/. Throws FileNotFoundError naming the
/// folder it looked in and how to set it when default_config.json is missing.
std::filesystem::path data_dir();

}  // namespace r3m::app
