// elementwise.cpp: broadcasting binary ops and pointwise unary ops, each forward with its backward.
//
// Binary ops pad both shapes to rank 4 on the left (NumPy broadcasting); an input dimension of 1
// against a larger output dimension has stride 0. The backward of a stretched input sums the
// output gradient over the stretched dimensions: one thread per input element, in a fixed order.
#include <cmath>

#include "core/autograd.h"
#include "core/error.h"
#include "core/ops.h"
#include "core/parallel.h"

namespace qloss {

static constexpr int64_t kElementwiseGrain = 1 << 15;

Shape broadcast_shape(const Shape& a, const Shape& b, const char* op) {
  Shape out;
  out.rank = std::max(a.rank, b.rank);
  for (int i = 0; i < out.rank; ++i) {
    int64_t da = i < out.rank - a.rank ? 1 : a[i - (out.rank - a.rank)];
    int64_t db = i < out.rank - b.rank ? 1 : b[i - (out.rank - b.rank)];
    QLOSS_CHECK(da == db || da == 1 || db == 1, op, ": shapes ", a.str(), " and ", b.str(),
                " cannot be broadcast together");
    out[i] = std::max(da, db);
    if (da == 0 || db == 0) out[i] = 0;
  }
  return out;
}

// Output dims and the strides of one input in them (0 where the input is stretched), rank 4.
struct Strided {
  std::array<int64_t, 4> dims{1, 1, 1, 1};     // output dims
  std::array<int64_t, 4> in_dims{1, 1, 1, 1};  // input dims, left-padded with 1
  std::array<int64_t, 4> stride{0, 0, 0, 0};   // input stride per output dim
  bool identity, single;                       // fast paths: same shape; one element

  Strided(const Shape& out, const Shape& in) : identity(out == in), single(in.numel() == 1) {
    for (int i = 0; i < out.rank; ++i) dims[4 - out.rank + i] = out[i];
    for (int i = 0; i < in.rank; ++i) in_dims[4 - in.rank + i] = in[i];
    int64_t s = 1;
    for (int i = 3; i >= 0; --i) {
      stride[i] = in_dims[i] == 1 ? 0 : s;
      s *= in_dims[i];
    }
  }
  // Input offset of output element o.
  int64_t offset(int64_t o) const {
    if (identity) return o;
    if (single) return 0;
    int64_t off = 0;
    for (int i = 3; i >= 0; --i) {
      off += (o % dims[i]) * stride[i];
      o /= dims[i];
    }
    return off;
  }
};

// gin (input shape) += sum of g (output shape) over the input's stretched dimensions.
static void reduce_broadcast(const float* g, const Strided& s, float* gin) {
  const auto& od = s.dims;
  const auto& id = s.in_dims;
  const int64_t os[4] = {od[1] * od[2] * od[3], od[2] * od[3], od[3], 1};
  const int64_t n_in = id[0] * id[1] * id[2] * id[3];
  parallel_for(n_in, 256, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      int64_t c[4], r = i;
      for (int k = 3; k >= 0; --k) c[k] = r % id[k], r /= id[k];
      int64_t lo[4], hi[4];
      for (int k = 0; k < 4; ++k) {
        bool stretched = id[k] == 1 && od[k] != 1;
        lo[k] = stretched ? 0 : c[k];
        hi[k] = stretched ? od[k] : c[k] + 1;
      }
      double acc = 0.0;
      for (int64_t x0 = lo[0]; x0 < hi[0]; ++x0)
        for (int64_t x1 = lo[1]; x1 < hi[1]; ++x1)
          for (int64_t x2 = lo[2]; x2 < hi[2]; ++x2)
            for (int64_t x3 = lo[3]; x3 < hi[3]; ++x3) acc += g[x0 * os[0] + x1 * os[1] + x2 * os[2] + x3];
      gin[i] += float(acc);
    }
  });
}

