// ops.h: every differentiable op of core/, by family. Each is implemented next to its backward in
// the file named after its family; core/README.md lists the gradient of each input and the test
// that checks it.
//
// Shapes: rank <= 4, row-major. Broadcasting follows NumPy: shapes are aligned on the right and a
// dimension of 1 stretches to match; the gradient of a stretched input is summed back to its shape.
// Shape errors throw at graph-build time with both shapes in the message.
#pragma once
#include <vector>

#include "core/tensor.h"

namespace qloss {

// ---- elementwise.cpp
Tensor add(const Tensor& a, const Tensor& b);  // a + b, broadcast
Tensor sub(const Tensor& a, const Tensor& b);  // a - b, broadcast
Tensor mul(const Tensor& a, const Tensor& b);  // a * b, broadcast
Tensor mul_scalar(const Tensor& x, float s);   // x * s
Tensor relu(const Tensor& x);
Tensor leaky_relu(const Tensor& x, float negative_slope);
Tensor tanh(const Tensor& x);
Tensor square(const Tensor& x);
Tensor abs(const Tensor& x);  // abs'(0) = 0, as PyTorch

// The broadcast shape of a and b, or an error naming op and both shapes.
Shape broadcast_shape(const Shape& a, const Shape& b, const char* op);

// ---- matmul.cpp
// (M, K) @ (K, N) -> (M, N); (B, M, K) @ (B, K, N) -> (B, M, N); a rank-2 operand is shared by every
// batch: (M, K) @ (B, K, N) -> (B, M, N) and (B, M, K) @ (K, N) -> (B, M, N).
Tensor matmul(const Tensor& a, const Tensor& b);

// ---- reduce.cpp (sums accumulate in double, in a fixed order)
Tensor sum(const Tensor& x);                                 // all elements -> scalar
Tensor sum(const Tensor& x, int axis, bool keepdim = false);
// Σ x / (B_all · per_shape) for x (B, ...) whose leading axis holds a batch's shapes: per shape,
// then the shapes' tree (core/tree_sum.h). B_all is the whole batch's shape count: with batch_comm()
// of R ranks (core/batch_comm.h) every rank's shapes, and the value is the whole batch's on every
// rank — a collective, called by every rank at the same point. ∂x = g / (B_all · per_shape).
Tensor batch_mean(const Tensor& x, double per_shape);
struct MaxResult {
  Tensor values;
  Indices indices;  // position of the maximum along the axis; ties -> the lowest index
};
MaxResult max(const Tensor& x, int axis, bool keepdim = false);

// ---- shape_ops.cpp (all copy)
Tensor reshape(const Tensor& x, std::vector<int64_t> dims);  // one dimension may be -1 (inferred)
Tensor permute(const Tensor& x, const std::vector<int>& dims);
Tensor transpose(const Tensor& x, int axis0, int axis1);
Tensor concat(const std::vector<Tensor>& xs, int axis);

// ---- index_ops.cpp (backward is a deterministic scatter-add: no atomics, a fixed order)
// out = x with axis restricted to the listed positions, in order: out.shape[axis] = index.size().
Tensor index_select(const Tensor& x, int axis, const std::vector<int64_t>& index);
// torch.gather: out has index's shape; out[i][j][k] = x[i][index[i][j][k]][k] for axis 1, etc.
Tensor gather(const Tensor& x, int axis, const Indices& index);

}  // namespace qloss
