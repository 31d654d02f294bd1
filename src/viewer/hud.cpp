// The viewer's HUD (Dear ImGui): hotspot markers with the focus ring, the status window with the
// compass, and the tour's mini map. The edit mode's part is edit_hud.cpp.
#include "src/viewer/viewer.hpp"

#include <imgui.h>

#include <cmath>
#include <string>

namespace occ::viewer {

std::string qualityName(const RenderOptions& o) {
  std::string s(samplingName(o.sampling));
  if (o.pixelDuplication) s += " + dup";
  if (o.supersamples > 1) s += " + ss" + std::to_string(o.supersamples);
  if (o.fastMath) s += " + fast math";
  return s;
}

// Markers where the hotspots are in the panorama: a link is a ring with an arrow, an info
// hotspot a filled square with an "i"; the hovered one grows and shows its title or text.
void Viewer::drawHotspots() {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const double s = scale();
  const TourNode& node = session_.node();
  const int hovered = input_.hovered(), shown = input_.infoShown();
  const int focused = input_.focused(), dragged = edit_ ? edit_->dragged() : -1;
  for (const HotspotOnScreen& h : session_.hotspotsOnScreen()) {
    const ImVec2 c(float(h.x / s), float(h.y / s));
    const bool hot = h.index == hovered || h.index == focused || h.index == dragged;
    const float r = hot ? 16.f : 11.f;
    if (h.index == focused)  // the keyboard's focus ring (Tab): white, outside the marker
      dl->AddCircle(c, r + 7.f, IM_COL32(255, 255, 255, 255), 32, 3.f);
    if (h.link) {
      const ImU32 fill = hot ? IM_COL32(40, 170, 255, 230) : IM_COL32(20, 110, 200, 170);
      dl->AddCircleFilled(c, r, fill, 24);
      dl->AddCircle(c, r, IM_COL32(255, 255, 255, 255), 24, hot ? 3.f : 2.f);
      // An arrow pointing ahead: "go there".
      dl->AddTriangleFilled(ImVec2(c.x, c.y - r * 0.6f), ImVec2(c.x - r * 0.5f, c.y + r * 0.4f),
                            ImVec2(c.x + r * 0.5f, c.y + r * 0.4f), IM_COL32(255, 255, 255, 255));
    } else {
      const ImU32 fill =
          hot || h.index == shown ? IM_COL32(255, 200, 40, 240) : IM_COL32(220, 150, 20, 180);
      dl->AddRectFilled(ImVec2(c.x - r, c.y - r), ImVec2(c.x + r, c.y + r), fill, 3.f);
      dl->AddRect(ImVec2(c.x - r, c.y - r), ImVec2(c.x + r, c.y + r), IM_COL32(255, 255, 255, 255),
                  3.f, 0, hot ? 3.f : 2.f);
      const ImVec2 ts = ImGui::CalcTextSize("i");
      dl->AddText(ImVec2(c.x - ts.x / 2, c.y - ts.y / 2), IM_COL32(40, 20, 0, 255), "i");
    }
    if (hot) {
      const Hotspot& hs = node.hotspots[std::size_t(h.index)];
      std::string label = hs.title;
      if (hs.isLink()) {
        const TourNode& to = session_.tour().nodes[std::size_t(hs.targetIndex)];
        if (label.empty()) label = to.title.empty() ? to.id : to.title;
        label = "-> " + label;
      } else if (label.empty()) {
        label = hs.text.empty() ? hs.id : hs.text;
      }
      ImGui::SetNextWindowPos(ImVec2(c.x + r + 6.f, c.y - r), ImGuiCond_Always);
      ImGui::SetNextWindowBgAlpha(0.85f);
      ImGui::Begin("##hover", nullptr,
                   ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                       ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_NoFocusOnAppearing |
                       ImGuiWindowFlags_NoNav);
      ImGui::TextUnformatted(label.c_str());
      if (!hs.isLink() && !hs.title.empty() && !hs.text.empty()) {
        ImGui::PushTextWrapPos(ImGui::GetFontSize() * 24.f);
        ImGui::TextUnformatted(hs.text.c_str());
        ImGui::PopTextWrapPos();
      }
      ImGui::End();
    }
  }
  // A clicked info hotspot keeps its text on screen until the next click elsewhere.
  if (shown >= 0 && shown != hovered && shown < int(node.hotspots.size())) {
    const Hotspot& hs = node.hotspots[std::size_t(shown)];
    const ImVec2 d = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(d.x * 0.5f, d.y * 0.92f), ImGuiCond_Always, ImVec2(0.5f, 1.f));
    ImGui::SetNextWindowBgAlpha(0.9f);
    ImGui::Begin("##info", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                     ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
    if (!hs.title.empty()) ImGui::TextColored(ImVec4(1.f, 0.8f, 0.2f, 1.f), "%s", hs.title.c_str());
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 30.f);
    ImGui::TextUnformatted(hs.text.empty() ? hs.id.c_str() : hs.text.c_str());
    ImGui::PopTextWrapPos();
    ImGui::End();
  }
}

