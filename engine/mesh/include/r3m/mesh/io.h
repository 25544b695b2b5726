#pragma once
/// Mesh files: OBJ (tinyobjloader), PLY, OFF and STL (OpenMesh IO) in; OBJ
/// with per-vertex colors and binary PLY out, written atomically.
#include <filesystem>
#include <iosfwd>

#include "r3m/mesh/mesh.h"
#include "r3m/mesh/validate.h"

namespace r3m {

/// Reads a mesh file as raw data, unvalidated. Throws FileNotFoundError,
/// NotAFileError, FileAccessError, UnsupportedFormatError, EmptyMeshError (an
/// empty file) or ParseError (garbage, truncated, malformed).
MeshSoup read_mesh_soup(const std::filesystem::path& path);

/// Reads, validates and repairs a mesh file (see build_mesh).
BuiltMesh load_mesh(const std::filesystem::path& path);

/// Writes `mesh` as OBJ (`v x y z r g b` when it has colors) or binary PLY
/// (uchar colors), chosen by the extension, atomically (temp file + rename).
/// Throws UnsupportedFormatError for other extensions, FileAccessError on I/O.
void save_mesh(const Mesh& mesh, const std::filesystem::path& path);

/// The two writers, for callers that handle the stream themselves.
void write_obj(const Mesh& mesh, std::ostream& out);

/// Turns off OpenMesh's own error/log streams: executables report every
/// load error themselves, in one line.
void silence_openmesh_streams();
void write_ply(const Mesh& mesh, std::ostream& out);

/// Lower-case extension without the dot ("obj" for "a/B.OBJ").
std::string mesh_extension(const std::filesystem::path& path);

}  // namespace r3m
