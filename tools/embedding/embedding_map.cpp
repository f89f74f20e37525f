// embedding_map.cpp: the PCA map of an embedding (embedding_map.h).
#include "tools/embedding/embedding_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/error.h"
#include "tools/render/font.h"

namespace qloss {

namespace {

constexpr int kWidth = 900, kHeight = 620;
constexpr int kLeft = 40, kTop = 50, kPlot = 540;  // the square plot's corner and side
constexpr int kLegend = kLeft + kPlot + 30, kLegendRow = 18;
constexpr Rgb kFrame{90, 90, 90}, kGrid{225, 225, 225};

// Marker `shape` (0 disc, 1 square, 2 diamond) of radius r pixels at (x, y); ring: a black outline.
void marker(Image& img, double x, double y, double r, int shape, Rgb colour, bool ring) {
  auto inside = [&](double dx, double dy, double rr) {
    if (shape == 0) return dx * dx + dy * dy <= rr * rr;
    if (shape == 1) return std::abs(dx) <= rr * 0.85 && std::abs(dy) <= rr * 0.85;
    return std::abs(dx) + std::abs(dy) <= rr * 1.2;
  };
  const double outer = r + (ring ? 2.5 * kSupersample : 0.8 * kSupersample);
  const Rgb edge = ring ? kBlack : Rgb{60, 60, 60};
  for (int py = int(std::floor(y - 2 * outer)); py <= int(std::ceil(y + 2 * outer)); ++py)
    for (int px = int(std::floor(x - 2 * outer)); px <= int(std::ceil(x + 2 * outer)); ++px) {
      const double dx = px + 0.5 - x, dy = py + 0.5 - y;
      if (inside(dx, dy, r)) set_pixel(img, px, py, colour);
      else if (inside(dx, dy, outer)) set_pixel(img, px, py, edge);
    }
}

std::string percent(double f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100.0 * f);
  return buf;
}

}  // namespace

Image render_embedding_map(const Embedding& e, const std::string& title) {
  QLOSS_CHECK(e.latent.rows() >= 2 && size_t(e.latent.rows()) == e.labels.size() &&
                  e.splits.size() == e.labels.size(),
              "render_embedding_map: expected at least 2 shapes with a label and a split each, got ", e.latent.rows(),
              " shapes, ", e.labels.size(), " labels and ", e.splits.size(), " splits");
  Eigen::Vector2d explained;
  const Eigen::MatrixX2d P = pca_2d(e.latent.cast<double>(), explained);
  std::map<std::string, int> label_index, label_count;
  for (const std::string& l : e.labels) ++label_count[l];
  for (const auto& [l, n] : label_count) label_index.emplace(l, int(label_index.size()));

  // The square view: the wider of the two ranges, widened by 10%, centred on each axis's midrange.
  const Eigen::RowVector2d lo = P.colwise().minCoeff(), hi = P.colwise().maxCoeff(), mid = 0.5 * (lo + hi);
  const double half = std::max(0.5 * (hi - lo).maxCoeff(), 1e-12) * 1.1;
  const double s = kSupersample, scale = kPlot * s / (2 * half);
  auto px = [&](double v) { return (kLeft + kPlot / 2.0) * s + (v - mid(0)) * scale; };
  auto py = [&](double v) { return (kTop + kPlot / 2.0) * s - (v - mid(1)) * scale; };  // y up

  Image big(kWidth * kSupersample, kHeight * kSupersample);
  for (int i = 1; i < 4; ++i) {
    const int g = int(std::lround((kLeft + kPlot * i / 4.0) * s)), h = int(std::lround((kTop + kPlot * i / 4.0) * s));
    fill_rect(big, g, kTop * kSupersample, kSupersample / 2 + 1, kPlot * kSupersample, kGrid);
    fill_rect(big, kLeft * kSupersample, h, kPlot * kSupersample, kSupersample / 2 + 1, kGrid);
  }
  const double r = 4.0 * s;
  for (const bool test : {false, true})  // test shapes on top, so their rings show
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      if ((e.splits[size_t(i)] == "test") != test) continue;
      const int k = label_index[e.labels[size_t(i)]];
      marker(big, px(P(i, 0)), py(P(i, 1)), r, (k / 10) % 3, category_colour(k), test);
    }
  int row = 0;
  for (const auto& [l, k] : label_index)
    marker(big, (kLegend + 8) * s, (kTop + 12 + kLegendRow * row++) * s, r, (k / 10) % 3, category_colour(k), false);
  marker(big, (kLegend + 8) * s, (kTop + 12 + kLegendRow * (row + 1)) * s, r, 0, kWhite, true);
  for (const int y : {kTop, kTop + kPlot}) fill_rect(big, kLeft * kSupersample, y * kSupersample, kPlot * kSupersample + 2, 2, kFrame);
  for (const int x : {kLeft, kLeft + kPlot}) fill_rect(big, x * kSupersample, kTop * kSupersample, 2, kPlot * kSupersample + 2, kFrame);

  Image img = downsample(big, kSupersample);
  const std::string heading = elide(title, kWidth - 20, 2);
  draw_text(img, (kWidth - text_width(heading, 2)) / 2, 16, heading, kText, 2);
  const std::string xlabel = "PC1 (" + percent(explained(0)) + " of the variance)";
  const std::string ylabel = "PC2 (" + percent(explained(1)) + ")";
  draw_text(img, kLeft + (kPlot - text_width(xlabel)) / 2, kTop + kPlot + 8, xlabel, kText);
  draw_text_up(img, kLeft - 16, kTop + (kPlot - text_width(ylabel)) / 2, ylabel, kText);
  row = 0;
  draw_text(img, kLegend, kTop - 14, elide(e.label_kind, kWidth - kLegend - 10), kText);
  const int legend_text = kWidth - kLegend - 30;
  for (const auto& [l, k] : label_index) {
    const std::string text = elide(l, legend_text - 36) + " (" + std::to_string(label_count[l]) + ")";
    draw_text(img, kLegend + 20, kTop + 8 + kLegendRow * row++, text, kText);
  }
  draw_text(img, kLegend + 20, kTop + 8 + kLegendRow * (row + 1), "ringed: test split", kText);
  char count[96];
  std::snprintf(count, sizeof count, "%lld shapes, latent %lld", (long long)e.latent.rows(), (long long)e.latent.cols());
  draw_text(img, kLegend, kTop + 8 + kLegendRow * (row + 3), count, kText);
  return img;
}

}  // namespace qloss