void Viewer::drawHud() {
  ImGui::SetNextWindowPos(ImVec2(8.f, 8.f), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::Begin("##hud", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav |
                   ImGuiWindowFlags_NoInputs);
  const TourNode& n = session_.node();
  ImGui::Text("%s", n.title.empty() ? n.id.c_str() : n.title.c_str());
  // Frames cast per second: at rest the window only redraws (on events), so it shows no rate.
  if (input_.moving() || fps_ > 0.0)
    ImGui::Text("%.1f fps   last cast %.1f ms", fps_, lastRenderMs_);
  else
    ImGui::Text("still   last cast %.1f ms", lastRenderMs_);
  const Quality& q = input_.quality();
  if (q.live)
    ImGui::Text("%s: %s", lastAtRest_ ? "at rest" : "moving",
                qualityName(lastAtRest_ ? q.rest : q.moving).c_str());
  else
    ImGui::Text("fixed: %s", qualityName(q.rest).c_str());
  ImGui::Text("exposure %+.1f EV (node %+.1f)", q.exposureEv, n.exposure);
  const std::string status = session_.status();
  if (!status.empty()) ImGui::TextColored(ImVec4(1.f, 0.6f, 0.3f, 1.f), "%s", status.c_str());
  if (!message_.empty() && glfwGetTime() < messageUntil_) ImGui::Text("%s", message_.c_str());
  if (input_.autorotating()) ImGui::Text("turning by itself (any input stops it)");
  drawCompass();
  ImGui::TextDisabled("drag/arrows look  wheel/+- zoom  1-5 sampling  D dup  G ss  Q live");
  ImGui::TextDisabled("[ ] exposure  F fullscreen  S screenshot  H hud  Esc quit");
  ImGui::TextDisabled("Tab/Shift+Tab focus a hotspot  Enter follow or open it");
  ImGui::End();
  drawEditHud();
}

// A compass rose beside the heading: the needle points to the tour's north as seen from the
// view (up on the rose is straight ahead), from the node's north.
void Viewer::drawCompass() {
  const double heading = compassHeading(session_.camera().yaw, session_.node().north);
  const float side = ImGui::GetTextLineHeight() * 2.2f;
  const ImVec2 o = ImGui::GetCursorScreenPos();
  ImGui::Dummy(ImVec2(side, side));
  ImGui::SameLine();
  static const char* kPoints[] = {"N", "NE", "E", "SE", "S", "SW", "W", "NW"};
  ImGui::Text("heading %03.0f %s", heading, kPoints[int(std::lround(heading / 45.0)) % 8]);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 c(o.x + side * 0.5f, o.y + side * 0.5f);
  const float r = side * 0.45f;
  dl->AddCircle(c, r, IM_COL32(220, 220, 220, 200), 24, 1.5f);
  // North is at -heading from straight ahead (clockwise positive, up on the screen).
  const float a = float(degToRad(-heading));
  const ImVec2 tip(c.x + r * std::sin(a), c.y - r * std::cos(a));
  const ImVec2 tail(c.x - 0.6f * r * std::sin(a), c.y + 0.6f * r * std::cos(a));
  dl->AddLine(tail, c, IM_COL32(220, 220, 220, 255), 2.f);
  dl->AddLine(c, tip, IM_COL32(255, 70, 50, 255), 3.f);
  dl->AddCircleFilled(tip, 2.5f, IM_COL32(255, 70, 50, 255));
}

// The tour graph, the current node highlighted; a click on a node goes there.
void Viewer::drawMiniMap() {
  if (tour_->nodes.size() < 2) return;
  const float side = 150.f, pad = 12.f;
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x - 8.f, 8.f), ImGuiCond_Always, ImVec2(1.f, 0.f));
  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::Begin("##minimap", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
  const ImVec2 o = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("##plan", ImVec2(side + 2 * pad, side + 2 * pad));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  auto at = [&](int i) {
    const auto& p = miniMap_.nodes[std::size_t(i)];
    return ImVec2(o.x + pad + float(p.x) * side, o.y + pad + float(p.y) * side);
  };
  for (const auto& [a, b] : miniMap_.edges)
    dl->AddLine(at(a), at(b), IM_COL32(200, 200, 200, 160), 2.f);
  const int current = session_.currentNode();
  int hoveredNode = -1;
  if (ImGui::IsItemHovered()) {
    const ImVec2 m = ImGui::GetIO().MousePos;
    hoveredNode =
        miniMapNodeAt(miniMap_, (m.x - o.x - pad) / side, (m.y - o.y - pad) / side, 10.0 / side);
  }
  for (int i = 0; i < int(miniMap_.nodes.size()); ++i) {
    const bool cur = i == current;
    dl->AddCircleFilled(at(i), cur ? 7.f : 5.f,
                        cur                ? IM_COL32(255, 80, 60, 255)
                        : i == hoveredNode ? IM_COL32(255, 255, 255, 255)
                                           : IM_COL32(150, 190, 255, 255));
  }
  if (hoveredNode >= 0) {
    const TourNode& t = tour_->nodes[std::size_t(hoveredNode)];
    ImGui::SetTooltip("%s", t.title.empty() ? t.id.c_str() : t.title.c_str());
    // Choosing a new link's target (edit mode), else going there.
    if (ImGui::IsItemClicked() && edit_ && edit_->box() == EditMode::Box::Target)
      edit_->chooseTarget(hoveredNode);
    else if (ImGui::IsItemClicked() && hoveredNode != current)
      session_.goTo(t.id);
  }
  ImGui::End();
}

}  // namespace occ::viewer
