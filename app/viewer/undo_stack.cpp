#include "undo_stack.h"

#include "r3m/core/errors.h"

namespace r3m::viewer {

void UndoStack::record(FieldEdit edit) {
  if (edit.before == edit.after) return;
  done_.push_back(std::move(edit));
  undone_.clear();
}

FieldEdit UndoStack::undo() {
  if (done_.empty()) throw InputError("nothing to undo");
  FieldEdit edit = std::move(done_.back());
  done_.pop_back();
  undone_.push_back(edit);
  return edit;
}

FieldEdit UndoStack::redo() {
  if (undone_.empty()) throw InputError("nothing to redo");
  FieldEdit edit = std::move(undone_.back());
  undone_.pop_back();
  done_.push_back(edit);
  return edit;
}

}  // namespace r3m::viewer
