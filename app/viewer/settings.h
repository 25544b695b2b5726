#pragma once
/// What the viewer remembers between sessions (beside ImGui's imgui.ini):
/// last mesh, prompt, model paths, recent files, window placement.
#include <filesystem>
#include <string>
#include <vector>

namespace r3m::viewer {

/// Where run folders go unless the user chose otherwise:
/// $XDG_DATA_HOME/textr3mesh/runs, else ~/.local/share/textr3mesh/runs (not
/// the current directory, where they used to pile up unseen).
std::filesystem::path default_output_root();

struct AppSettings {
  std::string last_mesh;
  std::string prompt;
  std::string image_prompt;
  std::string target_mesh;                 ///< the Prompt panel's target, restored on launch while the file exists
  std::string model, vocab;                ///< CLIP files ("" = the fetch-model cache)
  std::vector<std::string> recent_meshes;  ///< newest first, at most kMaxRecent
  int window_x = -1, window_y = -1;        ///< -1 = let the window manager place it
  int window_width = 1280, window_height = 800;
  std::string output_root = default_output_root().string();  ///< run folders go below it
  int autosave_minutes = 10;         ///< a live run's folder is rewritten this often (0 = never)
  bool lenient_read = false;         ///< accept recoverable file defects, listing each (docs/mesh.md)
  /// The side columns (ImGui points; 0 = sized from the window) and whether each is collapsed to its rail.
  float left_panel_width = 0.0f, right_panel_width = 0.0f;
  bool left_panel_collapsed = false, right_panel_collapsed = false;

  static constexpr std::size_t kMaxRecent = 8;
  /// Moves `path` to the front of recent_meshes.
  void remember_mesh(const std::string& path);
};

/// $XDG_CONFIG_HOME/textr3mesh, else $HOME/.config/textr3mesh.
std::filesystem::path default_settings_dir();

/// Reads settings.json; a missing file gives defaults. A corrupt one also
/// gives defaults and sets `warning` (the viewer must still open).
AppSettings load_settings(const std::filesystem::path& file, std::string* warning = nullptr);

/// Writes settings.json atomically (the folder is created).
void save_settings(const AppSettings& settings, const std::filesystem::path& file);

}  // namespace r3m::viewer
