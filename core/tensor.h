// tensor.h: the one data type of qloss's autodiff — a float32 array with a gradient and a graph node.
//
// A tensor is a shape of rank <= 4 and a contiguous row-major float buffer, plus `grad` (same size,
// allocated on first use) and the `node` of the op that made it. `Tensor` is a cheap handle (a
// shared pointer): copying a Tensor shares the same storage, like a Python reference. Ops never
// alias storage: reshape and transpose copy.
//
// The tape is eager (micrograd's design): every op computes its output at once and, when grad
// mode is on and an input requires grad, records a Node with its inputs and a backward closure.
// backward() on a scalar sorts the graph topologically and runs the closures in reverse.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "core/op_list.h"

namespace qloss {

constexpr int kMaxRank = 4;

struct Shape {
  int rank = 0;
  std::array<int64_t, kMaxRank> dims{};

  Shape() = default;
  Shape(std::initializer_list<int64_t> d);
  explicit Shape(const std::vector<int64_t>& d);

  int64_t operator[](int axis) const { return dims[axis]; }
  int64_t& operator[](int axis) { return dims[axis]; }
  int64_t numel() const;
  std::vector<int64_t> vec() const { return {dims.begin(), dims.begin() + rank}; }
  bool operator==(const Shape& o) const;
  bool operator!=(const Shape& o) const { return !(*this == o); }
  std::string str() const;  // "[2, 3]"; a scalar is "[]"
};

// Integer indices with a shape: argmax results, nearest-neighbour lists, gather indices.
struct Indices {
  Shape shape;
  std::vector<int64_t> data;
};

struct TensorImpl;

// The record of one op in the graph: its inputs and how to push the output's gradient into them.
struct Node {
  Op op{};  // which op recorded it (core/op_list.h)
  int group = -1;  // the NodeGroup it was recorded in (core/fast/wave_sweep.h), -1 for none
  std::vector<std::shared_ptr<TensorImpl>> inputs;
  std::function<void(TensorImpl& out)> backward;  // reads out.grad, accumulates into inputs' grad
};

struct TensorImpl {
  Shape shape;
  std::vector<float> data;
  std::vector<float> grad;  // empty until a gradient is accumulated
  bool requires_grad = false;
  std::shared_ptr<Node> node;  // null for leaves
};

class Tensor {
 public:
  Tensor() = default;
  explicit Tensor(std::shared_ptr<TensorImpl> impl) : impl_(std::move(impl)) {}

  static Tensor zeros(const Shape& shape, bool requires_grad = false);
  static Tensor full(const Shape& shape, float value, bool requires_grad = false);
  static Tensor from(const Shape& shape, std::vector<float> values, bool requires_grad = false);
  static Tensor scalar(float value, bool requires_grad = false) { return full(Shape{}, value, requires_grad); }

  bool defined() const { return impl_ != nullptr; }
  const Shape& shape() const { return impl_->shape; }
  int rank() const { return impl_->shape.rank; }
  int64_t size(int axis) const;  // negative axes count from the end
  int64_t numel() const { return int64_t(impl_->data.size()); }

  float* data() { return impl_->data.data(); }
  const float* data() const { return impl_->data.data(); }
  std::vector<float>& values() { return impl_->data; }
  const std::vector<float>& values() const { return impl_->data; }
  float item() const;  // the value of a one-element tensor

  bool requires_grad() const { return impl_->requires_grad; }
  Tensor& set_requires_grad(bool on);
  bool is_leaf() const { return impl_->node == nullptr; }
  bool has_grad() const { return !impl_->grad.empty(); }
  const std::vector<float>& grad() const { return impl_->grad; }
  float* grad_data();  // allocates a zero gradient on first use
  void zero_grad() { std::vector<float>().swap(impl_->grad); }  // frees the buffer

  // Reverse sweep from this tensor. Without an argument the tensor must hold one element (its
  // gradient seed is 1); otherwise `grad_output` has this tensor's shape. Frees the graph.
  void backward();
  void backward(const Tensor& grad_output);

  TensorImpl* impl() const { return impl_.get(); }
  const std::shared_ptr<TensorImpl>& ptr() const { return impl_; }

 private:
  std::shared_ptr<TensorImpl> impl_;
};

// An uninitialised-looking but zero-filled output tensor for an op (never requires grad itself;
// record() in autograd.h decides that).
Tensor empty_like_shape(const Shape& shape);

// Normalise a possibly negative axis against a rank, throwing with the op name when out of range.
int normalize_axis(int axis, int rank, const char* op);

}  // namespace qloss
