// Transitions between two nodes of a tour: `cut`, `blend` (a cross-fade in linear HDR, before
// tone mapping) and `zoom-blend` (the source zooms towards the hotspot while it fades into the
// target, which starts zoomed in and settles, as in Street View). Pure functions of the
// transition's progress, so the session stays deterministic and tests can ask for any instant.
#pragma once

#include <optional>
#include <string_view>

namespace occ {

enum class TransitionType { Cut, Blend, ZoomBlend };

// "cut", "blend", "zoom-blend": the names of the tour file.
std::string_view transitionName(TransitionType t);
std::optional<TransitionType> parseTransitionType(std::string_view name);

struct TransitionSpec {
  TransitionType type = TransitionType::Blend;
  double duration = 0.5;  // seconds; 0 behaves as a cut
};

// Smoothstep easing 3t^2 - 2t^3 on [0, 1] (clamped outside): zero slope at both ends, so a
// transition neither starts nor lands with a jerk.
double easeInOut(double t);

// How far a zoom-blend zooms: the source narrows its FOV by this factor at the end of the fade,
// and the target starts at its FOV times this factor (1 / 1.8: close to Street View's push-in).
inline constexpr double kZoomBlendFactor = 1.0 / 1.8;

// The state of a transition at normalised time t in [0, 1] (t = elapsed / duration; a duration
// of 0 is t = 1 at once).
struct TransitionFrame {
  double targetWeight;  // of the target in the linear-HDR mix; the source has 1 - targetWeight
  double sourceZoom;    // the source's FOV multiplier (1 for cut and blend)
  double sourceTurn;    // 0..1: how far the source has turned towards the hotspot (zoom-blend)
  double targetZoom;    // the target's FOV multiplier (kZoomBlendFactor -> 1 for zoom-blend)
};
TransitionFrame evaluateTransition(TransitionType type, double t);

// Normalised time of `elapsed` seconds into a transition of `duration` seconds, in [0, 1].
double transitionProgress(double elapsed, double duration);

}  // namespace occ
