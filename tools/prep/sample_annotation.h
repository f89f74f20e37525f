// sample_annotation.h: a prepared sample's sharp-curve annotation from ABC
// (geometry/abc_features.h), found beside the sample's source mesh and mapped into its frame.
//
// A sample made by qloss prep records its source (the raw mesh's path), its component there and
// its unit-sphere transform (prep_pipeline.h): a sample vertex is (raw - centre) / scale, the raw
// mesh read as prep reads it (read_mesh; a relative source path is taken from the current
// folder, as prep recorded it). The annotation is the file beside the source named by
// ABC's rule, `X_trimesh_NNN.ext` -> `X_features_NNN.yml`, else by NH-Rep's, `X.ext` -> `X.yml`.
// It is used only when it fits, checked in this order:
//   - the sample has the metadata source, component, unit_sphere_centre and unit_sphere_scale;
//   - the file parses (abc_features.h), every index of a sharp curve names a vertex of the
//     source, and every sharp segment (two consecutive indices) is a side of one of the source's
//     faces: an annotation that numbers another mesh's vertices fits nowhere (NH-Rep's
//     00007974_5.yml numbers the whole ABC model's vertices, not those of the component it ships);
//   - the source, cleaned and split as prep does (mesh_components), has the sample's component,
//     with the vertex and face counts the sample recorded (input_vertices, input_faces).
// Components: a segment belongs to the sample's component when the positions of both its ends
// are vertices of that component. The match is exact and unambiguous: cleaning welds only exactly
// equal positions, so two components never share one. Any component of a multi-component source
// is mapped this way, not only component 0.
#pragma once
#include <optional>
#include <string>

#include "geometry/abc_features.h"
#include "tools/train/sample.h"

namespace qloss {

struct SampleAnnotation {
  std::string file;    // the features file read
  SharpCurves curves;  // the sharp curves of the sample's component, in the sample's frame
};

// The features file the rules above look for beside `source`: the first that exists, or "".
std::string features_path(const std::string& source);

// The annotation of s when it has one that fits. When a features file exists but does not fit
// (or does not parse), the result is empty and `note` says why, naming the file; otherwise
// `note` is "".
std::optional<SampleAnnotation> sample_annotation(const Sample& s, std::string& note);

}  // namespace qloss
