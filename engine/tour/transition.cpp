#include "engine/tour/transition.hpp"

#include <algorithm>
#include <cmath>

namespace occ {

std::string_view transitionName(TransitionType t) {
  switch (t) {
    case TransitionType::Cut: return "cut";
    case TransitionType::Blend: return "blend";
    case TransitionType::ZoomBlend: return "zoom-blend";
  }
  return "cut";
}

std::optional<TransitionType> parseTransitionType(std::string_view name) {
  if (name == "cut") return TransitionType::Cut;
  if (name == "blend") return TransitionType::Blend;
  if (name == "zoom-blend") return TransitionType::ZoomBlend;
  return std::nullopt;
}

double easeInOut(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

double transitionProgress(double elapsed, double duration) {
  if (!(duration > 0.0)) return 1.0;
  if (!(elapsed > 0.0)) return 0.0;
  return std::min(1.0, elapsed / duration);
}

TransitionFrame evaluateTransition(TransitionType type, double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double e = easeInOut(t);
  switch (type) {
    case TransitionType::Cut:
      // A cut shows the target from the first instant it exists.
      return {1.0, 1.0, 0.0, 1.0};
    case TransitionType::Blend:
      return {e, 1.0, 0.0, 1.0};
    case TransitionType::ZoomBlend: {
      // The source pushes in over the whole transition; the target settles from zoomed-in to its
      // own FOV. FOV multipliers interpolate geometrically (a zoom looks uniform in log FOV).
      const double sourceZoom = std::pow(kZoomBlendFactor, e);
      const double targetZoom = std::pow(kZoomBlendFactor, 1.0 - e);
      return {e, sourceZoom, e, targetZoom};
    }
  }
  return {1.0, 1.0, 0.0, 1.0};
}

}  // namespace occ
