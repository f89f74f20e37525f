// shape_ops.cpp: reshape, permute/transpose and concat — all copy (a tensor is always contiguous: no views).
//
// concat sees tensors as (outer, A, inner) around its axis and moves blocks of rows; its backward
// moves the same blocks the other way.
#include <algorithm>

#include "core/autograd.h"
#include "core/error.h"
#include "core/ops.h"
#include "core/parallel.h"

namespace qloss {

static constexpr int64_t kShapeGrain = 1 << 15;

Tensor reshape(const Tensor& x, std::vector<int64_t> dims) {
  auto dims_str = [&] {
    std::string t = "[";
    for (size_t i = 0; i < dims.size(); ++i) t += (i ? ", " : "") + std::to_string(dims[i]);
    return t + "]";
  };
  int inferred = -1;
  int64_t known = 1;
  for (int i = 0; i < int(dims.size()); ++i) {
    if (dims[size_t(i)] == -1) {
      QLOSS_CHECK(inferred < 0, "reshape: more than one -1 in ", dims_str());
      inferred = i;
    } else {
      known *= dims[size_t(i)];
    }
  }
  if (inferred >= 0 && known > 0 && x.numel() % known == 0) dims[size_t(inferred)] = x.numel() / known;
  QLOSS_CHECK(inferred < 0 || dims[size_t(inferred)] >= 0, "reshape: cannot reshape ", x.shape().str(), " (",
              x.numel(), " elements) to ", dims_str());
  const Shape s(dims);
  QLOSS_CHECK(s.numel() == x.numel(), "reshape: cannot reshape ", x.shape().str(), " (", x.numel(),
              " elements) to ", dims_str());
  Tensor y = Tensor::from(s, x.values());
  record(y, Op::reshape, {x}, [x](TensorImpl& out) {
    float* gx = grad_or_null(x);
    const float* g = out.grad.data();
    parallel_for(x.numel(), kShapeGrain, [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) gx[i] += g[i];
    });
  });
  return y;
}

// y[c0, c1, c2, c3] = x at the coordinates permuted back; rank padded to 4 on the left.
Tensor permute(const Tensor& x, const std::vector<int>& dims) {
  const Shape& s = x.shape();
  const int r = s.rank;
  QLOSS_CHECK(int(dims.size()) == r, "permute: ", dims.size(), " axes given for a tensor of shape ", s.str());
  std::vector<bool> used(size_t(r), false);
  Shape out = s;
  std::array<int64_t, 4> in_stride{}, od{1, 1, 1, 1}, st{0, 0, 0, 0};
  for (int64_t i = r - 1, acc = 1; i >= 0; --i) in_stride[size_t(i)] = acc, acc *= s[int(i)];
  for (int i = 0; i < r; ++i) {
    const int d = normalize_axis(dims[size_t(i)], r, "permute");
    QLOSS_CHECK(!used[size_t(d)], "permute: axis ", d, " appears twice");
    used[size_t(d)] = true;
    out[i] = s[d];
    od[4 - r + i] = s[d];
    st[4 - r + i] = in_stride[d];
  }
  Tensor y = empty_like_shape(out);
  // src[o] = offset in x of output element o
  std::vector<int64_t> src(size_t(x.numel()));
  parallel_for(od[0] * od[1], 1, [&](int64_t b, int64_t e) {
    for (int64_t j = b; j < e; ++j) {
      const int64_t c0 = j / od[1], c1 = j % od[1];
      int64_t o = j * od[2] * od[3];
      for (int64_t c2 = 0; c2 < od[2]; ++c2)
        for (int64_t c3 = 0; c3 < od[3]; ++c3) src[size_t(o++)] = c0 * st[0] + c1 * st[1] + c2 * st[2] + c3 * st[3];
    }
  });
  const float* px = x.data();
  float* py = y.data();
  parallel_for(y.numel(), kShapeGrain, [&](int64_t b, int64_t e) {
    for (int64_t o = b; o < e; ++o) py[o] = px[src[size_t(o)]];
  });
  record(y, Op::permute, {x}, [x, src = std::move(src)](TensorImpl& out) {
    float* gx = grad_or_null(x);  // a permutation: every x element receives exactly one gradient
    const float* g = out.grad.data();
    parallel_for(int64_t(src.size()), kShapeGrain, [&](int64_t b, int64_t e) {
      for (int64_t o = b; o < e; ++o) gx[src[size_t(o)]] += g[o];
    });
  });
  return y;
}

