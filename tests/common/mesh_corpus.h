#pragma once
// The mesh reader corpus of tests/data (written by generate_mesh_corpus.py),
// shared by the engine and CLI tests.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace r3m::testing {

inline const std::filesystem::path kMeshCorpus = std::filesystem::path(R3M_SOURCE_DIR) / "tests" / "data";

/// A row of mesh_malformed/expected.tsv.
struct MalformedMesh {
  std::string file;     ///< in mesh_malformed/
  std::string strict;   ///< a phrase the strict error contains
  std::string lenient;  ///< "accept", or a phrase the --lenient error contains
};

inline std::vector<MalformedMesh> malformed_meshes() {
  std::vector<MalformedMesh> rows;
  std::ifstream in(kMeshCorpus / "mesh_malformed" / "expected.tsv");
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    MalformedMesh row;
    std::getline(fields, row.file, '\t');
    std::getline(fields, row.strict, '\t');
    std::getline(fields, row.lenient, '\t');
    rows.push_back(row);
  }
  return rows;
}

}  // namespace r3m::testing
