#include "settings.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include <nlohmann/json.hpp>

#include "r3m/core/atomic_file.h"

namespace r3m::viewer {

namespace fs = std::filesystem;
using nlohmann::json;

void AppSettings::remember_mesh(const std::string& path) {
  recent_meshes.erase(std::remove(recent_meshes.begin(), recent_meshes.end(), path), recent_meshes.end());
  recent_meshes.insert(recent_meshes.begin(), path);
  if (recent_meshes.size() > kMaxRecent) recent_meshes.resize(kMaxRecent);
  last_mesh = path;
}

fs::path default_settings_dir() {
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg) return fs::path(xdg) / "textr3mesh";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".config" / "textr3mesh";
  return fs::current_path() / ".textr3mesh";
}

fs::path default_output_root() {
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg) return fs::path(xdg) / "textr3mesh" / "runs";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".local/share/textr3mesh/runs";
  return fs::current_path() / "runs";
}

namespace {

json to_json(const AppSettings& s) {
  return {{"last_mesh", s.last_mesh},
          {"prompt", s.prompt},
          {"image_prompt", s.image_prompt},
          {"target_mesh", s.target_mesh},
          {"model", s.model},
          {"vocab", s.vocab},
          {"recent_meshes", s.recent_meshes},
          {"window", {{"x", s.window_x}, {"y", s.window_y}, {"width", s.window_width}, {"height", s.window_height}}},
          {"output_root", s.output_root},
          {"autosave_minutes", s.autosave_minutes},
          {"lenient_read", s.lenient_read},
          {"panels",
           {{"left_width", s.left_panel_width},
            {"right_width", s.right_panel_width},
            {"left_collapsed", s.left_panel_collapsed},
            {"right_collapsed", s.right_panel_collapsed}}}};
}

template <typename T>
void read(const json& j, const char* key, T& value) {
  if (j.contains(key)) value = j.at(key).get<T>();
}

AppSettings from_json(const json& j) {
  AppSettings s;
  read(j, "last_mesh", s.last_mesh);
  read(j, "prompt", s.prompt);
  read(j, "image_prompt", s.image_prompt);
  read(j, "target_mesh", s.target_mesh);
  read(j, "model", s.model);
  read(j, "vocab", s.vocab);
  read(j, "recent_meshes", s.recent_meshes);
  read(j, "output_root", s.output_root);
  // "runs" was the default every earlier settings.json stored, not a choice:
  // it now means the default root ("./runs" keeps the current directory).
  if (s.output_root == "runs" || s.output_root.empty()) s.output_root = default_output_root().string();
  read(j, "autosave_minutes", s.autosave_minutes);
  read(j, "lenient_read", s.lenient_read);
  if (j.contains("panels")) {
    const json& p = j.at("panels");
    for (auto [key, width] : {std::pair{"left_width", &s.left_panel_width}, {"right_width", &s.right_panel_width}})
      read(p, key, *width);
    for (auto [key, on] :
         {std::pair{"left_collapsed", &s.left_panel_collapsed}, {"right_collapsed", &s.right_panel_collapsed}})
      read(p, key, *on);
  }
  if (j.contains("window")) {
    const json& w = j.at("window");
    read(w, "x", s.window_x);
    read(w, "y", s.window_y);
    read(w, "width", s.window_width);
    read(w, "height", s.window_height);
  }
  s.window_width = std::clamp(s.window_width, 320, 16384);
  s.window_height = std::clamp(s.window_height, 240, 16384);
  s.autosave_minutes = std::clamp(s.autosave_minutes, 0, 24 * 60);
  for (float* w : {&s.left_panel_width, &s.right_panel_width})
    *w = std::isfinite(*w) ? std::clamp(*w, 0.0f, 4096.0f) : 0.0f;  // 0: the default for the window
  if (s.recent_meshes.size() > AppSettings::kMaxRecent) s.recent_meshes.resize(AppSettings::kMaxRecent);
  return s;
}

}  // namespace

AppSettings load_settings(const fs::path& file, std::string* warning) {
  std::ifstream in(file);
  if (!in) return {};
  try {
    return from_json(json::parse(in));
  } catch (const json::exception& e) {
    if (warning) *warning = "settings '" + file.string() + "' are unreadable (" + e.what() + "); using defaults";
    return {};
  }
}

void save_settings(const AppSettings& settings, const fs::path& file) {
  fs::create_directories(file.parent_path());
  write_file_atomically(file, to_json(settings).dump(2) + "\n");
}

}  // namespace r3m::viewer
