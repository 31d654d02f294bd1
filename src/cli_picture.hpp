// Pictures the commands draw for people to look at (heatmaps with legends, contact sheets):
// an 8-bit RGB canvas with filled rectangles, a built-in 5x7 pixel font, a spectrum colour table,
// and PNG output (occ::writeImage: atomic, errors naming the file).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace occ::cli {

using Rgb8 = std::array<std::uint8_t, 3>;

struct Canvas {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, top row first

  Canvas(int w, int h, Rgb8 background = {255, 255, 255});
  void set(int x, int y, Rgb8 c);
  void fillRect(int x, int y, int w, int h, Rgb8 c);
  void frame(int x, int y, int w, int h, Rgb8 c);  // 1-pixel outline
  // Text in the 5x7 font (digits, letters, common punctuation), `scale` pixels per font pixel.
  // Returns the width drawn.
  int text(int x, int y, const std::string& s, Rgb8 c, int scale = 1);
  static int textWidth(const std::string& s, int scale = 1) { return int(s.size()) * 6 * scale; }
  // Copies an RGB8 image (w x h) with its top-left corner at (x, y), clipped.
  void blit(int x, int y, int w, int h, const std::uint8_t* src);
  // Writes a PNG atomically; throws occ::FileError naming the file on failure.
  void writePng(const std::string& path) const;
};

// The spectrum colour table of the paper's Fig. 11: t in [0, 1] from violet/blue to red.
Rgb8 spectrum(double t);

}  // namespace occ::cli
