// libFuzzer harness for the strict mesh readers: every input, through every
// format's reader, strict and lenient, either reads or throws InputError with
// a one-line message; anything else (a crash, another exception, a hang, a
// multi-line message) is a bug. Seeds: tests/data/mesh_malformed and
// tests/data/mesh_wellformed.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "../../engine/mesh/src/readers.h"
#include "r3m/core/errors.h"

namespace {

using Reader = r3m::MeshSoup (*)(std::string_view, r3m::mesh_io::ReadContext&);
constexpr Reader kReaders[] = {&r3m::mesh_io::read_obj, &r3m::mesh_io::read_ply, &r3m::mesh_io::read_off,
                               &r3m::mesh_io::read_stl};

void read_once(Reader reader, std::string_view bytes, bool lenient) {
  r3m::mesh_io::ReadContext ctx("fuzz", lenient);
  try {
    const r3m::MeshSoup soup = reader(bytes, ctx);
    std::size_t corners = 0;
    for (std::uint32_t n : soup.polygon_sizes) corners += n;
    if (corners != soup.indices.size()) std::abort();
    for (std::int64_t i : soup.indices) {
      if (i < 0 || i >= static_cast<std::int64_t>(soup.positions.size())) std::abort();
    }
  } catch (const r3m::InputError& e) {
    if (std::string_view(e.what()).find_first_of("\n\r") != std::string_view::npos) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (Reader reader : kReaders) {
    read_once(reader, bytes, false);
    read_once(reader, bytes, true);
  }
  return 0;
}
