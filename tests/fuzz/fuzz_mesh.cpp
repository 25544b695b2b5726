// libFuzzer harness for the strict mesh readers (OBJ, PLY ascii + binary, OFF,
// STL). Contract: every input, through every format's reader, strict and
// lenient, either reads or throws InputError with a one-line message; a read
// soup has as many corners as its polygon sizes add up to and every index
// names one of its vertices. Anything else (a crash, another exception, a
// hang, a multi-line message) is a bug. Seeds: tests/data/mesh_malformed and
// tests/data/mesh_wellformed.
#include <cstdint>
#include <string_view>

#include "../../engine/mesh/src/readers.h"
#include "fuzz_util.h"
#include "r3m/core/errors.h"

namespace {

using Reader = r3m::MeshSoup (*)(std::string_view, r3m::mesh_io::ReadContext&);
constexpr Reader kReaders[] = {&r3m::mesh_io::read_obj, &r3m::mesh_io::read_ply, &r3m::mesh_io::read_off,
                               &r3m::mesh_io::read_stl};

void check(const r3m::MeshSoup& soup) {
  std::size_t corners = 0;
  for (std::uint32_t n : soup.polygon_sizes) corners += n;
  if (corners != soup.indices.size()) r3m::fuzz::bug("polygon sizes do not add up to the index count");
  for (std::int64_t i : soup.indices) {
    if (i < 0 || i >= static_cast<std::int64_t>(soup.positions.size())) r3m::fuzz::bug("index out of range");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (Reader reader : kReaders) {
    for (bool lenient : {false, true}) {
      r3m::fuzz::succeeds_or_refuses<r3m::InputError>([&] {
        r3m::mesh_io::ReadContext ctx("fuzz", lenient);
        check(reader(bytes, ctx));
      });
    }
  }
  return 0;
}
