#pragma once
/// Mesh files: OBJ, PLY (ascii/binary), OFF and STL (ascii/binary) in, each
/// read by the engine's own strict reader (docs/mesh.md); OBJ with per-vertex
/// colors, binary PLY and .glb out, written atomically.
#include <filesystem>
#include <iosfwd>

#include "r3m/mesh/mesh.h"
#include "r3m/mesh/validate.h"

namespace r3m {

/// How strictly a mesh file is read.
struct LoadOptions {
  /// Accept recoverable defects (lone CR line endings, a missing `endsolid`,
  /// unknown OBJ directives, faces with fewer than 3 corners, data after the
  /// last element) and list each kind as a warning, instead of refusing the file.
  bool lenient = false;
};

/// Reads a mesh file as raw data, unvalidated: exactly what the file holds,
/// or an error naming the file and the line/column (text) or element (binary).
/// Throws FileNotFoundError, NotAFileError, FileAccessError,
/// UnsupportedFormatError, EmptyMeshError (an empty file), ParseError
/// (garbage, truncated, malformed, a number that is not a whole token of its
/// type or overflows it), NonFiniteError, IndexRangeError.
MeshSoup read_mesh_soup(const std::filesystem::path& path, const LoadOptions& options = {});

/// Reads, validates and repairs a mesh file (see build_mesh). Defects a
/// lenient read accepted come first in the report's warnings.
BuiltMesh load_mesh(const std::filesystem::path& path, const LoadOptions& options = {});

/// Writes `mesh` as OBJ (`v x y z r g b` when it has colors), binary PLY
/// (uchar colors) or glTF binary .glb (float COLOR_0, see gltf.h), chosen by
/// the extension, atomically (temp file + rename).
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
