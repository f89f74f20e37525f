// svg_curves.cpp: the loss curves as SVG, log scale, a hover title per epoch (svg_curves.h).
#include "tools/report/svg_curves.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error.h"

namespace qloss {

namespace {

constexpr double kWidth = 760, kHeight = 320, kLeft = 64, kRight = 130, kTop = 16, kBottom = 40;

struct Curve {
  const char* column;
  const char* css;    // class of its points and line
  const char* label;  // in the titles and the legend
};

constexpr Curve kCurves[] = {{"train_loss", "train", "train loss"}, {"test_loss", "test", "test loss"}};

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

}  // namespace

std::string loss_curves_svg(const MetricsTable& metrics) {
  const std::vector<double>* epoch = metrics.column("epoch");
  QLOSS_CHECK(epoch && !epoch->empty(), "report: metrics.csv has no epochs");
  double e_lo = epoch->front(), e_hi = epoch->back(), y_lo = INFINITY, y_hi = -INFINITY;
  for (const Curve& c : kCurves)
    if (const std::vector<double>* v = metrics.column(c.column))
      for (double y : *v)
        if (std::isfinite(y) && y > 0) y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
  if (!(y_lo <= y_hi)) y_lo = 1, y_hi = 10;  // nothing to draw: an empty decade
  const double d_lo = std::floor(std::log10(y_lo)), d_hi = std::max(d_lo + 1, std::ceil(std::log10(y_hi)));
  if (e_hi <= e_lo) e_hi = e_lo + 1;
  auto x_of = [&](double e) { return kLeft + (e - e_lo) / (e_hi - e_lo) * (kWidth - kLeft - kRight); };
  auto y_of = [&](double y) { return kTop + (d_hi - std::log10(y)) / (d_hi - d_lo) * (kHeight - kTop - kBottom); };

  std::ostringstream s;
  s << "<svg class=\"curves\" viewBox=\"0 0 " << kWidth << " " << kHeight << "\" width=\"" << kWidth << "\" height=\""
    << kHeight << "\" role=\"img\" aria-label=\"loss curves, log scale\">\n";
  for (double d = d_lo; d <= d_hi; ++d) {  // decade grid lines with their labels
    const std::string y = number(y_of(std::pow(10.0, d)));
    s << "<line class=\"grid\" x1=\"" << kLeft << "\" x2=\"" << kWidth - kRight << "\" y1=\"" << y << "\" y2=\"" << y
      << "\"/><text class=\"axis\" x=\"" << kLeft - 6 << "\" y=\"" << y << "\" text-anchor=\"end\">1e" << int(d) << "</text>\n";
  }
  s << "<text class=\"axis\" x=\"" << kLeft << "\" y=\"" << kHeight - 8 << "\">epoch " << e_lo << "</text>"
    << "<text class=\"axis\" x=\"" << kWidth - kRight << "\" y=\"" << kHeight - 8 << "\" text-anchor=\"end\">epoch " << e_hi
    << "</text>\n";
  int legend = 0;
  const char* radius = epoch->size() > 80 ? "1.6" : "3";  // many epochs: small points, the line stays visible
  for (const Curve& c : kCurves) {
    const std::vector<double>* v = metrics.column(c.column);
    if (!v) continue;
    std::ostringstream line, points;
    for (size_t r = 0; r < v->size(); ++r) {
      const double y = (*v)[r];
      if (!std::isfinite(y) || y <= 0) continue;
      const std::string px = number(x_of((*epoch)[r])), py = number(y_of(y));
      line << px << "," << py << " ";
      char title[96];
      std::snprintf(title, sizeof title, "epoch %g, %s %.6g", (*epoch)[r], c.label, y);
      points << "<circle class=\"point " << c.css << "\" cx=\"" << px << "\" cy=\"" << py << "\" r=\"" << radius << "\"><title>" << title
             << "</title></circle>\n";
    }
    if (line.str().empty()) continue;
    s << "<polyline class=\"line " << c.css << "\" points=\"" << line.str() << "\"/>\n" << points.str();
    const std::string ly = number(kTop + 14 + 20 * legend++);
    s << "<text class=\"legend " << c.css << "\" x=\"" << kWidth - kRight + 12 << "\" y=\"" << ly << "\">" << c.label
      << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace qloss
