// occ view TOUR --edit: the keys and the mouse of the edit mode, free of GLFW and OpenGL like
// ViewerInput (src/viewer/input.hpp), over the tour editor of engine/author/edit_model.hpp. The
// window gives every key and mouse event to EditMode first and to ViewerInput only when the edit
// mode leaves it; the HUD draws the boxes and lines it asks for (src/viewer/edit_hud.cpp). Tested
// without a display (tests/viewer/edit_input_test.cpp).
#pragma once

#include "engine/author/edit_model.hpp"
#include "src/viewer/input.hpp"

#include <memory>
#include <string>
#include <vector>

namespace occ::viewer {

class EditMode {
 public:
  // What the HUD must ask for before an edit can be made.
  enum class Box {
    None,
    Target,  // the target of a new link: a list of the nodes (or a click on the mini map)
    Info,    // the title and text of a new info hotspot
  };

  EditMode(TourEditor& editor, Session& session, ViewerInput& input, InputConfig config = {});

  // A key (after applyModifiers) pressed or released. True when the edit mode took it and the
  // viewer must not act on it: the edit keys, and every key while a box is open (Esc closes
  // it). Esc with unsaved edits only warns; a second Esc quits.
  bool key(Key k, bool down);
  // The left button and the cursor (frame pixels). A press on a hotspot and a drag move the
  // hotspot (true: taken, the view does not turn); a press and release without a drag is a click
  // as without the edit mode (the release returns false, so the viewer gets it). While a box is
  // open the buttons are taken (the view is not clicked).
  bool mouseButton(bool down, double x, double y, double time);
  bool mouseMove(double x, double y, double time);

  // ---- The boxes ---------------------------------------------------------------------------
  Box box() const { return box_; }
  Vec2d boxAngles() const { return boxAngles_; }  // (yaw, pitch) of the hotspot to add
  // Answers: the link's target (a node index; a refusal shows as the message), the info
  // hotspot's title and text. Each closes the box when the edit is made.
  void chooseTarget(int node);
  void addInfo(const std::string& title, const std::string& text);
  void closeBox();

  // ---- For the HUD -------------------------------------------------------------------------
  const std::string& message() const { return message_; }
  bool messageIsError() const { return messageError_; }
  const std::vector<Diagnostic>& problems() const { return problems_; }  // of the last save
  int dragged() const { return dragging_ ? pressHotspot_ : -1; }
  const TourEditor& editor() const { return editor_; }
  // The edited tour as the session walks it; revision() counts its changes.
  const std::shared_ptr<const Tour>& tour() const { return tour_; }
  long revision() const { return revision_; }

 private:
  void result(const std::string& refusal);  // "" done: the session gets the edited tour
  void changed();
  Vec2d placeForNew() const;  // under the cursor, else the view's centre
  int hotspotUnderCursorOrFocus() const;

  TourEditor& editor_;
  Session& session_;
  ViewerInput& input_;
  InputConfig config_;
  Box box_ = Box::None;
  Vec2d boxAngles_{0.0, 0.0};
  std::string message_;
  bool messageError_ = false;
  std::vector<Diagnostic> problems_;
  std::shared_ptr<const Tour> tour_;
  long revision_ = 0;
  bool quitWarned_ = false;
  // A press on a hotspot: it is dragged once the cursor leaves clickSlop.
  int pressHotspot_ = -1;
  bool dragging_ = false;
  double pressX_ = 0, pressY_ = 0, pressTime_ = 0, cursorX_ = -1, cursorY_ = -1;
  bool cursorKnown_ = false;
};

}  // namespace occ::viewer
