// image.h: an 8-bit RGB picture in memory and the few drawing primitives the renderer and the
// plots share (pixels, rectangles, thick lines, copying, box-filter downsampling).
//
// Pixels are rows top to bottom, each row left to right, 3 bytes (r, g, b) per pixel: exactly the
// order a PNG stores them (png.h). Coordinates are (x, y) with x to the right and y down; every
// drawing call clips to the picture, so callers may draw partly (or wholly) outside it.
#pragma once
#include <cstdint>
#include <vector>

namespace qloss {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};
// The figures' text and rules, and their anti-aliasing: drawn kSupersample times larger, then
// averaged (downsample).
inline constexpr Rgb kText{20, 20, 20}, kRule{200, 200, 200};
inline constexpr int kSupersample = 2;

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // height * width * 3 bytes

  Image() = default;
  Image(int width, int height, Rgb background = kWhite);  // width, height >= 1
  Rgb at(int x, int y) const;                              // (x, y) inside the picture
};

void fill(Image& image, Rgb colour);
void set_pixel(Image& image, int x, int y, Rgb colour);  // ignored outside the picture
// The w by h rectangle with its top-left corner at (x, y).
void fill_rect(Image& image, int x, int y, int w, int h, Rgb colour);
// A straight segment from (x0, y0) to (x1, y1) (pixel centres), `thickness` pixels wide: every
// pixel whose centre lies within thickness / 2 of the segment (at least the nearest pixel of each
// step, so thin lines have no gaps).
void draw_line(Image& image, double x0, double y0, double x1, double y1, Rgb colour, double thickness);
// Copies src into dst with src's top-left corner at (x, y).
void blit(Image& dst, const Image& src, int x, int y);
// Each factor by factor block averaged into one pixel (rounded half up), for anti-aliasing:
// draw at factor times the size, then downsample. The size must be a multiple of factor.
Image downsample(const Image& image, int factor);

// Colours that tell categories apart: the 10 colours of matplotlib's "tab10" (plot lines).
Rgb category_colour(int i);
// Many distinct saturated colours (AtlasNet patches): hues stepped by the golden angle, so
// neighbouring indices differ strongly and the colours never repeat exactly.
Rgb patch_colour(int i);

}  // namespace qloss
