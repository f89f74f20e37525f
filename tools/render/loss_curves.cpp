// loss_curves.cpp: axes, ticks, curves and legend of the loss plot (loss_curves.h).
//
// Layout is in picture pixels (x right, y down, pixel i covering [i, i+1)); lines go to a picture
// kSupersample times larger, which is then averaged down before the text is drawn on top.
#include "tools/render/loss_curves.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "tools/render/font.h"
#include "tools/render/png.h"

namespace qloss {

namespace {

constexpr int kWidth = 900, kHeight = 560;
constexpr int kLeft = 84, kRight = 716, kTop = 48, kBottom = 496;  // the plot area
constexpr int kLegend = 734;                                        // left edge of the legend
constexpr Rgb kFrame{90, 90, 90}, kGrid{222, 222, 222}, kMinorGrid{240, 240, 240};

// One line of the plot: the positive, finite values of one column against their epochs.
struct Curve {
  int term;   // index into the term list (its colour)
  bool test;  // dashed
  std::vector<double> epoch, value;
};

// A linear map from [lo, hi] to pixels [p0, p1].
struct Axis {
  double lo, hi, p0, p1;
  double px(double v) const { return p0 + (v - lo) / (hi - lo) * (p1 - p0); }
};

// Lines in picture pixels on the supersampled picture (draw_line works in its pixel centres).
struct Pen {
  Image& big;
  void line(double x0, double y0, double x1, double y1, Rgb c, double width) const {
    const double k = kSupersample;
    draw_line(big, k * x0 - 0.5, k * y0 - 0.5, k * x1 - 0.5, k * y1 - 0.5, c, k * width);
  }
  // A 1-pixel horizontal or vertical rule along pixel row or column i, from a to b.
  void rule(bool horizontal, int i, double a, double b, Rgb c) const {
    if (horizontal)
      line(a, i + 0.5, b, i + 0.5, c, 1.0);
    else
      line(i + 0.5, a, i + 0.5, b, c, 1.0);
  }
  // Through the points in order; dashed: 8 pixels drawn, 5 skipped, continuing across corners.
  void polyline(const std::vector<double>& x, const std::vector<double>& y, Rgb c, double width, bool dashed) const {
    constexpr double kOn = 8.0, kPeriod = 13.0;
    double phase = 0.0;  // length of the pattern used up so far
    for (size_t i = 1; i < x.size(); ++i) {
      const double dx = x[i] - x[i - 1], dy = y[i] - y[i - 1], len = std::hypot(dx, dy);
      if (!dashed) {
        line(x[i - 1], y[i - 1], x[i], y[i], c, width);
        continue;
      }
      for (double t = 0.0; t < len;) {  // pieces of this segment within one period each
        const double at = std::fmod(phase + t, kPeriod), step = std::min(len - t, (at < kOn ? kOn : kPeriod) - at);
        if (at < kOn)
          line(x[i - 1] + dx * t / len, y[i - 1] + dy * t / len, x[i - 1] + dx * (t + step) / len,
               y[i - 1] + dy * (t + step) / len, c, width);
        t += step;
      }
      phase = std::fmod(phase + len, kPeriod);
    }
  }
};

std::string term_name(const std::string& column) {
  const std::string term = column.substr(column.find('_') + 1);
  return term == "loss" ? "total" : term;
}

// Curves of every train_* and test_* column, terms in order of first appearance.
std::vector<Curve> collect_curves(const MetricsTable& m, std::vector<std::string>& terms, bool& skipped) {
  std::vector<Curve> curves;
  const std::vector<double>& epoch = m.values[0];
  for (size_t c = 1; c < m.columns.size(); ++c) {
    const std::string& name = m.columns[c];
    const bool test = name.rfind("test_", 0) == 0;
    if (!test && name.rfind("train_", 0) != 0) continue;
    const std::string term = term_name(name);
    const auto found = std::find(terms.begin(), terms.end(), term);
    Curve curve{int(found - terms.begin()), test, {}, {}};
    for (size_t r = 0; r < m.rows(); ++r) {
      const double v = m.values[c][r];
      if (std::isfinite(v) && v > 0.0) {
        curve.epoch.push_back(epoch[r]);
        curve.value.push_back(v);
      } else if (!std::isnan(v)) {
        skipped = true;  // <= 0 or infinite: not drawable on a log axis
      }
    }
    if (curve.value.empty()) continue;
    if (found == terms.end()) terms.push_back(term);
    curves.push_back(std::move(curve));
  }
  return curves;
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v + 0.0);  // + 0.0 turns -0 into 0
  return buf;
}

// Ticks at 1, 2 or 5 times a power of ten, about 8 over [lo, hi] (at least 1 apart: epochs).
std::vector<double> linear_ticks(double lo, double hi) {
  const double raw = (hi - lo) / 8.0, decade = std::pow(10.0, std::floor(std::log10(raw)));
  double step = decade;
  for (double m : {2.0, 5.0, 10.0})
    if (step < raw) step = m * decade;
  step = std::max(step, 1.0);
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) ticks.push_back(t);
  return ticks;
}

