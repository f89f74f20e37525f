// tensor.cpp: shapes, construction and element access of Tensor.
#include "core/tensor.h"

#include <sstream>

#include "core/error.h"

namespace qloss {

Shape::Shape(std::initializer_list<int64_t> d) : Shape(std::vector<int64_t>(d)) {}

Shape::Shape(const std::vector<int64_t>& d) {
  QLOSS_CHECK(d.size() <= size_t(kMaxRank), "tensor rank ", d.size(), " exceeds the maximum of ", kMaxRank);
  rank = int(d.size());
  for (int i = 0; i < rank; ++i) {
    QLOSS_CHECK(d[i] >= 0, "negative dimension ", d[i], " in shape");
    dims[i] = d[i];
  }
}

int64_t Shape::numel() const {
  int64_t n = 1;
  for (int i = 0; i < rank; ++i) n *= dims[i];
  return n;
}

bool Shape::operator==(const Shape& o) const {
  if (rank != o.rank) return false;
  for (int i = 0; i < rank; ++i)
    if (dims[i] != o.dims[i]) return false;
  return true;
}

std::string Shape::str() const {
  std::ostringstream s;
  s << '[';
  for (int i = 0; i < rank; ++i) s << (i ? ", " : "") << dims[i];
  s << ']';
  return s.str();
}

int normalize_axis(int axis, int rank, const char* op) {
  int a = axis < 0 ? axis + rank : axis;
  QLOSS_CHECK(a >= 0 && a < rank, op, ": axis ", axis, " is out of range for a tensor of rank ", rank);
  return a;
}

Tensor empty_like_shape(const Shape& shape) {
  auto impl = std::make_shared<TensorImpl>();
  impl->shape = shape;
  impl->data.assign(size_t(shape.numel()), 0.0f);
  return Tensor(std::move(impl));
}

Tensor Tensor::zeros(const Shape& shape, bool requires_grad) { return full(shape, 0.0f, requires_grad); }

Tensor Tensor::full(const Shape& shape, float value, bool requires_grad) {
  Tensor t = empty_like_shape(shape);
  std::fill(t.impl_->data.begin(), t.impl_->data.end(), value);
  t.impl_->requires_grad = requires_grad;
  return t;
}

Tensor Tensor::from(const Shape& shape, std::vector<float> values, bool requires_grad) {
  QLOSS_CHECK(int64_t(values.size()) == shape.numel(), "Tensor::from: shape ", shape.str(), " holds ",
              shape.numel(), " values but ", values.size(), " were given");
  auto impl = std::make_shared<TensorImpl>();
  impl->shape = shape;
  impl->data = std::move(values);
  impl->requires_grad = requires_grad;
  return Tensor(std::move(impl));
}

int64_t Tensor::size(int axis) const { return impl_->shape[normalize_axis(axis, rank(), "size")]; }

float Tensor::item() const {
  QLOSS_CHECK(numel() == 1, "item(): the tensor has shape ", shape().str(), ", not one element");
  return impl_->data[0];
}

Tensor& Tensor::set_requires_grad(bool on) {
  QLOSS_CHECK(is_leaf() || on, "set_requires_grad(false) on a non-leaf tensor: use detach()");
  impl_->requires_grad = on;
  return *this;
}

float* Tensor::grad_data() {
  if (impl_->grad.empty()) impl_->grad.assign(impl_->data.size(), 0.0f);
  return impl_->grad.data();
}

}  // namespace qloss
