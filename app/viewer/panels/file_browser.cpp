#include "panels/file_browser.h"

#include <imgui_stdlib.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>

namespace r3m::viewer {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool wanted(const fs::path& file, const std::vector<std::string>& extensions) {
  if (extensions.empty()) return true;
  const std::string ext = lower(file.extension().string());
  return std::find(extensions.begin(), extensions.end(), ext) != extensions.end();
}

// "~" and "~/..." name the home folder, as in a shell.
fs::path expand_home(const std::string& typed) {
  const char* home = std::getenv("HOME");
  if (home && (typed == "~" || typed.rfind("~/", 0) == 0)) {
    return fs::path(home) / typed.substr(std::min<std::size_t>(2, typed.size()));
  }
  return typed;
}

}  // namespace

std::vector<BrowserEntry> list_folder(const fs::path& folder, const std::vector<std::string>& extensions,
                                      std::string* error) {
  std::vector<BrowserEntry> folders, files;
  std::error_code ec;
  for (fs::directory_iterator it(folder, fs::directory_options::skip_permission_denied, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::error_code type_ec;  // a dangling link is neither: left out
    if (it->is_directory(type_ec)) {
      folders.push_back({name, true});
    } else if (it->is_regular_file(type_ec) && wanted(it->path(), extensions)) {
      files.push_back({name, false});
    }
  }
  if (ec) {
    if (error) *error = "cannot list " + folder.string() + ": " + ec.message();
    return {};
  }
  const auto by_name = [](const BrowserEntry& a, const BrowserEntry& b) { return a.name < b.name; };
  std::sort(folders.begin(), folders.end(), by_name);
  std::sort(files.begin(), files.end(), by_name);
  folders.insert(folders.end(), files.begin(), files.end());
  return folders;
}

void FileBrowser::open(const fs::path& start, FileBrowserOptions options) {
  options_ = std::move(options);
  std::error_code ec;
  fs::path folder = fs::is_directory(start, ec) ? start : start.parent_path();
  if (folder.empty() || !fs::is_directory(folder, ec)) folder = fs::current_path(ec);
  open_ = true;
  error_.clear();
  enter(fs::absolute(folder, ec));
}

void FileBrowser::enter(const fs::path& folder) {
  std::string error;
  std::vector<BrowserEntry> entries = list_folder(folder, options_.extensions, &error);
  if (!error.empty()) {
    error_ = error;
    return;
  }
  folder_ = folder.lexically_normal();
  if (folder_.has_parent_path() && folder_.filename().empty()) folder_ = folder_.parent_path();  // no trailing '/'
  entries_ = std::move(entries);
  typed_ = folder_.string();
  selected_ = -1;
  error_.clear();
}

std::optional<std::string> FileBrowser::activate(std::size_t index) {
  if (index >= entries_.size()) return std::nullopt;
  const BrowserEntry entry = entries_[index];
  if (entry.folder) {
    enter(folder_ / entry.name);
    return std::nullopt;
  }
  open_ = false;
  return (folder_ / entry.name).string();
}

std::optional<std::string> FileBrowser::submit(const std::string& typed) {
  fs::path path = expand_home(typed);
  if (path.is_relative()) path = folder_ / path;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    enter(path);
    return std::nullopt;
  }
  if (!fs::is_regular_file(path, ec)) {
    error_ = "no such file or folder: " + path.string();
    return std::nullopt;
  }
  open_ = false;
  return path.lexically_normal().string();
}

void FileBrowser::select(int index) {
  if (entries_.empty()) return;
  selected_ = std::clamp(index, 0, static_cast<int>(entries_.size()) - 1);
  typed_ = (folder_ / entries_[static_cast<std::size_t>(selected_)].name).string();
}

