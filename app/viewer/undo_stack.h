#pragma once
/// Ctrl+Z / Ctrl+Shift+Z over prompt and hyperparameter edits. An edit is a
/// config field with its JSON value before and after ("prompts" included).
#include <string>
#include <vector>

namespace r3m::viewer {

struct FieldEdit {
  std::string field;          ///< dotted config field name
  std::string before, after;  ///< JSON values
};

class UndoStack {
 public:
  /// Records an edit that has been applied; clears the redo side. Edits that
  /// change nothing are dropped.
  void record(FieldEdit edit);
  bool can_undo() const { return !done_.empty(); }
  bool can_redo() const { return !undone_.empty(); }
  /// The edit to revert (apply its `before`); moves it to the redo side.
  FieldEdit undo();
  /// The edit to apply again (its `after`).
  FieldEdit redo();
  std::size_t size() const { return done_.size(); }

 private:
  std::vector<FieldEdit> done_, undone_;
};

}  // namespace r3m::viewer
