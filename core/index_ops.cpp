// index_ops.cpp: index_select and gather, forward with a deterministic scatter-add backward.
//
// Both are "out row r is x row src[r]" for rows of a fixed length L (L = inner size for
// index_select, 1 for gather). The backward dx[src[r]] += dy[r] may hit one x row many times, so it
// is never run in parallel over r: a counting sort groups, for every x row, the output rows that
// read it in increasing order, and each x row sums its group — one thread per x row, fixed order.
#include "core/autograd.h"
#include "core/error.h"
#include "core/ops.h"
#include "core/parallel.h"

namespace qloss {

struct RowGather {
  int64_t row_len = 1, x_rows = 0;
  std::vector<int64_t> src;  // for each output row, the x row it copies

  void forward(const float* x, float* y) const {
    parallel_for(int64_t(src.size()), std::max<int64_t>(1, 4096 / row_len), [&](int64_t b, int64_t e) {
      for (int64_t r = b; r < e; ++r) std::copy_n(x + src[size_t(r)] * row_len, row_len, y + r * row_len);
    });
  }

  void backward(const float* gy, float* gx) const {
    std::vector<int64_t> start(size_t(x_rows) + 1, 0), order(src.size());
    for (int64_t s : src) ++start[size_t(s) + 1];
    for (int64_t i = 0; i < x_rows; ++i) start[size_t(i) + 1] += start[size_t(i)];
    std::vector<int64_t> fill(start.begin(), start.end() - 1);
    for (size_t r = 0; r < src.size(); ++r) order[size_t(fill[size_t(src[r])]++)] = int64_t(r);
    parallel_for(x_rows, std::max<int64_t>(1, 4096 / row_len), [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) {
        float* dst = gx + i * row_len;
        for (int64_t k = start[size_t(i)]; k < start[size_t(i) + 1]; ++k) {
          const float* g = gy + order[size_t(k)] * row_len;
          for (int64_t j = 0; j < row_len; ++j) dst[j] += g[j];
        }
      }
    });
  }
};

static Tensor run_gather(Op op, const Tensor& x, const Shape& out_shape, RowGather rg) {
  Tensor y = empty_like_shape(out_shape);
  rg.forward(x.data(), y.data());
  record(y, op, {x}, [x, rg = std::move(rg)](TensorImpl& out) { rg.backward(out.grad.data(), grad_or_null(x)); });
  return y;
}

Tensor index_select(const Tensor& x, int axis, const std::vector<int64_t>& index) {
  const Shape& s = x.shape();
  const int a = normalize_axis(axis, s.rank, "index_select");
  for (size_t i = 0; i < index.size(); ++i)
    QLOSS_CHECK(index[i] >= 0 && index[i] < s[a], "index_select: index[", i, "] = ", index[i],
                " is out of range for axis ", a, " of shape ", s.str());
  int64_t outer = 1, inner = 1;
  for (int i = 0; i < a; ++i) outer *= s[i];
  for (int i = a + 1; i < s.rank; ++i) inner *= s[i];
  const int64_t n = int64_t(index.size());
  RowGather rg{inner, outer * s[a], std::vector<int64_t>(size_t(outer * n))};
  for (int64_t o = 0; o < outer; ++o)
    for (int64_t i = 0; i < n; ++i) rg.src[size_t(o * n + i)] = o * s[a] + index[size_t(i)];
  Shape out = s;
  out[a] = n;
  return run_gather(Op::index_select, x, out, std::move(rg));
}

Tensor gather(const Tensor& x, int axis, const Indices& index) {
  const Shape &s = x.shape(), &is = index.shape;
  const int a = normalize_axis(axis, s.rank, "gather");
  QLOSS_CHECK(is.rank == s.rank, "gather: index shape ", is.str(), " and input shape ", s.str(), " differ in rank");
  QLOSS_CHECK(int64_t(index.data.size()) == is.numel(), "gather: index holds ", index.data.size(),
              " values for shape ", is.str());
  for (int d = 0; d < s.rank; ++d)
    QLOSS_CHECK(d == a || is[d] <= s[d], "gather: index shape ", is.str(), " exceeds input shape ", s.str(),
                " on axis ", d);
  std::array<int64_t, kMaxRank> stride{};
  for (int64_t d = s.rank - 1, acc = 1; d >= 0; --d) stride[size_t(d)] = acc, acc *= s[int(d)];
  RowGather rg{1, s.numel(), std::vector<int64_t>(index.data.size())};
  for (int64_t e = 0; e < is.numel(); ++e) {
    int64_t r = e, off = 0;
    for (int d = s.rank - 1; d >= 0; --d) {
      int64_t c = r % is[d];
      r /= is[d];
      if (d == a) {
        c = index.data[size_t(e)];
        QLOSS_CHECK(c >= 0 && c < s[a], "gather: index value ", c, " at position ", e, " is out of range for axis ",
                    a, " of shape ", s.str());
      }
      off += c * stride[size_t(d)];
    }
    rg.src[size_t(e)] = off;
  }
  return run_gather(Op::gather, x, is, std::move(rg));
}

}  // namespace qloss
