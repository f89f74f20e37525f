// loss_curves.h: the training curves of a run as a picture: loss per term against epoch.
//
// One colour per term ("total" for train_loss / test_loss, then chamfer, quadric, ... in column
// order), train solid and test dashed, on a log-scale y axis with labelled ticks (decades, and 2
// and 5 or every digit when the range is narrow), a legend to the right, axis labels and a title.
// Missing cells are skipped and the line joins the values on either side (so a test loss measured
// every few epochs is still a line); values <= 0 cannot be shown on a log axis and are skipped too
// (the y label says so when that happens). Lines are drawn at twice the size and downsampled.
#pragma once
#include <string>

#include "tools/render/image.h"
#include "tools/render/metrics_csv.h"

namespace qloss {

// Every "train_*" and "test_*" column of metrics against its "epoch" column; a 900 x 560 picture.
// Fails when no column holds a single positive value.
Image render_loss_curves(const MetricsTable& metrics, const std::string& title);

// Reads metrics_csv_path (metrics_csv.h) and writes the plot to png_path, titled with the csv path.
void render_loss_curves(const std::string& metrics_csv_path, const std::string& png_path);

}  // namespace qloss
