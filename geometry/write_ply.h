// write_ply.h: write a triangle mesh or a point cloud as a binary little-endian PLY file.
//
// Positions (and normals) are stored as double, so a file reads back to the same numbers;
// faces as "property list uchar int vertex_indices"; colours as uchar red, green, blue.
// Both files read back with read_ply (read_ply.h) and open in MeshLab and CloudCompare.
#pragma once
#include <string>

#include "geometry/mesh.h"

namespace qloss {

using MatrixX3u8 = Eigen::Matrix<unsigned char, Eigen::Dynamic, 3, Eigen::RowMajor>;

// Inputs: path, V #V by 3 positions, F #F by 3 triangles (indices into V).
void write_ply(const std::string& path, const MatrixX3d& V, const MatrixX3i& F);

// Inputs:
//   path     file to write
//   P        #P by 3 point positions
//   N        #P by 3 per-point normals, or nullptr for none
//   colours  #P by 3 RGB colours in 0..255, or nullptr for none
void write_point_cloud_ply(const std::string& path, const MatrixX3d& P, const MatrixX3d* N = nullptr,
                           const MatrixX3u8* colours = nullptr);

}  // namespace qloss
