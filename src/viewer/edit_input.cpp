#include "src/viewer/edit_input.hpp"

#include <cmath>

namespace occ::viewer {

EditMode::EditMode(TourEditor& editor, Session& session, ViewerInput& input, InputConfig config)
    : editor_(editor), session_(session), input_(input), config_(config) {
  tour_ = editor_.snapshot();
  input_.setAutorotateAllowed(false);  // the view holds still while it is edited
}

void EditMode::changed() {
  tour_ = editor_.snapshot();
  session_.replaceTour(tour_);
  ++revision_;
}

void EditMode::result(const std::string& refusal) {
  messageError_ = !refusal.empty();
  if (refusal.empty()) {
    changed();
    message_ = editor_.lastAction();
  } else {
    message_ = "refused: " + refusal;
  }
}

Vec2d EditMode::placeForNew() const {
  if (cursorKnown_)
    if (auto a = anglesAt(session_, cursorX_, cursorY_)) return *a;
  const Camera c = session_.camera();
  return {c.yaw, c.pitch};
}

int EditMode::hotspotUnderCursorOrFocus() const {
  if (cursorKnown_) {
    const int h = session_.pick(cursorX_, cursorY_);
    if (h >= 0) return h;
  }
  return input_.focused();
}

bool EditMode::key(Key k, bool down) {
  if (box_ != Box::None) {
    // The box has the keyboard; Esc closes it. Releases still reach the viewer (a key held
    // when the box opened must not stick).
    if (!down) return false;
    if (k == Key::Quit) closeBox();
    return true;
  }
  if (k != Key::Quit && down) quitWarned_ = false;
  switch (k) {
    case Key::AddLink:
    case Key::AddInfo:
    case Key::DeleteHotspot:
    case Key::SetStartView:
    case Key::SetNorth:
    case Key::Undo:
    case Key::Redo:
    case Key::Save:
      break;
    case Key::Quit:
      if (!down || !editor_.modified() || quitWarned_) return false;
      quitWarned_ = true;
      messageError_ = true;
      message_ = "unsaved edits: Ctrl+S saves them, Esc again quits without saving";
      return true;
    default:
      return false;
  }
  if (!down) return true;
  const int node = session_.currentNode();
  switch (k) {
    case Key::AddLink:
    case Key::AddInfo:
      if (session_.inTransition()) {
        result("wait for the transition to end");
        break;
      }
      boxAngles_ = placeForNew();
      box_ = k == Key::AddLink ? Box::Target : Box::Info;
      messageError_ = false;
      message_ = k == Key::AddLink ? "link: choose its target (list or mini map), Esc cancels"
                                   : "info: type its title and text, Esc cancels";
      break;
    case Key::DeleteHotspot: {
      const int h = hotspotUnderCursorOrFocus();
      if (h < 0)
        result("no hotspot under the cursor (or focused with Tab) to delete");
      else
        result(editor_.deleteHotspot(node, h));
      break;
    }
    case Key::SetStartView:
      result(editor_.setStartView(node, session_.camera()));
      break;
    case Key::SetNorth:
      result(editor_.setNorth(node, session_.camera().yaw));
      break;
    case Key::Undo:
    case Key::Redo:
      if (k == Key::Undo ? editor_.undo() : editor_.redo())
        result("");
      else
        result(k == Key::Undo ? "nothing to undo" : "nothing to redo");
      break;
    case Key::Save: {
      const TourEditor::SaveResult r = editor_.save();
      problems_ = r.problems;
      messageError_ = !r.saved || r.errors > 0;
      message_ = r.saved ? editor_.lastAction() : "not saved: " + r.error;
      break;
    }
    default:
      break;
  }
  return true;
}

void EditMode::chooseTarget(int node) {
  if (box_ != Box::Target) return;
  if (node < 0 || node >= int(tour_->nodes.size())) return;
  const std::string refusal = editor_.addLink(session_.currentNode(), boxAngles_.x, boxAngles_.y,
                                              tour_->nodes[std::size_t(node)].id);
  result(refusal);
  if (refusal.empty()) box_ = Box::None;
}

void EditMode::addInfo(const std::string& title, const std::string& text) {
  if (box_ != Box::Info) return;
  const std::string refusal =
      editor_.addInfo(session_.currentNode(), boxAngles_.x, boxAngles_.y, title, text);
  result(refusal);
  if (refusal.empty()) box_ = Box::None;
}

void EditMode::closeBox() {
  if (box_ == Box::None) return;
  box_ = Box::None;
  messageError_ = false;
  message_ = "cancelled";
}

bool EditMode::mouseButton(bool down, double x, double y, double time) {
  cursorX_ = x, cursorY_ = y, cursorKnown_ = true;
  // While a box waits for its answer the view is not clicked: following a link now would put
  // the new hotspot into another node.
  if (box_ != Box::None) return true;
  if (down) {
    pressHotspot_ = !session_.inTransition() ? session_.pick(x, y) : -1;
    dragging_ = false;
    pressX_ = x, pressY_ = y, pressTime_ = time;
    return pressHotspot_ >= 0;
  }
  if (pressHotspot_ < 0) return false;
  const bool dragged = dragging_;
  if (!dragged) input_.mouseButton(true, pressX_, pressY_, pressTime_);  // a click after all
  pressHotspot_ = -1;
  dragging_ = false;
  return dragged;
}

bool EditMode::mouseMove(double x, double y, double) {
  cursorX_ = x, cursorY_ = y, cursorKnown_ = true;
  if (pressHotspot_ < 0) return false;
  const bool first = !dragging_;
  if (first && std::hypot(x - pressX_, y - pressY_) < config_.clickSlop) return true;
  dragging_ = true;
  if (auto a = anglesAt(session_, x, y))
    result(editor_.moveHotspot(session_.currentNode(), pressHotspot_, a->x, a->y, !first));
  return true;
}

}  // namespace occ::viewer
