// Every kind of bad input gets its own exception type and a message naming
// the file and the problem; nothing crashes (this suite also runs under ASan/UBSan).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/primitives.h"
#include "../common/temp_dir.h"

namespace r3m {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// Expects load_mesh to throw exactly `Expected` with `needle` in the message.
template <typename Expected>
void expect_load_error(const fs::path& path, const std::string& needle) {
  try {
    load_mesh(path);
    FAIL() << "no error for " << path;
  } catch (const Expected& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos) << "message names the file";
  }
}

const std::string kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

TEST(BadInput, MissingPath) { expect_load_error<FileNotFoundError>("/nonexistent/dir/mesh.obj", "does not exist"); }

TEST(BadInput, Directory) {
  TempDir dir;
  fs::create_directory(dir.path() / "folder.obj");
  expect_load_error<NotAFileError>(dir.path() / "folder.obj", "not a regular file");
}

TEST(BadInput, EmptyFile) {
  TempDir dir;
  expect_load_error<EmptyMeshError>(dir.write("empty.obj", ""), "empty file");
}

TEST(BadInput, BinaryGarbageObj) {
  TempDir dir;
  std::string garbage(4096, '\0');
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>((i * 7919 + 13) % 256);
  expect_load_error<ParseError>(dir.write("garbage.obj", garbage), "binary data");
}

TEST(BadInput, BinaryGarbagePly) {
  TempDir dir;
  expect_load_error<ParseError>(dir.write("garbage.ply", std::string(2000, '\x9c')), "first line must be 'ply'");
}

TEST(BadInput, TextThatIsNotObj) {
  TempDir dir;
  // Not "unknown OBJ directive ... --lenient": the lenient read fails too, so its error is the one given.
  expect_load_error<ParseError>(dir.write("letter.obj", "Dear user,\nthis is not a mesh.\n"), "not an OBJ mesh");
}

TEST(BadInput, TruncatedBinaryPly) {
  TempDir dir;
  const fs::path whole = dir.path() / "whole.ply";
  save_mesh(make_icosphere(2), whole);
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  expect_load_error<ParseError>(dir.write("cut.ply", bytes.substr(0, bytes.size() / 2)), "truncated");
}

TEST(BadInput, TruncatedOff) {
  TempDir dir;
  // The header promises 2 faces; the file stops inside the vertex list.
  expect_load_error<ParseError>(dir.write("cut.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1"), "truncated");
}

TEST(BadInput, NanCoordinate) {
  TempDir dir;
  expect_load_error<NonFiniteError>(dir.write("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "line 1");
}

TEST(BadInput, InfCoordinateInBinaryPly) {
  TempDir dir;
  Mesh mesh = make_cube();
  mesh.tri().set_point(TriMesh::VertexHandle(3), Vec3(0.f, std::numeric_limits<float>::infinity(), 0.f));
  save_mesh(mesh, dir.path() / "inf.ply");
  expect_load_error<NonFiniteError>(dir.path() / "inf.ply", "vertex 3");
}

TEST(BadInput, MalformedCoordinate) {
  TempDir dir;
  expect_load_error<ParseError>(dir.write("word.obj", "v 0 zero 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "line 1");
}

TEST(BadInput, FaceIndexOutOfRange) {
  TempDir dir;
  expect_load_error<IndexRangeError>(dir.write("range.obj", kTriangle + "f 1 2 9\n"), "vertex 8");
}

TEST(BadInput, ZeroFaces) {
  TempDir dir;
  expect_load_error<EmptyMeshError>(dir.write("points.obj", kTriangle), "no faces");
}

TEST(BadInput, OnlyDegenerateFaces) {
  TempDir dir;
  expect_load_error<EmptyMeshError>(dir.write("flat.obj", kTriangle + "v 2 0 0\nf 1 2 4\n"), "no usable faces");
}

TEST(BadInput, UnsupportedExtension) {
  TempDir dir;
  expect_load_error<UnsupportedFormatError>(dir.write("mesh.fbx", "whatever"), ".fbx");
}

TEST(BadOutput, UnsupportedExtensionWritesNothing) {
  TempDir dir;
  EXPECT_THROW(save_mesh(make_cube(), dir.path() / "cube.stl"), UnsupportedFormatError);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(BadOutput, MissingFolder) {
  TempDir dir;
  EXPECT_THROW(save_mesh(make_cube(), dir.path() / "no" / "cube.obj"), FileAccessError);
}

TEST(BadOutput, FailedWriteKeepsOldFile) {
  TempDir dir;
  const fs::path target = dir.write("keep.obj", "old content");
  EXPECT_THROW(write_file_atomically(target, [](std::ostream& out) {
                 out << "partial";
                 throw ConfigError("interrupted");
               }),
               ConfigError);
  std::ifstream in(target);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "old content");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1) << "no temp file left";
}

}  // namespace
}  // namespace r3m