Tensor transpose(const Tensor& x, int axis0, int axis1) {
  std::vector<int> dims(size_t(x.rank()));
  for (int i = 0; i < x.rank(); ++i) dims[size_t(i)] = i;
  std::swap(dims[size_t(normalize_axis(axis0, x.rank(), "transpose"))],
            dims[size_t(normalize_axis(axis1, x.rank(), "transpose"))]);
  return permute(x, dims);
}

// dst[o, dst_at + a, i] (+)= src[o, src_at + a, i] for a < len, with both seen as (outer, axis, inner).
struct AxisBlock {
  int64_t outer, inner, len;
  int64_t src_axis, src_at, dst_axis, dst_at;

  AxisBlock reversed() const { return {outer, inner, len, dst_axis, dst_at, src_axis, src_at}; }

  // For each outer index the block is one contiguous run of len * inner values on both sides.
  void copy(const float* src, float* dst, bool accumulate) const {
    const int64_t run = len * inner;
    parallel_for(outer, std::max<int64_t>(1, kShapeGrain / std::max<int64_t>(1, run)), [&](int64_t b, int64_t e) {
      for (int64_t o = b; o < e; ++o) {
        const float* s = src + (o * src_axis + src_at) * inner;
        float* d = dst + (o * dst_axis + dst_at) * inner;
        if (accumulate)
          for (int64_t i = 0; i < run; ++i) d[i] += s[i];
        else
          std::copy_n(s, run, d);
      }
    });
  }
};

static void outer_inner(const Shape& s, int axis, int64_t& outer, int64_t& inner) {
  outer = inner = 1;
  for (int i = 0; i < axis; ++i) outer *= s[i];
  for (int i = axis + 1; i < s.rank; ++i) inner *= s[i];
}

Tensor concat(const std::vector<Tensor>& xs, int axis) {
  QLOSS_CHECK(!xs.empty(), "concat: no tensors given");
  const Shape& s0 = xs[0].shape();
  const int a = normalize_axis(axis, s0.rank, "concat");
  Shape out = s0;
  out[a] = 0;
  for (const Tensor& t : xs) {
    Shape cmp = t.shape();
    QLOSS_CHECK(cmp.rank == s0.rank, "concat: shapes ", s0.str(), " and ", cmp.str(), " differ in rank");
    cmp[a] = s0[a];
    QLOSS_CHECK(cmp == s0, "concat: shapes ", s0.str(), " and ", t.shape().str(), " differ outside axis ", a);
    out[a] += t.shape()[a];
  }
  int64_t outer, inner;
  outer_inner(s0, a, outer, inner);
  Tensor y = empty_like_shape(out);
  std::vector<AxisBlock> blocks;
  for (int64_t at = 0; const Tensor& t : xs) {
    blocks.push_back({outer, inner, t.shape()[a], t.shape()[a], 0, out[a], at});
    blocks.back().copy(t.data(), y.data(), false);
    at += t.shape()[a];
  }
  record(y, Op::concat, xs, [xs, blocks](TensorImpl& out) {
    for (size_t k = 0; k < xs.size(); ++k) {
      if (float* gx = grad_or_null(xs[k])) {
        blocks[k].reversed().copy(out.grad.data(), gx, true);
      }
    }
  });
  return y;
}

}  // namespace qloss