// Log-axis ticks in [lo, hi] (log10 units): labelled ones (decades; with 2 and 5 under 3 decades;
// every digit under one) and unlabelled minor ones (every digit, when the axis spans at most 6).
void log_ticks(double lo, double hi, std::vector<double>& major, std::vector<double>& minor) {
  const double span = hi - lo;
  const int every = std::max(1, int(std::ceil(span / 8.0)));  // decades between labels
  for (int k = int(std::floor(lo)); k <= int(std::ceil(hi)); ++k)
    for (int m = 1; m <= 9; ++m) {
      const double t = std::log10(m * std::pow(10.0, k));
      if (t < lo || t > hi) continue;
      const bool labelled = (m == 1 && k % every == 0) || (span < 3 && (m == 2 || m == 5)) || span < 1;
      if (labelled)
        major.push_back(t);
      else if (span <= 6)
        minor.push_back(t);
    }
}

// A legend line: a sample of the pen and its label.
struct LegendEntry {
  std::string label;
  Rgb colour;
  bool dashed;
};

constexpr int kLegendRow = 20;  // pixels from one legend entry to the next

}  // namespace

Image render_loss_curves(const MetricsTable& m, const std::string& title) {
  QLOSS_CHECK(!m.columns.empty() && m.columns[0] == "epoch", "render_loss_curves: expected an 'epoch' column first");
  std::vector<std::string> terms;
  bool skipped = false;
  const std::vector<Curve> curves = collect_curves(m, terms, skipped);
  QLOSS_CHECK(!curves.empty(), "render_loss_curves: nothing to plot: ", m.rows(),
              " epochs, and no train_* or test_* column holds a positive number");

  // Axes: the epochs seen widened by 2% each side (so no curve runs along the frame), and the
  // values' range in log10 widened by 6% (and to at least 0.2 decades).
  double e0 = m.values[0].front(), e1 = e0, v0 = INFINITY, v1 = -INFINITY;
  for (double e : m.values[0]) e0 = std::min(e0, e), e1 = std::max(e1, e);
  const double e_pad = e1 > e0 ? 0.02 * (e1 - e0) : 1.0;
  e0 -= e_pad, e1 += e_pad;
  for (const Curve& c : curves)
    for (double v : c.value) v0 = std::min(v0, std::log10(v)), v1 = std::max(v1, std::log10(v));
  const double mid = 0.5 * (v0 + v1), half = std::max(0.5 * (v1 - v0), 0.1) * 1.06;
  const Axis ax{e0, e1, double(kLeft), double(kRight)}, ay{mid - half, mid + half, double(kBottom), double(kTop)};
  std::vector<double> xticks = linear_ticks(e0, e1), yticks, yminor;
  log_ticks(ay.lo, ay.hi, yticks, yminor);

  std::vector<LegendEntry> legend;
  for (size_t t = 0; t < terms.size(); ++t) legend.push_back({terms[t], category_colour(int(t)), false});
  legend.push_back({"train", kFrame, false});
  if (std::any_of(curves.begin(), curves.end(), [](const Curve& c) { return c.test; }))
    legend.push_back({"test", kFrame, true});
  auto legend_y = [](size_t i) { return kTop + 8 + kLegendRow * int(i); };  // top of entry i's text
  auto legend_gap = [&](size_t i) { return i >= terms.size() ? kLegendRow / 2 : 0; };  // before train/test

  // Lines, supersampled: grid, curves (test first, so train lies on top), legend samples, frame.
  Image big(kWidth * kSupersample, kHeight * kSupersample);
  const Pen pen{big};
  for (double t : yminor) pen.rule(true, int(std::lround(ay.px(t))), kLeft, kRight, kMinorGrid);
  for (double t : yticks) pen.rule(true, int(std::lround(ay.px(t))), kLeft, kRight, kGrid);
  for (double t : xticks) pen.rule(false, int(std::lround(ax.px(t))), kTop, kBottom, kGrid);
  for (const bool test : {true, false})
    for (const Curve& c : curves) {
      if (c.test != test) continue;
      std::vector<double> x, y;
      for (size_t i = 0; i < c.value.size(); ++i) {
        x.push_back(ax.px(c.epoch[i]));
        y.push_back(ay.px(std::log10(c.value[i])));
      }
      const Rgb colour = category_colour(c.term);
      pen.polyline(x, y, colour, 2.0, c.test);
      if (x.size() <= 60)  // few enough to mark each epoch
        for (size_t i = 0; i < x.size(); ++i) pen.line(x[i], y[i], x[i], y[i], colour, c.test ? 4.0 : 5.0);
    }
  for (size_t i = 0; i < legend.size(); ++i) {
    const double y = legend_y(i) + legend_gap(i) + 3.5;
    pen.polyline({kLegend + 6.0, kLegend + 36.0}, {y, y}, legend[i].colour, 2.0, legend[i].dashed);
  }
  for (const int y : {kTop, kBottom}) pen.rule(true, y, kLeft, kRight + 1, kFrame);
  for (const int x : {kLeft, kRight}) pen.rule(false, x, kTop, kBottom + 1, kFrame);

  // Text, pixel-sharp on the averaged picture.
  Image img = downsample(big, kSupersample);
  const std::string heading = elide(title, kWidth - 20, 2);
  draw_text(img, (kWidth - text_width(heading, 2)) / 2, 16, heading, kText, 2);
  for (double t : xticks) {
    const std::string label = number_text(t);
    draw_text(img, int(std::lround(ax.px(t))) - text_width(label) / 2, kBottom + 8, label, kText);
  }
  for (double t : yticks) {
    const std::string label = number_text(std::pow(10.0, t));
    draw_text(img, kLeft - 6 - text_width(label), int(std::lround(ay.px(t))) - 3, label, kText);
  }
  const std::string xlabel = "epoch", ylabel = skipped ? "loss, log scale (<= 0 not shown)" : "loss (log scale)";
  draw_text(img, (kLeft + kRight - text_width(xlabel, 2)) / 2, kBottom + 26, xlabel, kText, 2);
  draw_text_up(img, 14, (kTop + kBottom - text_width(ylabel, 2)) / 2, ylabel, kText, 2);
  for (size_t i = 0; i < legend.size(); ++i)
    draw_text(img, kLegend + 44, legend_y(i) + legend_gap(i), legend[i].label, kText);
  return img;
}

void render_loss_curves(const std::string& metrics_csv_path, const std::string& png_path) {
  write_png(png_path, render_loss_curves(read_metrics_csv(metrics_csv_path), metrics_csv_path));
}

}  // namespace qloss
