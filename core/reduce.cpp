// reduce.cpp: sum over an axis or over everything, max over an axis, and a batch's mean over its shapes
// (batch_mean), forward with backward.
//
// An axis splits x into (outer, A, inner): y[o, i] = reduce over a of x[o, a, i]. Sums accumulate in
// double in the order a = 0, 1, ...; the total sum adds fixed-size chunk partials in chunk order.
#include <cmath>
#include <vector>

#include "core/autograd.h"
#include "core/batch_comm.h"
#include "core/error.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/tree_sum.h"

namespace qloss {

static constexpr int64_t kReduceGrain = 1 << 14;

struct AxisSplit {
  int64_t outer = 1, axis = 1, inner = 1;
  Shape out;  // the reduced shape, with or without the kept axis
};

static AxisSplit split_axis(const Shape& s, int axis, bool keepdim, const char* op) {
  const int a = normalize_axis(axis, s.rank, op);
  AxisSplit r;
  for (int i = 0; i < a; ++i) r.outer *= s[i];
  r.axis = s[a];
  for (int i = a + 1; i < s.rank; ++i) r.inner *= s[i];
  std::vector<int64_t> dims;
  for (int i = 0; i < s.rank; ++i)
    if (i != a) dims.push_back(s[i]);
    else if (keepdim) dims.push_back(1);
  r.out = Shape(dims);
  return r;
}

// y[o, i] = sum over a of x[o, a, i];  dx[o, a, i] += dy[o, i].
Tensor sum(const Tensor& x, int axis, bool keepdim) {
  const AxisSplit s = split_axis(x.shape(), axis, keepdim, "sum");
  Tensor y = empty_like_shape(s.out);
  const float* px = x.data();
  float* py = y.data();
  parallel_for(s.outer * s.inner, kReduceGrain / 16, [&](int64_t begin, int64_t end) {
    for (int64_t j = begin; j < end; ++j) {
      const int64_t o = j / s.inner, i = j % s.inner;
      double acc = 0.0;
      for (int64_t a = 0; a < s.axis; ++a) acc += px[(o * s.axis + a) * s.inner + i];
      py[j] = float(acc);
    }
  });
  record(y, Op::sum, {x}, [x, s](TensorImpl& out) {
    float* gx = grad_or_null(x);
    const float* g = out.grad.data();
    parallel_for(s.outer * s.axis, 16, [&](int64_t begin, int64_t end) {
      for (int64_t r = begin; r < end; ++r) {
        const float* grow = g + (r / s.axis) * s.inner;
        float* gxrow = gx + r * s.inner;
        for (int64_t i = 0; i < s.inner; ++i) gxrow[i] += grow[i];
      }
    });
  });
  return y;
}

// y = total / divisor, a sum of every value of x, on the tape: dx += dy / divisor.
static Tensor record_total(Op op, const Tensor& x, double total, double divisor) {
  Tensor y = Tensor::scalar(float(total / divisor));
  record(y, op, {x}, [x, divisor](TensorImpl& out) {
    float* gx = grad_or_null(x);
    const float g = float(out.grad[0] / divisor);
    parallel_for(x.numel(), kReduceGrain, [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i) gx[i] += g;
    });
  });
  return y;
}

// y = the sum of all x, from chunk partials added in chunk order.
Tensor sum(const Tensor& x) {
  const int64_t n = x.numel();
  std::vector<double> partial(size_t(chunk_count(n, kReduceGrain)), 0.0);
  const float* px = x.data();
  parallel_for(n, kReduceGrain, [&](int64_t begin, int64_t end) {
    double acc = 0.0;
    for (int64_t i = begin; i < end; ++i) acc += px[i];
    partial[size_t(begin / kReduceGrain)] = acc;
  });
  double total = 0.0;
  for (double p : partial) total += p;
  return record_total(Op::sum, x, total, 1.0);
}

// Each shape's values in order in double, the shapes in core/tree_sum.h's tree; sharded, the ranks'
// [tree | shapes] added across the ranks, so B_all and the sum are the whole batch's on every rank.
Tensor batch_mean(const Tensor& x, double per_shape) {
  QLOSS_CHECK(x.rank() >= 1 && x.numel() > 0, "batch_mean: the tensor of shape ", x.shape().str(), " is empty");
  const int64_t B = x.size(0), n = x.numel() / B;
  const float* px = x.data();
  std::vector<double> shapes(size_t(B), 0.0);
  parallel_for(B, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) {
      double acc = 0.0;
      for (int64_t i = 0; i < n; ++i) acc += px[b * n + i];
      shapes[size_t(b)] = acc;
    }
  });
  tree_sum(shapes.data(), B, 1);
  double whole[2] = {shapes[0], double(B)};  // [Σ | shapes]
  if (batch_comm().size() > 1) batch_comm().sum(whole, 2);
  return record_total(Op::batch_mean, x, whole[0], whole[1] * per_shape);
}

// y[o, i] = max over a of x[o, a, i] (NaN wins, ties -> lowest a);  dx[o, argmax, i] += dy[o, i].
MaxResult max(const Tensor& x, int axis, bool keepdim) {
  const AxisSplit s = split_axis(x.shape(), axis, keepdim, "max");
  QLOSS_CHECK(s.axis > 0, "max: axis ", axis, " of shape ", x.shape().str(), " is empty");
  MaxResult r{empty_like_shape(s.out), Indices{s.out, std::vector<int64_t>(size_t(s.out.numel()))}};
  const float* px = x.data();
  float* py = r.values.data();
  int64_t* pi = r.indices.data.data();
  parallel_for(s.outer * s.inner, kReduceGrain / 16, [&](int64_t begin, int64_t end) {
    for (int64_t j = begin; j < end; ++j) {
      const int64_t o = j / s.inner, i = j % s.inner;
      const float* col = px + o * s.axis * s.inner + i;
      float best = col[0];
      int64_t arg = 0;
      for (int64_t a = 1; a < s.axis; ++a) {
        const float v = col[a * s.inner];
        if (v > best || (std::isnan(v) && !std::isnan(best))) best = v, arg = a;
      }
      py[j] = best;
      pi[j] = arg;
    }
  });
  std::vector<int64_t> arg = r.indices.data;
  record(r.values, Op::max, {x}, [x, s, arg = std::move(arg)](TensorImpl& out) {
    float* gx = grad_or_null(x);
    const float* g = out.grad.data();
    parallel_for(s.outer * s.inner, kReduceGrain, [&](int64_t begin, int64_t end) {
      for (int64_t j = begin; j < end; ++j) {
        const int64_t o = j / s.inner, i = j % s.inner;
        gx[(o * s.axis + arg[size_t(j)]) * s.inner + i] += g[j];
      }
    });
  });
  return r;
}

}  // namespace qloss
