// The window's choice of renderer and its GPU frames (viewer.hpp): --renderer auto|cpu|gpu, the
// layers of a frame handed to the GPU renderer, and the fall back to the CPU ray caster with one
// line saying why.
#include "src/viewer/viewer.hpp"

#include <imgui.h>

#include <iostream>

namespace occ::viewer {

void Viewer::initRenderer() {
  const std::string gl = rendererName();
  const bool software = softwareRenderer();
  rendererNote_ = "cpu ray caster (" + gl + ")";
  if (opt_.renderer == "cpu" || (opt_.renderer == "auto" && software)) return;
  if (!display_) {
    std::cerr << "occ view: GPU renderer off (no tone-map shader): using the CPU ray caster\n";
    return;
  }
  try {
    gpu_ = std::make_unique<GpuRenderer>(opt_.gpuMemoryBytes);
    rendererNote_ = "gpu renderer (" + gl + ")";
  } catch (const GpuError& e) {
    dropGpu(e.what());
  }
}

void Viewer::dropGpu(const std::string& why) {
  gpu_.reset();
  shownGpu_ = false;
  rendererNote_ = "cpu ray caster (" + rendererName() + ")";
  std::cerr << "occ view: GPU renderer off (" << why << "): using the CPU ray caster\n";
}

// The layers Session::render would draw (the same maps, waits and weights, renormalised over the
// layers whose map is in memory), drawn by the GPU. An empty frame (no map in memory) is the CPU's
// black frame.
bool Viewer::castGpu(const FramePlan& plan, bool& mapMissing) {
  const auto ls = session_.layers();
  std::vector<GpuLayer> layers;
  std::vector<double> weights;
  double total = 0.0;
  for (const SessionLayer& l : ls) {
    if (!(l.weight > 0.0)) continue;
    const bool isTarget = &l == &ls.back();
    auto map =
        isTarget && session_.options().waitForTarget ? cache_.wait(l.node) : cache_.get(l.node);
    if (!map) {
      mapMissing = true;
      continue;
    }
    layers.push_back({std::move(map), l.camera, 1.0f});
    weights.push_back(l.weight * std::exp2(tour_->nodes[std::size_t(l.node)].exposure));
    total += l.weight;
  }
  if (layers.empty()) return false;
  for (std::size_t k = 0; k < layers.size(); ++k) layers[k].scale = float(weights[k] / total);
  try {
    gpu_->render(layers, plan.options, session_.options().width, session_.options().height);
    glFinish();  // the cast's time is the GPU's, not the submission's
    return true;
  } catch (const GpuError& e) {
    dropGpu(e.what());
    return false;
  }
}

// Bottom left, above everything: which renderer draws the panorama.
void Viewer::drawRendererNote() {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(8.0f, io.DisplaySize.y - 8.0f), ImGuiCond_Always,
                          ImVec2(0.0f, 1.0f));
  ImGui::SetNextWindowBgAlpha(0.5f);
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoInputs |
                                 ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoSavedSettings |
                                 ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav;
  if (ImGui::Begin("##renderer", nullptr, flags)) ImGui::TextUnformatted(rendererNote_.c_str());
  ImGui::End();
}

}  // namespace occ::viewer