// Arrows move the selection, Enter opens it, Backspace goes up, Esc closes;
// only while no field is being typed into (the path field has its own Enter).
std::optional<std::string> FileBrowser::handle_keys() {
  if (!ImGui::IsWindowFocused(ImGuiFocusedFlags_RootAndChildWindows)) return std::nullopt;
  ImGui::CaptureKeyboardFromApp(true);  // the viewer's shortcuts stay out of it
  if (ImGui::IsAnyItemActive()) return std::nullopt;
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_DownArrow))) select(selected_ + 1);
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_UpArrow))) select(selected_ - 1);
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Backspace), false)) up();
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false)) open_ = false;
  if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Enter), false)) {
    return selected_ >= 0 ? activate(static_cast<std::size_t>(selected_)) : submit(typed_);
  }
  return std::nullopt;
}

std::optional<std::string> FileBrowser::draw_entries() {
  std::optional<std::string> chosen;
  const float footer = ImGui::GetFrameHeightWithSpacing() + ImGui::GetTextLineHeightWithSpacing();
  ImGui::BeginChild("##entries", ImVec2(0, -footer), true);
  centers_.assign(entries_.size(), ImVec2(-1, -1));
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const bool folder = entries_[i].folder;
    const std::string label = folder ? entries_[i].name + "/" : entries_[i].name;
    if (folder) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.55f, 0.75f, 1.0f, 1.0f));
    bool activated = false;
    if (ImGui::Selectable(label.c_str(), selected_ == static_cast<int>(i), ImGuiSelectableFlags_AllowDoubleClick)) {
      select(static_cast<int>(i));
      activated = ImGui::IsMouseDoubleClicked(0);
    }
    if (folder) ImGui::PopStyleColor();
    const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
    centers_[i] = ImVec2(0.5f * (lo.x + hi.x), 0.5f * (lo.y + hi.y));
    if (activated) {
      chosen = activate(i);
      break;  // a folder entered replaced the list
    }
  }
  if (entries_.empty()) ImGui::TextDisabled("no folders or matching files here");
  ImGui::EndChild();
  return chosen;
}

std::optional<std::string> FileBrowser::Draw() {
  if (!open_) return std::nullopt;
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowSize(ImVec2(std::min(560.0f, io.DisplaySize.x - 20), std::min(440.0f, io.DisplaySize.y - 20)),
                           ImGuiCond_Appearing);
  ImGui::SetNextWindowPos(ImVec2(0.5f * io.DisplaySize.x, 0.5f * io.DisplaySize.y), ImGuiCond_Appearing,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowFocus();  // in front of the side columns while it is open
  ImGui::SetNextWindowBgAlpha(1.0f);  // the style's translucent windows let the mesh show through the names
  std::optional<std::string> chosen;
  if (ImGui::Begin(options_.title.c_str(), &open_, ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings)) {
    if (ImGui::Button("Up")) up();
    ImGui::SameLine();
    ImGui::SetNextItemWidth(-1);
    const bool typed_enter = ImGui::InputText("##path", &typed_, ImGuiInputTextFlags_EnterReturnsTrue);
    if (typed_enter) chosen = submit(typed_);
    const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
    path_center_ = ImVec2(0.5f * (lo.x + hi.x), 0.5f * (lo.y + hi.y));
    if (!error_.empty()) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "%s", error_.c_str());
    if (!chosen) chosen = draw_entries();
    std::string filter;
    for (const std::string& ext : options_.extensions) filter += (filter.empty() ? "" : " ") + ext;
    ImGui::TextDisabled("showing folders and %s", filter.empty() ? "every file" : filter.c_str());
    const bool can_open = selected_ >= 0 && !entries_[static_cast<std::size_t>(selected_)].folder;
    if (!can_open) ImGui::BeginDisabled();
    if (ImGui::Button("Open") && can_open && !chosen) chosen = activate(static_cast<std::size_t>(selected_));
    if (!can_open) ImGui::EndDisabled();
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) open_ = false;
    if (!chosen && !typed_enter) chosen = handle_keys();  // that Enter was the field's
  }
  ImGui::End();
  return chosen;
}

}  // namespace r3m::viewer
