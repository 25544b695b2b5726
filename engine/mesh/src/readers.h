#pragma once
// The strict readers, one per format, over a file's bytes. Each either
// returns exactly what the file holds or throws a typed InputError with the
// file and the place (line/column for text, element index for binary).
#include <string_view>

#include "r3m/mesh/validate.h"
#include "read_context.h"

namespace r3m::mesh_io {

MeshSoup read_obj(std::string_view text, ReadContext& ctx);
MeshSoup read_ply(std::string_view bytes, ReadContext& ctx);
MeshSoup read_off(std::string_view text, ReadContext& ctx);
MeshSoup read_stl(std::string_view bytes, ReadContext& ctx);

/// Largest vertex or face count the engine's int handles can hold.
constexpr std::int64_t kMaxCount = 2147483647;

}  // namespace r3m::mesh_io
