// The differential corpus of tests/data (written by generate_mesh_corpus.py):
// every malformed file is refused with one line naming the file and the
// problem (strict), and gets what expected.tsv says under --lenient; every
// well-formed file reads to the counts this test finds on its own.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "../common/mesh_corpus.h"
#include "../common/temp_dir.h"
#include "r3m/core/errors.h"
#include "r3m/mesh/io.h"

namespace r3m {
namespace {

namespace fs = std::filesystem;
using testing::malformed_meshes;
const fs::path kData = testing::kMeshCorpus;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The error message of loading `path`, or "" when it loads.
std::string load_error(const fs::path& path, bool lenient) {
  try {
    load_mesh(path, LoadOptions{lenient});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MeshCorpus, EveryMalformedFileIsListed) {
  std::set<std::string> listed;
  for (const auto& e : malformed_meshes()) listed.insert(e.file);
  EXPECT_GE(listed.size(), 90u);
  for (const auto& entry : fs::directory_iterator(kData / "mesh_malformed")) {
    const std::string name = entry.path().filename().string();
    if (name == "expected.tsv") continue;
    EXPECT_TRUE(listed.count(name)) << name << " has no row in expected.tsv";
  }
}

TEST(MeshCorpus, MalformedFilesAreRefusedWithOneLineNamingTheProblem) {
  for (const auto& e : malformed_meshes()) {
    const fs::path path = kData / "mesh_malformed" / e.file;
    const std::string message = load_error(path, false);
    ASSERT_FALSE(message.empty()) << e.file << " was accepted";
    EXPECT_NE(message.find(e.strict), std::string::npos) << e.file << ": " << message;
    EXPECT_NE(message.find(e.file), std::string::npos) << e.file << ": the message names the file: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << e.file << ": " << message;
    EXPECT_EQ(message.find('\r'), std::string::npos) << e.file << ": " << message;
  }
}

TEST(MeshCorpus, LenientAcceptsOnlyRecoverableDefectsAndSaysSo) {
  for (const auto& e : malformed_meshes()) {
    const fs::path path = kData / "mesh_malformed" / e.file;
    if (e.lenient != "accept") {
      const std::string message = load_error(path, true);
      EXPECT_NE(message.find(e.lenient), std::string::npos) << e.file << " (lenient): " << message;
      continue;
    }
    const BuiltMesh built = load_mesh(path, LoadOptions{true});
    ASSERT_FALSE(built.report.warnings.empty()) << e.file;
    EXPECT_EQ(built.report.warnings.front().rfind("lenient read: ", 0), 0u) << built.report.warnings.front();
    EXPECT_GT(built.mesh.n_faces(), 0u);
  }
}

// The strict read offers the lenient one (RecoverableDefectError) only where
// the lenient read accepts the file: a text file named .obj does not get it.
TEST(MeshCorpus, OnlyFilesTheLenientReadAcceptsAreCalledRecoverable) {
  for (const auto& e : malformed_meshes()) {
    const fs::path path = kData / "mesh_malformed" / e.file;
    bool recoverable = false;
    try {
      load_mesh(path, LoadOptions{false});
    } catch (const RecoverableDefectError&) {
      recoverable = true;
    } catch (const InputError&) {
    }
    if (recoverable) {
      EXPECT_EQ(e.lenient, "accept") << e.file << " is called recoverable, but the lenient read fails";
    }
  }
  testing::TempDir dir;
  try {
    load_mesh(dir.write("notes.obj", "hello world\nthis is text\n"), LoadOptions{false});
    ADD_FAILURE() << "a text file was read as a mesh";
  } catch (const RecoverableDefectError& e) {
    ADD_FAILURE() << "offers a lenient read that fails: " << e.what();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not an OBJ mesh"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------
// Independent counts of the well-formed files
// ---------------------------------------------------------------------------

struct Counts {
  std::size_t vertices = 0, faces = 0;
};

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

Counts count_obj(const std::string& text) {
  Counts c;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto w = words(line);
    if (w.empty()) continue;
    c.vertices += w[0] == "v";
    c.faces += w[0] == "f";
  }
  return c;
}

Counts count_ply(const std::string& text) {
  Counts c;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line) && line != "end_header";) {
    const auto w = words(line);
    if (w.size() == 3 && w[0] == "element" && w[1] == "vertex") c.vertices = std::stoul(w[2]);
    if (w.size() == 3 && w[0] == "element" && w[1] == "face") c.faces = std::stoul(w[2]);
  }
  return c;
}

Counts count_off(const std::string& text) {
  std::string no_comments;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind('#', 0) != 0) no_comments += line + "\n";
  }
  const auto w = words(no_comments);
  return {std::stoul(w.at(1)), std::stoul(w.at(2))};
}

Counts count_stl(const std::string& bytes) {
  Counts c;
  std::set<std::string> corners;
  if (bytes.find('\0') == std::string::npos) {
    auto w = words(bytes);
    for (auto& word : w) std::transform(word.begin(), word.end(), word.begin(), ::tolower);
    for (std::size_t i = 0; i < w.size(); ++i) {
      c.faces += w[i] == "facet";
      if (w[i] == "vertex") corners.insert(w.at(i + 1) + " " + w.at(i + 2) + " " + w.at(i + 3));
    }
  } else {
    std::uint32_t n = 0;
    std::memcpy(&n, bytes.data() + 80, 4);
    c.faces = n;
    for (std::uint32_t t = 0; t < n; ++t) {
      for (int k = 0; k < 3; ++k) corners.insert(bytes.substr(84 + 50 * t + 12 + 12 * k, 12));
    }
  }
  c.vertices = corners.size();
  return c;
}

