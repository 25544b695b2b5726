#include "read_context.h"

namespace r3m::mesh_io {

std::string ReadContext::where(std::size_t line, std::size_t column) const {
  if (line == 0) return file();
  std::string out = source_ + " line " + std::to_string(line);
  if (column > 0) out += ", column " + std::to_string(column);
  return out + ": ";
}

void ReadContext::defect(std::size_t line, const std::string& what, const std::string& detail, const char* action) {
  if (!lenient_) throw RecoverableDefectError(where(line) + what + detail);
  for (Defect& d : defects_) {
    if (d.what == what) {
      ++d.count;
      return;
    }
  }
  defects_.push_back({what, action, line, 1});
}

std::vector<std::string> ReadContext::warnings() const {
  std::vector<std::string> out;
  for (const Defect& d : defects_) {
    std::string w = "lenient read: " + std::to_string(d.count) + " x " + d.what + " " + d.action;
    if (d.first_line > 0) w += " (first at line " + std::to_string(d.first_line) + ")";
    out.push_back(std::move(w));
  }
  return out;
}

}  // namespace r3m::mesh_io
