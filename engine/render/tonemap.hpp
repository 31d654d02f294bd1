// The last step of the linear HDR pipeline: exposure, tone mapping, sRGB encoding and frame
// output. `occ render`, `occ play` and `occ view` share kDefaultToneMap.
#pragma once

#include "engine/render/raycaster.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace occ {

// Per channel, after scaling by 2^EV:
//   Clamp:    min(x, 1)
//   Reinhard: x / (1 + x)
//   Filmic:   the ACES filmic curve as fitted by Narkowicz (2015),
//             x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), clamped to [0, 1].
// NaN and negative radiance give 0.
enum class ToneMap : std::uint8_t { Clamp, Reinhard, Filmic };

// THE default for every PNG/screen output: filmic (keeps HDR highlights such as a sun from
// clipping flat while leaving mid-tones close to clamp).
inline constexpr ToneMap kDefaultToneMap = ToneMap::Filmic;
inline constexpr double kDefaultExposureEv = 0.0;

std::string_view toneMapName(ToneMap t);  // "clamp", "reinhard", "filmic"
std::optional<ToneMap> parseToneMap(std::string_view name);

// The tone curve of one linear value already scaled by the exposure, in [0, 1].
float toneMapValue(float x, ToneMap t);
// The sRGB encoding (IEC 61966-2-1) of a value in [0, 1].
double srgbEncode(double linear);

// The 8-bit sRGB code of a tone-mapped value y in [0, 1]: kSrgb8Table[int(y * 65535 + 0.5)]
// (the value quantised to 16 bits, encoded, rounded: exact to the nearest code but for rare
// ties). toneMapToSrgb8 looks every value up in it; the window's display shader holds a copy.
inline constexpr int kSrgb8TableSize = 65536;
const std::array<std::uint8_t, kSrgb8TableSize>& srgb8Table();

// Frame -> 8-bit sRGB, 3 bytes a pixel, row-major (rgb8 resized only when the size changes).
void toneMapToSrgb8(const Frame& frame, double exposureEv, ToneMap toneMap,
                    std::vector<std::uint8_t>& rgb8);

// Tone-mapped 8-bit sRGB PNG, written atomically (engine/io/image.hpp). Throws FileError (a
// std::runtime_error) starting with the path on failure.
void writeFramePng(const Frame& frame, double exposureEv, ToneMap toneMap, const std::string& path);

// Linear radiance times 2^exposureEv (unchanged at 0) as a float RGB EXR. Atomic like the PNG.
void writeFrameExr(const Frame& frame, double exposureEv, const std::string& path);

}  // namespace occ
