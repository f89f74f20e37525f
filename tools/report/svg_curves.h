// svg_curves.h: a run's loss curves (metrics.csv, tools/render/metrics_csv.h) as inline SVG.
//
// x: the epoch, linear; y: the loss, log10 scale, decade grid lines. One polyline per curve
// (train_loss, then test_loss when measured) and one <circle class="point train|test"> per epoch
// with a defined positive value, whose <title> ("epoch 12, test loss 0.00123") the browser shows
// on hover. Epochs whose value is NaN or <= 0 (not measured, or off the log scale) get no point.
#pragma once
#include <string>

#include "tools/render/metrics_csv.h"

namespace qloss {

std::string loss_curves_svg(const MetricsTable& metrics);

}  // namespace qloss