TEST(MeshCorpus, WellFormedFilesReadToIndependentCounts) {
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(kData / "mesh_wellformed")) {
    const fs::path& path = entry.path();
    const std::string bytes = slurp(path), ext = mesh_extension(path);
    const Counts expected = ext == "obj"   ? count_obj(bytes)
                            : ext == "ply" ? count_ply(bytes)
                            : ext == "off" ? count_off(bytes)
                                           : count_stl(bytes);
    const MeshSoup soup = read_mesh_soup(path);
    EXPECT_EQ(soup.positions.size(), expected.vertices) << path;
    EXPECT_EQ(soup.polygon_sizes.size(), expected.faces) << path;
    EXPECT_TRUE(soup.warnings.empty()) << path << ": " << soup.warnings.front();
    EXPECT_NO_THROW(load_mesh(path)) << path;
    ++files;
  }
  EXPECT_GE(files, 12u);
}

TEST(MeshCorpus, ColorsAndNegativeIndicesAreReadExactly) {
  const MeshSoup obj = read_mesh_soup(kData / "mesh_wellformed" / "tetra.obj");
  ASSERT_EQ(obj.colors.size(), 4u);
  EXPECT_EQ(obj.colors[1], Vec3(0, 1, 0));
  ASSERT_EQ(obj.indices.size(), 12u);
  EXPECT_EQ(std::vector<std::int64_t>(obj.indices.begin() + 3, obj.indices.begin() + 6),
            (std::vector<std::int64_t>{0, 1, 3}));
  EXPECT_EQ(obj.positions[2], Vec3(0, 1, 0));

  const MeshSoup ply = read_mesh_soup(kData / "mesh_wellformed" / "tetra_ascii.ply");
  ASSERT_EQ(ply.colors.size(), 4u);
  EXPECT_FLOAT_EQ(ply.colors[2][1], 120.f / 255.f);
  const MeshSoup big = read_mesh_soup(kData / "mesh_wellformed" / "tetra_binary_be.ply");
  const MeshSoup little = read_mesh_soup(kData / "mesh_wellformed" / "tetra_binary_le.ply");
  EXPECT_EQ(big.positions, little.positions);
  EXPECT_EQ(big.indices, little.indices);
  const MeshSoup coff = read_mesh_soup(kData / "mesh_wellformed" / "tetra_coff.off");
  ASSERT_EQ(coff.colors.size(), 4u);
  EXPECT_EQ(coff.colors[0], Vec3(1, 0, 0));
}

TEST(MeshCorpus, MaterialLibrariesAreNeverOpened) {
  // tetra.obj names /dev/zero as its mtllib; reading it would never end.
  EXPECT_NO_THROW(load_mesh(kData / "mesh_wellformed" / "tetra.obj"));
}

TEST(MeshCorpus, DeviceFilesAreRefusedBeforeOpening) {
  const fs::path link = fs::temp_directory_path() / ("r3m-zero-" + std::to_string(::getpid()) + ".obj");
  fs::create_symlink("/dev/zero", link);
  const std::string message = load_error(link, false);
  fs::remove(link);
  EXPECT_NE(message.find("not a regular file"), std::string::npos) << message;
}

// Corner merging works bucket by bucket above 2048 corners: at every size,
// a binary STL of shuffled triangles over a small pool of points (with -0
// beside 0) merges exactly as a map from point to first appearance does.
TEST(MeshCorpus, BinaryStlCornersMergeLikeAMapAtEverySize) {
  testing::TempDir dir;
  std::mt19937 rng(7);
  for (const std::uint32_t triangles : {1u, 700u, 40000u}) {
    std::vector<std::array<float, 3>> pool(std::max(3u, triangles / 2));
    std::uniform_real_distribution<float> coordinate(-1.f, 1.f);
    for (auto& p : pool) p = {coordinate(rng), coordinate(rng), rng() % 4 ? coordinate(rng) : -0.f};
    pool[1] = {pool[0][0], pool[0][1], 0.f};  // pool[0] may hold -0: the same point
    std::string bytes(80, ' ');
    bytes.append(reinterpret_cast<const char*>(&triangles), 4);
    std::vector<std::array<float, 3>> corners;
    for (std::uint32_t t = 0; t < triangles; ++t) {
      bytes.append(12, '\0');  // normal
      for (int k = 0; k < 3; ++k) {
        corners.push_back(pool[(t + (k + 1) * rng()) % pool.size()]);
        bytes.append(reinterpret_cast<const char*>(corners.back().data()), 12);
      }
      bytes.append(2, '\0');
    }
    const fs::path path = dir.path() / "soup.stl";
    std::ofstream(path, std::ios::binary) << bytes;

    std::map<std::array<float, 3>, std::int64_t> first_id;  // 0.f == -0.f in the map's ordering too
    std::vector<std::int64_t> expected;
    for (const auto& c : corners) expected.push_back(first_id.emplace(c, first_id.size()).first->second);
    const MeshSoup soup = read_mesh_soup(path);
    ASSERT_EQ(soup.positions.size(), first_id.size()) << triangles;
    EXPECT_EQ(soup.indices, expected) << triangles;
    for (const auto& [point, id] : first_id) {
      EXPECT_EQ(soup.positions[id], Vec3(point[0], point[1], point[2]));
      for (int a = 0; a < 3; ++a) EXPECT_FALSE(std::signbit(soup.positions[id][a]) && point[a] == 0.f);
    }
  }
}

}  // namespace
}  // namespace r3m
