#pragma once
#include <filesystem>
#include <string>

namespace r3m {

/// Throws ParseError when a PLY, OFF or STL file holds less data than its
/// header declares (a truncated file). Other extensions pass.
void check_declared_sizes(const std::filesystem::path& path, const std::string& extension);

}  // namespace r3m
