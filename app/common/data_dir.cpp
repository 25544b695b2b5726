#include "data_dir.h"

#include <cstdlib>
#include <system_error>

#include "r3m/core/errors.h"

#if !defined(R3M_BUILD_DIR) || !defined(R3M_ASSETS_DIR)
#error "R3M_BUILD_DIR and R3M_ASSETS_DIR must name the build tree and the source tree's assets/"
#endif

namespace r3m::app {

namespace fs = std::filesystem;

namespace {

bool is_inside(const fs::path& path, const fs::path& folder) {
  const fs::path rel = path.lexically_relative(folder);
  return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

fs::path data_dir() {
  std::error_code ec;
  if (const char* chosen = std::getenv(kDataDirVariable); chosen && *chosen) {
    if (!fs::is_regular_file(fs::path(chosen) / "default_config.json", ec)) {
      throw FileNotFoundError(std::string("data folder '") + chosen + "' (" + kDataDirVariable +
                              ") has no default_config.json; point it at a copy of the source tree's assets/");
    }
    return chosen;
  }
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  const fs::path build = fs::weakly_canonical(R3M_BUILD_DIR, ec);
  if (exe.empty() || is_inside(exe, build)) return R3M_ASSETS_DIR;
  const fs::path installed = (exe.parent_path().parent_path() / "share" / "textr3mesh").lexically_normal();
  if (!fs::is_regular_file(installed / "default_config.json", ec)) {
    throw FileNotFoundError("data folder '" + installed.string() +
                            "' (beside the binary's bin/) has no default_config.json: install textr3mesh with "
                            "its share/textr3mesh, or set " +
                            kDataDirVariable +
                            " to a copy of the source tree's assets/ (--config FILE and a mesh need none)");
  }
  return installed;
}

}  // namespace r3m::app
