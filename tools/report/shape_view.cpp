// shape_view.cpp: a shape's input, sharp-edge samples and reconstructions for the viewer (shape_view.h).
#include "tools/report/shape_view.h"

#include "core/error.h"
#include "tools/render/sharp_picture.h"
#include "tools/report/geometry_blob.h"

namespace qloss {

Json shape_view(const Sample& s, const std::vector<LabelledReconstruction>& recons, const std::string& caption,
                double sharp_angle_deg) {
  QLOSS_CHECK(!recons.empty(), "report: shape ", s.name, " has no reconstruction");
  Json input = Json::object();
  input.set("V", positions_blob(s.V));
  input.set("F", triangles_blob(s.F));
  Json list = Json::array();
  MatrixX3d sharp;
  for (const LabelledReconstruction& lr : recons) {
    const Reconstruction& r = lr.r;
    QLOSS_CHECK(r.patch_V.rows() == r.points.rows(), "report: the patch meshes' vertices must be the points");
    const GridRow samples = sharp_recall_samples({.V = s.V, .F = s.F, .recon = r.points, .angle_deg = sharp_angle_deg});
    sharp = samples.V;
    std::vector<int> hit, patch(r.patch.data(), r.patch.data() + r.patch.size());
    for (const Rgb& c : samples.colours) hit.push_back(c == kRecalled);
    Json j = Json::object();
    j.set("label", Json::string(lr.label));
    j.set("P", positions_blob(r.points));
    j.set("patch", labels_blob(patch));
    j.set("F", triangles_blob(r.patch_F));
    j.set("hit", labels_blob(hit));
    int64_t recalled = 0;
    for (int h : hit) recalled += h;
    j.set("recall", hit.empty() ? Json() : Json::number(double(recalled) / double(hit.size())));
    list.push_back(std::move(j));
  }
  input.set("sharp", positions_blob(sharp));
  Json view = Json::object();
  view.set("name", Json::string(s.name));
  view.set("caption", Json::string(caption));
  view.set("input", std::move(input));
  view.set("recons", std::move(list));
  return view;
}

ViewCounts view_counts(const Json& view) {
  const Json &in = view.at("input"), &r = view.at("recons").as_array().at(0);
  return {in.at("F").at("n").as_int64(), in.at("V").at("n").as_int64(), in.at("sharp").at("n").as_int64(),
          r.at("P").at("n").as_int64(), r.at("F").at("n").as_int64()};
}

}  // namespace qloss
