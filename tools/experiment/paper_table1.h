// paper_table1.h: the numbers of the paper's Table 1, to print beside ours (qloss experiment summary).
//
// Agarwal, Yoon, Gopi, "Learning Embedding of 3D models with Quadric Loss", BMVC 2019, Table 1:
// the ABC test set, each network trained on 8064 components of 5000 ABC models. Chamfer distance
// ×10³ and Metro error ×10, median and max over the test shapes, as table1.csv's cd_x1e3_median,
// cd_x1e3_max, metro_x10_median, metro_x10_max. Labels are the paper's, as table1_rows
// (experiment.h) names its rows; lr is Adam's rate the paper states for the row (Section 4.2: 1e-4
// for the networks with the quadric loss, 1e-3 for the others; table1_rows' defaults).
#pragma once

namespace qloss {

struct PaperRow {
  const char* id;     // our row id (table1_rows)
  const char* label;
  double lr;
  double cd_median, cd_max, metro_median, metro_max;
};

inline constexpr const char* kPaperCitation =
    "Agarwal, Yoon, Gopi, \"Learning Embedding of 3D models with Quadric Loss\", BMVC 2019, Table 1 "
    "(ABC test set; trained on 8064 components of 5000 ABC models)";

inline constexpr PaperRow kPaperTable1[] = {
    {"normal", "Normal", 1e-3, 397.09, 1750.6, 10.65, 28.38},
    {"surface", "Surface", 1e-3, 21.86, 398.85, 6.11, 24.93},
    {"quadric", "Quadric", 1e-4, 9.44, 217.5, 3.18, 20.80},
    {"chamfer", "Chamfer", 1e-3, 1.97, 40.87, 3.13, 19.08},
    {"normal_chamfer", "Normal + Chamfer", 1e-3, 2.97, 39.83, 3.38, 19.21},
    {"surface_chamfer", "Surface + Chamfer", 1e-3, 2.23, 37.04, 3.16, 18.87},
    {"quadric_chamfer", "Quadric + Chamfer", 1e-4, 2.21, 36.78, 2.96, 18.80},
};

}  // namespace qloss
