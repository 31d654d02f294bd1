// The edit mode's part of the HUD (occ view --edit, src/viewer/edit_input.hpp): a window with
// the yaw and pitch under the cursor, what the last edit did (or why it was refused), the last
// save's lint problems and the keys; and the boxes an edit asks for (a link's target, an info
// hotspot's title and text).
#include "src/viewer/viewer.hpp"

#include <imgui.h>

#include <cstring>
#include <filesystem>

namespace occ::viewer {

// The walk follows the edits: the tour the HUD and the mini map show is the edited one.
void Viewer::syncEdits() {
  if (!edit_ || edit_->revision() == editRevision_) return;
  editRevision_ = edit_->revision();
  tour_ = edit_->tour();
  miniMap_ = layoutMiniMap(*tour_);
}

void Viewer::drawEditHud() {
  if (!edit_) return;
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(8.f, display.y - 8.f), ImGuiCond_Always, ImVec2(0.f, 1.f));
  ImGui::SetNextWindowBgAlpha(0.7f);
  ImGui::Begin("##edit", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav |
                   ImGuiWindowFlags_NoInputs);
  const TourEditor& e = edit_->editor();
  const std::string file = std::filesystem::path(e.path()).filename().string();
  ImGui::TextColored(ImVec4(1.f, 0.85f, 0.3f, 1.f), "EDIT %s%s", file.c_str(),
                     e.modified() ? " (not saved)" : "");
  if (const auto a = input_.cursorAngles())
    ImGui::Text("cursor: yaw %.2f  pitch %.2f", a->x, a->y);
  else
    ImGui::Text("cursor: off the view");
  const Camera c = session_.camera();
  ImGui::Text("view: yaw %.2f  pitch %.2f  fov %.1f   north %.2f", c.yaw, c.pitch, c.fov,
              session_.node().north);
  if (!edit_->message().empty()) {
    const ImVec4 col =
        edit_->messageIsError() ? ImVec4(1.f, 0.45f, 0.35f, 1.f) : ImVec4(0.6f, 1.f, 0.6f, 1.f);
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 40.f);
    ImGui::TextColored(col, "%s", edit_->message().c_str());
    ImGui::PopTextWrapPos();
  }
  // The last save's lint problems, the first few (occ lint TOUR lists them all).
  const auto& problems = edit_->problems();
  for (std::size_t i = 0; i < problems.size() && i < 6; ++i) {
    const Diagnostic& d = problems[i];
    const ImVec4 col = d.severity == Severity::Error ? ImVec4(1.f, 0.45f, 0.35f, 1.f)
                                                     : ImVec4(1.f, 0.8f, 0.3f, 1.f);
    ImGui::TextColored(col, "line %d: %s", d.line, d.message.c_str());
  }
  if (problems.size() > 6) ImGui::Text("... %zu more (occ lint)", problems.size() - 6);
  ImGui::TextDisabled("L link at cursor  I info at cursor  drag a hotspot to move it  Del delete");
  ImGui::TextDisabled("V start view = this view  N north = this view  Ctrl+Z / Ctrl+Y undo / redo");
  ImGui::TextDisabled("Ctrl+S save (and lint)");
  ImGui::End();
  drawEditBoxes();
}

void Viewer::drawEditBoxes() {
  const EditMode::Box box = edit_->box();
  const bool opened = box != shownBox_;
  shownBox_ = box;
  if (box == EditMode::Box::None) return;
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(0.92f);
  const Vec2d at = edit_->boxAngles();
  if (box == EditMode::Box::Target) {
    ImGui::Begin("New link", nullptr,
                 ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse |
                     ImGuiWindowFlags_NoSavedSettings);
    ImGui::Text("at yaw %.2f, pitch %.2f: link to (or click a node on the mini map)", at.x, at.y);
    for (int i = 0; i < int(tour_->nodes.size()); ++i) {
      if (i == session_.currentNode()) continue;
      const TourNode& n = tour_->nodes[std::size_t(i)];
      const std::string label = n.title.empty() ? n.id : n.title + " (" + n.id + ")";
      if (ImGui::Selectable(label.c_str())) edit_->chooseTarget(i);
    }
    if (ImGui::Button("Cancel (Esc)")) edit_->closeBox();
    ImGui::End();
    return;
  }
  if (opened) {
    boxTitle_[0] = boxText_[0] = '\0';
    // The key that opened the box also typed its letter: not into the box.
    ImGui::GetIO().ClearInputCharacters();
  }
  ImGui::Begin("New info hotspot", nullptr,
               ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings);
  ImGui::Text("at yaw %.2f, pitch %.2f (Enter adds, Ctrl+Enter: a new line)", at.x, at.y);
  if (opened) ImGui::SetKeyboardFocusHere();
  bool add =
      ImGui::InputText("title", boxTitle_, sizeof boxTitle_, ImGuiInputTextFlags_EnterReturnsTrue);
  // Enter adds (from either field), Ctrl+Enter is a new line in the text; Tab goes between them.
  add |= ImGui::InputTextMultiline(
      "text", boxText_, sizeof boxText_,
      ImVec2(ImGui::GetFontSize() * 24.f, ImGui::GetFontSize() * 5.f),
      ImGuiInputTextFlags_EnterReturnsTrue | ImGuiInputTextFlags_CtrlEnterForNewLine);
  add |= ImGui::Button("Add");
  ImGui::SameLine();
  const bool cancel =
      ImGui::Button("Cancel (Esc)") || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape));
  ImGui::End();
  if (add) edit_->addInfo(boxTitle_, boxText_);
  if (cancel) edit_->closeBox();
}

}  // namespace occ::viewer
