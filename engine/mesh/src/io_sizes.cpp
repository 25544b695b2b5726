// OpenMesh's PLY/OFF/STL readers keep reading past the end of a truncated
// file and hand back uninitialised values. Before parsing, compare what the
// header declares with what the file holds, so truncation is an error.
#include "io_sizes.h"

#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "r3m/core/errors.h"

namespace r3m {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void truncated(const fs::path& path, const std::string& detail) {
  throw ParseError("'" + path.string() + "' is truncated or corrupt: " + detail);
}

// Non-empty lines that are not comments.
std::size_t count_data_lines(std::istream& in) {
  std::size_t lines = 0;
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first != std::string::npos && line[first] != '#') ++lines;
  }
  return lines;
}

std::size_t ply_type_size(const std::string& type) {
  static const std::map<std::string, std::size_t> sizes = {
      {"char", 1},  {"uchar", 1},  {"int8", 1},   {"uint8", 1},   {"short", 2},   {"ushort", 2},
      {"int16", 2}, {"uint16", 2}, {"int", 4},    {"uint", 4},    {"int32", 4},   {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::size_t min_bytes = 0;  // per element; a list counts its length field plus 3 items
};

void check_ply(const fs::path& path, std::size_t file_size) {
  std::ifstream in(path, std::ios::binary);
  std::string line, format;
  std::vector<PlyElement> elements;
  std::size_t header_bytes = 0;
  while (std::getline(in, line)) {
    header_bytes += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "format") {
      words >> format;
    } else if (keyword == "element") {
      PlyElement e;
      words >> e.name >> e.count;
      elements.push_back(e);
    } else if (keyword == "property" && !elements.empty()) {
      std::string type, count_type, item_type;
      words >> type;
      if (type == "list") {
        words >> count_type >> item_type;
        elements.back().min_bytes += ply_type_size(count_type) + 3 * ply_type_size(item_type);
      } else {
        elements.back().min_bytes += ply_type_size(type);
      }
    } else if (keyword == "end_header") {
      break;
    }
  }
  if (line != "end_header") return;  // no header: the reader reports it
  std::size_t needed_lines = 0, needed_bytes = 0;
  for (const auto& e : elements) {
    needed_lines += e.count;
    needed_bytes += e.count * e.min_bytes;
  }
  if (format == "ascii") {
    const std::size_t lines = count_data_lines(in);
    if (lines < needed_lines) {
      truncated(path, "the header declares " + std::to_string(needed_lines) + " element lines, the file has " +
                          std::to_string(lines));
    }
  } else if (file_size < header_bytes + needed_bytes) {
    truncated(path, "the header declares at least " + std::to_string(header_bytes + needed_bytes) +
                        " bytes, the file has " + std::to_string(file_size));
  }
}

void check_off(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  in >> magic;
  if (magic.find("OFF") == std::string::npos) return;  // the reader reports it
  std::string rest;
  std::getline(in, rest);
  if (rest.find("BINARY") != std::string::npos) return;
  std::size_t n_vertices = 0, n_faces = 0;
  std::string line;
  // The counts line may follow on the magic line or on the next data line.
  std::istringstream counts(rest);
  if (!(counts >> n_vertices >> n_faces)) {
    while (std::getline(in, line)) {
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      std::istringstream(line) >> n_vertices >> n_faces;
      break;
    }
  }
  const std::size_t lines = count_data_lines(in);
  if (lines < n_vertices + n_faces) {
    truncated(path, "the header declares " + std::to_string(n_vertices) + " vertices and " +
                        std::to_string(n_faces) + " faces, the file has " + std::to_string(lines) + " data lines");
  }
}

void check_stl(const fs::path& path, std::size_t file_size) {
  std::ifstream in(path, std::ios::binary);
  char head[84] = {};
  in.read(head, sizeof head);
  const bool ascii = std::strncmp(head, "solid", 5) == 0;
  std::uint32_t triangles = 0;
  std::memcpy(&triangles, head + 80, sizeof triangles);
  const bool binary_size_matches = file_size == 84 + 50ull * triangles;
  if (ascii && !binary_size_matches) {
    in.seekg(0);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("endsolid") == std::string::npos) truncated(path, "an ASCII STL without 'endsolid'");
    return;
  }
  if (file_size < 84 || file_size < 84 + 50ull * triangles) {
    truncated(path, "a binary STL declaring " + std::to_string(triangles) + " triangles needs " +
                        std::to_string(84 + 50ull * triangles) + " bytes, the file has " + std::to_string(file_size));
  }
}

}  // namespace

void check_declared_sizes(const fs::path& path, const std::string& extension) {
  const std::size_t size = fs::file_size(path);
  if (extension == "ply") check_ply(path, size);
  if (extension == "off") check_off(path);
  if (extension == "stl") check_stl(path, size);
}

}  // namespace r3m
