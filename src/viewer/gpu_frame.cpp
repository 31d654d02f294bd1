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
    gpu_ = std::make_unique<GpuRenderer>(opt_.gpuMemoryBytes, tiles_.tileSize());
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

// The layers Session::render would draw (Session::drawnLayers: the same maps, waits and weights),
// drawn by the GPU; then, as after a CPU frame, the arrival views' tiles requested, the tile
// cache's loaded tiles published and its frame ended. An empty frame (no map in memory) is the
// CPU's black frame.
bool Viewer::castGpu(const FramePlan& plan, bool& mapMissing, bool& sharp, bool& settled) {
  SessionRenderInfo info;
  const auto drawn = session_.drawnLayers(info);
  mapMissing = info.mapMissing;
  if (drawn.empty()) return false;
  std::vector<GpuLayer> layers;
  for (const auto& d : drawn) layers.push_back({d.map, d.layer.camera, d.scale});
  const SessionOptions& so = session_.options();
  try {
    gpu_->render(layers, plan.options, so.width, so.height, so.waitForTiles);
    glFinish();  // the cast's time is the GPU's, not the submission's
  } catch (const GpuError& e) {
    dropGpu(e.what());
    return false;
  }
  if (!so.waitForTiles) {
    // As Session::render does after a streaming frame: the arrival views' tiles are asked for
    // at the node before the click, so a transition's first frames are not drawn coarser.
    if (so.prefetchArrivalTiles) session_.prefetchArrivals(plan.options);
    info.tilesRead = tiles_.publish(so.publishPerFrame, so.publishInOrder);
  }
  for (const std::string& e : tiles_.takeErrors()) std::cerr << "occ view: " << e << "\n";
  tiles_.endFrame();
  info.layersRendered = int(layers.size());
  info.tilesMissing = gpu_->missing();
  sharp = info.sharp = info.tilesMissing == 0 && !info.mapMissing;
  // Lacking tiles that cannot come (the atlas is too small for the view): casting the same view
  // again would draw the same frame.
  settled = !so.waitForTiles && gpu_->waitsInVain(tiles_, info.tilesRead);
  // The atlas does not say which layer missed: the current node's is sharp when all are.
  info.targetSharp = info.drewTarget && info.tilesMissing == 0;
  lastInfo_ = info;
  return true;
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
