#pragma once
/// An ImGui-drawn file browser (no desktop dialog to depend on): folders,
/// then the files with the wanted extensions; Up, a typed path, a click to
/// select, Enter or a double-click to open. The listing logic is separate
/// from the drawing so tests can check it without a frame.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <imgui.h>

namespace r3m::viewer {

struct BrowserEntry {
  std::string name;
  bool folder = false;
  bool operator==(const BrowserEntry& o) const { return name == o.name && folder == o.folder; }
};

/// `folder`'s subfolders, then its files whose extension (any case) is one
/// of `extensions` (".obj"; empty = every file), each group by name; hidden
/// (dot) entries left out. An unreadable folder: empty, and `error` says why.
std::vector<BrowserEntry> list_folder(const std::filesystem::path& folder, const std::vector<std::string>& extensions,
                                      std::string* error);

struct FileBrowserOptions {
  std::string title = "Open mesh";
  std::vector<std::string> extensions = {".obj", ".ply", ".off", ".stl"};
};

class FileBrowser {
 public:
  /// Shows the browser in `start` (a file's folder if a file; the working
  /// folder if it does not exist).
  void open(const std::filesystem::path& start, FileBrowserOptions options = {});
  void close() { open_ = false; }
  bool is_open() const { return open_; }

  /// Draws the browser window while open; the chosen file, once.
  std::optional<std::string> Draw();

  /// Lists `folder`; a folder that cannot be read keeps the current listing and sets error().
  void enter(const std::filesystem::path& folder);
  void up() { enter(folder_.parent_path()); }
  /// A folder entry is entered; a file entry is the choice.
  std::optional<std::string> activate(std::size_t index);
  /// The typed path (relative to the folder shown; ~ is home): a folder is
  /// entered, a file is the choice, anything else sets error().
  std::optional<std::string> submit(const std::string& typed);

  const std::filesystem::path& folder() const { return folder_; }
  const std::vector<BrowserEntry>& entries() const { return entries_; }
  int selected() const { return selected_; }
  const std::string& error() const { return error_; }
  /// Where the path field and entry i were last drawn (screen points), for tests.
  ImVec2 path_field_center() const { return path_center_; }
  ImVec2 entry_center(std::size_t i) const { return i < centers_.size() ? centers_[i] : ImVec2(-1, -1); }

 private:
  std::optional<std::string> draw_entries();
  std::optional<std::string> handle_keys();
  void select(int index);

  FileBrowserOptions options_;
  std::filesystem::path folder_;
  std::vector<BrowserEntry> entries_;
  std::vector<ImVec2> centers_;
  std::string typed_, error_;
  ImVec2 path_center_{-1, -1};
  int selected_ = -1;
  bool open_ = false;
};

}  // namespace r3m::viewer