// One broadcasting binary op: y = f(a, b); dL/da = da(g, a, b); dL/db = db(g, a, b).
template <class F, class DA, class DB>
static Tensor binary_op(Op op, const Tensor& a, const Tensor& b, F f, DA da, DB db) {
  const Shape out_shape = broadcast_shape(a.shape(), b.shape(), op_name(op));
  Tensor y = empty_like_shape(out_shape);
  const Strided sa(out_shape, a.shape()), sb(out_shape, b.shape());
  const float *pa = a.data(), *pb = b.data();
  float* py = y.data();
  parallel_for(y.numel(), kElementwiseGrain, [&](int64_t begin, int64_t end) {
    for (int64_t o = begin; o < end; ++o) py[o] = f(pa[sa.offset(o)], pb[sb.offset(o)]);
  });
  record(y, op, {a, b}, [a, b, sa, sb, da, db](TensorImpl& out) {
    const float *g = out.grad.data(), *pa = a.data(), *pb = b.data();
    const int64_t n = int64_t(out.data.size());
    auto push = [&](const Tensor& in, const Strided& s, auto d) {
      float* gin = grad_or_null(in);
      if (!gin) return;
      const bool same = in.shape() == out.shape;
      std::vector<float> tmp(same ? 0 : size_t(n));
      float* dst = same ? gin : tmp.data();
      parallel_for(n, kElementwiseGrain, [&](int64_t begin, int64_t end) {
        for (int64_t o = begin; o < end; ++o) {
          float v = d(g[o], pa[sa.offset(o)], pb[sb.offset(o)]);
          dst[o] = same ? dst[o] + v : v;
        }
      });
      if (!same) reduce_broadcast(tmp.data(), s, gin);
    };
    push(a, sa, da);
    push(b, sb, db);
  });
  return y;
}

Tensor add(const Tensor& a, const Tensor& b) {
  return binary_op(Op::add, a, b, [](float x, float y) { return x + y; },
                   [](float g, float, float) { return g; }, [](float g, float, float) { return g; });
}

Tensor sub(const Tensor& a, const Tensor& b) {
  return binary_op(Op::sub, a, b, [](float x, float y) { return x - y; },
                   [](float g, float, float) { return g; }, [](float g, float, float) { return -g; });
}

Tensor mul(const Tensor& a, const Tensor& b) {
  return binary_op(Op::mul, a, b, [](float x, float y) { return x * y; },
                   [](float g, float, float y) { return g * y; }, [](float g, float x, float) { return g * x; });
}

// One pointwise op: y = f(x); dL/dx = g * dydx(x, y). The backward reads y from the output.
template <class F, class D>
static Tensor unary_op(Op op, const Tensor& x, F f, D dydx) {
  Tensor y = empty_like_shape(x.shape());
  const float* px = x.data();
  float* py = y.data();
  parallel_for(x.numel(), kElementwiseGrain, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) py[i] = f(px[i]);
  });
  record(y, op, {x}, [x, dydx](TensorImpl& out) {
    float* gx = grad_or_null(x);
    const float *g = out.grad.data(), *px = x.data(), *py = out.data.data();
    parallel_for(x.numel(), kElementwiseGrain, [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i) gx[i] += g[i] * dydx(px[i], py[i]);
    });
  });
  return y;
}

Tensor mul_scalar(const Tensor& x, float s) {
  return unary_op(Op::mul_scalar, x, [s](float v) { return v * s; }, [s](float, float) { return s; });
}

// relu'(0) = 0 and leaky_relu'(0) = slope, as PyTorch.
Tensor relu(const Tensor& x) {
  return unary_op(Op::relu, x, [](float v) { return v > 0.0f ? v : 0.0f; },
                  [](float v, float) { return v > 0.0f ? 1.0f : 0.0f; });
}

Tensor leaky_relu(const Tensor& x, float slope) {
  return unary_op(Op::leaky_relu, x, [slope](float v) { return v > 0.0f ? v : v * slope; },
                  [slope](float v, float) { return v > 0.0f ? 1.0f : slope; });
}

Tensor tanh(const Tensor& x) {
  return unary_op(Op::tanh, x, [](float v) { return std::tanh(v); }, [](float, float y) { return 1.0f - y * y; });
}

Tensor square(const Tensor& x) {
  return unary_op(Op::square, x, [](float v) { return v * v; }, [](float v, float) { return 2.0f * v; });
}

Tensor abs(const Tensor& x) {
  return unary_op(Op::abs, x, [](float v) { return std::abs(v); },
                  [](float v, float) { return v > 0.0f ? 1.0f : (v < 0.0f ? -1.0f : 0.0f); });
}

}  // namespace qloss
