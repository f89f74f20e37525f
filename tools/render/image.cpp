// image.cpp: pixels, rectangles, lines, copies, downsampling and category colours (image.h).
#include "tools/render/image.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace qloss {

Image::Image(int w, int h, Rgb background) : width(w), height(h) {
  QLOSS_CHECK(w >= 1 && h >= 1, "Image: expected a positive size, got ", w, " by ", h);
  rgb.resize(size_t(w) * size_t(h) * 3);
  fill(*this, background);
}

Rgb Image::at(int x, int y) const {
  const uint8_t* p = &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
  return {p[0], p[1], p[2]};
}

void fill(Image& image, Rgb colour) {
  for (size_t i = 0; i < image.rgb.size(); i += 3) {
    image.rgb[i] = colour.r;
    image.rgb[i + 1] = colour.g;
    image.rgb[i + 2] = colour.b;
  }
}

void set_pixel(Image& image, int x, int y, Rgb colour) {
  if (x < 0 || y < 0 || x >= image.width || y >= image.height) return;
  uint8_t* p = &image.rgb[(size_t(y) * size_t(image.width) + size_t(x)) * 3];
  p[0] = colour.r;
  p[1] = colour.g;
  p[2] = colour.b;
}

void fill_rect(Image& image, int x, int y, int w, int h, Rgb colour) {
  const int x0 = std::max(x, 0), y0 = std::max(y, 0);
  const int x1 = std::min(x + w, image.width), y1 = std::min(y + h, image.height);
  for (int yy = y0; yy < y1; ++yy)
    for (int xx = x0; xx < x1; ++xx) set_pixel(image, xx, yy, colour);
}

void draw_line(Image& image, double x0, double y0, double x1, double y1, Rgb colour, double thickness) {
  // Distance from each pixel centre of the padded bounding box to the segment. Along a step of
  // the major axis the nearest centre is at most half a pixel from the line, so any thickness
  // >= 1 leaves no gaps.
  const double r = 0.5 * std::max(thickness, 1.0);
  const int xa = int(std::floor(std::min(x0, x1) - r)), xb = int(std::ceil(std::max(x0, x1) + r));
  const int ya = int(std::floor(std::min(y0, y1) - r)), yb = int(std::ceil(std::max(y0, y1) + r));
  const double dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
  for (int y = std::max(ya, 0); y <= std::min(yb, image.height - 1); ++y)
    for (int x = std::max(xa, 0); x <= std::min(xb, image.width - 1); ++x) {
      const double t = len2 > 0 ? std::clamp(((x - x0) * dx + (y - y0) * dy) / len2, 0.0, 1.0) : 0.0;
      const double ex = x - (x0 + t * dx), ey = y - (y0 + t * dy);
      if (ex * ex + ey * ey <= r * r) set_pixel(image, x, y, colour);
    }
}

void blit(Image& dst, const Image& src, int x, int y) {
  for (int sy = 0; sy < src.height; ++sy)
    for (int sx = 0; sx < src.width; ++sx) set_pixel(dst, x + sx, y + sy, src.at(sx, sy));
}

Image downsample(const Image& image, int factor) {
  QLOSS_CHECK(factor >= 1 && image.width % factor == 0 && image.height % factor == 0,
              "downsample: a ", image.width, " by ", image.height, " picture is not a multiple of ", factor);
  Image out(image.width / factor, image.height / factor);
  const int n = factor * factor;
  const size_t row = 3 * size_t(image.width), out_row = 3 * size_t(out.width);
  std::vector<int> sum(out_row);  // one output row's sums, a source row at a time
  for (int y = 0; y < out.height; ++y) {
    std::fill(sum.begin(), sum.end(), 0);
    for (int j = 0; j < factor; ++j) {
      const uint8_t* src = image.rgb.data() + size_t(y * factor + j) * row;
      for (size_t x = 0; x < size_t(out.width); ++x)
        for (size_t i = 0; i < size_t(factor); ++i)
          for (size_t c = 0; c < 3; ++c) sum[3 * x + c] += src[3 * (x * size_t(factor) + i) + c];
    }
    uint8_t* dst = out.rgb.data() + size_t(y) * out_row;
    for (size_t k = 0; k < out_row; ++k) dst[k] = uint8_t((sum[k] + n / 2) / n);
  }
  return out;
}

Rgb category_colour(int i) {
  static constexpr Rgb kTab10[10] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},
                                     {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127},
                                     {188, 189, 34},  {23, 190, 207}};
  return kTab10[((i % 10) + 10) % 10];
}

Rgb patch_colour(int i) {
  // HSV (hue = i * 137.508 degrees, saturation 0.65, value 0.92) to RGB.
  const double h = std::fmod(i * 137.50776405, 360.0) / 60.0, s = 0.65, v = 0.92;
  const double c = v * s, x = c * (1.0 - std::fabs(std::fmod(h, 2.0) - 1.0)), m = v - c;
  double rgb[3];
  switch (int(h)) {
    case 0: rgb[0] = c, rgb[1] = x, rgb[2] = 0; break;
    case 1: rgb[0] = x, rgb[1] = c, rgb[2] = 0; break;
    case 2: rgb[0] = 0, rgb[1] = c, rgb[2] = x; break;
    case 3: rgb[0] = 0, rgb[1] = x, rgb[2] = c; break;
    case 4: rgb[0] = x, rgb[1] = 0, rgb[2] = c; break;
    default: rgb[0] = c, rgb[1] = 0, rgb[2] = x; break;
  }
  auto byte = [m](double u) { return uint8_t(std::lround(255.0 * (u + m))); };
  return {byte(rgb[0]), byte(rgb[1]), byte(rgb[2])};
}

}  // namespace qloss
