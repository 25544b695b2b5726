// Opening mesh files: only regular files, read whole (so every reader is a
// bounds-checked pass over bytes in memory), then one strict reader per format.
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "r3m/core/errors.h"
#include "r3m/mesh/io.h"
#include "readers.h"

namespace r3m {
namespace fs = std::filesystem;

namespace {

void check_readable_file(const fs::path& path) {
  const std::string name = "'" + mesh_io::printable(path.string()) + "'";
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status)) throw FileNotFoundError(name + " does not exist; check the path");
  if (!fs::is_regular_file(status)) {
    throw NotAFileError(name + " is not a regular file (a directory?); give a mesh file");
  }
}

std::string read_bytes(const fs::path& path) {
  const std::string name = "'" + mesh_io::printable(path.string()) + "'";
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw FileAccessError(name + " cannot be opened for reading; check its permissions");
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw FileAccessError(name + " cannot be read: " + ec.message());
  std::string bytes(size, '\0');
  const std::size_t got = std::fread(bytes.data(), 1, bytes.size(), file.get());
  if (got != bytes.size()) throw FileAccessError(name + " could not be read whole (changed while reading?)");
  if (bytes.empty()) throw EmptyMeshError(name + " is an empty file (0 bytes)");
  return bytes;
}

}  // namespace

std::string mesh_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

MeshSoup read_mesh_soup(const fs::path& path, const LoadOptions& options) {
  check_readable_file(path);
  const std::string ext = mesh_extension(path);
  using Reader = MeshSoup (*)(std::string_view, mesh_io::ReadContext&);
  Reader reader = ext == "obj"   ? &mesh_io::read_obj
                  : ext == "ply" ? &mesh_io::read_ply
                  : ext == "off" ? &mesh_io::read_off
                  : ext == "stl" ? &mesh_io::read_stl
                                 : nullptr;
  if (!reader) {
    throw UnsupportedFormatError("'" + mesh_io::printable(path.string()) + "'" + ": unsupported mesh format " +
                                 mesh_io::quote("." + ext) + "; use .obj, .ply, .off or .stl");
  }
  const std::string bytes = read_bytes(path);
  mesh_io::ReadContext ctx(path.string(), options.lenient);
  MeshSoup soup = reader(bytes, ctx);
  const std::vector<std::string> defects = ctx.warnings();
  soup.warnings.insert(soup.warnings.begin(), defects.begin(), defects.end());
  return soup;
}

BuiltMesh load_mesh(const fs::path& path, const LoadOptions& options) {
  try {
    return build_mesh(read_mesh_soup(path, options), mesh_io::printable(path.string()));
  } catch (const RecoverableDefectError&) {
    if (options.lenient) throw;
    // The lenient read is offered only where it works (a text file named
    // .obj fails that way too): otherwise its own error is the one to show.
    LoadOptions lenient = options;
    lenient.lenient = true;
    load_mesh(path, lenient);
    throw;
  }
}

void silence_openmesh_streams() {
  omerr().disable();
  omlog().disable();
  omout().disable();
}

}  // namespace r3m
