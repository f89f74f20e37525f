// autograd.cpp: grad mode, the tape record, and the reverse sweep (micrograd's backward()).
#include "core/autograd.h"

#include <unordered_map>
#include <unordered_set>

#include "core/error.h"
#include "core/profile.h"

namespace qloss {

static thread_local bool g_grad_enabled = true;

bool grad_enabled() { return g_grad_enabled; }

NoGradGuard::NoGradGuard() : previous_(g_grad_enabled) { g_grad_enabled = false; }
NoGradGuard::~NoGradGuard() { g_grad_enabled = previous_; }

void record(Tensor& out, Op op, std::vector<Tensor> inputs,
            std::function<void(TensorImpl& out)> backward) {
  if (!g_grad_enabled) return;
  bool any = false;
  for (const Tensor& t : inputs) any = any || t.requires_grad();
  if (!any) return;
  auto node = std::make_shared<Node>();
  node->op = op;
  for (const Tensor& t : inputs) node->inputs.push_back(t.ptr());
  node->backward = std::move(backward);
  out.impl()->requires_grad = true;
  out.impl()->node = std::move(node);
}

float* grad_or_null(const Tensor& t) {
  return t.requires_grad() ? const_cast<Tensor&>(t).grad_data() : nullptr;
}

Tensor detach(const Tensor& x) { return Tensor::from(x.shape(), x.values()); }

// Post-order depth-first search from `root`, iterative so deep graphs cannot overflow the stack.
// The order holds owning handles: releasing a node during the sweep must not free a tensor that
// is still to be visited.
static std::vector<std::shared_ptr<TensorImpl>> topological_order(const std::shared_ptr<TensorImpl>& root) {
  std::vector<std::shared_ptr<TensorImpl>> order;
  std::unordered_set<TensorImpl*> seen{root.get()};
  std::vector<std::pair<std::shared_ptr<TensorImpl>, size_t>> stack{{root, 0}};
  while (!stack.empty()) {
    TensorImpl* t = stack.back().first.get();
    size_t& next = stack.back().second;
    if (t->node && next < t->node->inputs.size()) {
      const std::shared_ptr<TensorImpl>& in = t->node->inputs[next++];
      if (in->requires_grad && seen.insert(in.get()).second) stack.push_back({in, 0});
    } else {
      order.push_back(std::move(stack.back().first));
      stack.pop_back();
    }
  }
  return order;
}

// "backward: OP" for each op: the stage names of profile_ops (core/profile.h), built once.
static const char* backward_stage(Op op) {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (std::string_view name : kOpNames) n.push_back("backward: " + std::string(name));
    return n;
  }();
  return names[size_t(op)].c_str();
}

// Runs every node once, outputs before inputs. After a node has run, its closure (and the tensors
// it saved) and the gradient of the non-leaf output are released at once, so memory falls as the
// sweep proceeds; the graph is gone when backward returns. With a hook, each leaf goes to it after
// the last node that uses it.
static void reverse_sweep(const std::shared_ptr<TensorImpl>& root, const LeafHook* on_leaf) {
  std::vector<std::shared_ptr<TensorImpl>> order = topological_order(root);
  std::unordered_map<TensorImpl*, int64_t> uses;  // leaf -> nodes still to run that use it
  if (on_leaf)
    for (const auto& t : order)
      if (t->node)
        for (const auto& in : t->node->inputs)
          if (in->requires_grad && !in->node) ++uses[in.get()];
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    TensorImpl* t = it->get();
    if (t->node) {
      if (!t->grad.empty()) {
        StageTimer timer(profile_ops_enabled() ? backward_stage(t->node->op) : nullptr);
        t->node->backward(*t);
      }
      if (on_leaf)
        for (const auto& in : t->node->inputs)
          if (in->requires_grad && !in->node && --uses[in.get()] == 0) (*on_leaf)(*in);
      t->node.reset();
      std::vector<float>().swap(t->grad);
    }
    it->reset();
  }
}

void backward(const Tensor& root, const LeafHook& on_leaf) {
  QLOSS_CHECK(root.numel() == 1 && root.requires_grad() && !root.is_leaf(),
              "backward(root, hook): the root must be a one-element result of ops that require grad, got shape ",
              root.shape().str());
  const_cast<Tensor&>(root).grad_data()[0] += 1.0f;
  reverse_sweep(root.ptr(), &on_leaf);
}

void Tensor::backward() {
  QLOSS_CHECK(numel() == 1, "backward() without a gradient needs a one-element tensor, got shape ",
              shape().str(), ": pass grad_output explicitly");
  backward(Tensor::full(shape(), 1.0f));
}

void Tensor::backward(const Tensor& grad_output) {
  QLOSS_CHECK(requires_grad(), "backward(): the tensor does not require grad (no input of its graph does, "
              "or it was computed under NoGradGuard)");
  QLOSS_CHECK(grad_output.shape() == shape(), "backward(): grad_output has shape ", grad_output.shape().str(),
              " but the tensor has shape ", shape().str());
  float* g = grad_data();
  for (int64_t i = 0; i < numel(); ++i) g[i] += grad_output.data()[i];
  if (!is_leaf()) reverse_sweep(ptr(), nullptr);
}

}  // namespace qloss
