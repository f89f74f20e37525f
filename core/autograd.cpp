// autograd.cpp: grad mode, the tape record, and the reverse sweep (micrograd's backward()):
// a topological order of the graph, then each node's derivative rule in the reverse order.
// The fast tier's sweep — groups of nodes at once, Adam's hook as leaves complete — is
// core/fast/wave_sweep.cpp.
#include "core/autograd.h"

#include <algorithm>
#include <unordered_set>

#include "core/error.h"

namespace qloss {

static thread_local bool g_grad_enabled = true;

bool grad_enabled() { return g_grad_enabled; }

GradModeScope::GradModeScope(bool on) : previous_(g_grad_enabled) { g_grad_enabled = on; }
GradModeScope::~GradModeScope() { g_grad_enabled = previous_; }

static thread_local int g_group = -1;

int& recording_group() { return g_group; }

void record(Tensor& out, Op op, std::vector<Tensor> inputs,
            std::function<void(TensorImpl& out)> backward) {
  if (!g_grad_enabled) return;
  bool any = false;
  for (const Tensor& t : inputs) any = any || t.requires_grad();
  if (!any) return;
  auto node = std::make_shared<Node>();
  node->op = op;
  node->group = g_group;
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
std::vector<std::shared_ptr<TensorImpl>> topological_order(const std::shared_ptr<TensorImpl>& root) {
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
  if (is_leaf()) return;
  // The sweep: outputs before inputs. A node whose output received a gradient runs its rule,
  // which adds into its inputs' gradients; then its closure (and the tensors it saved) and the
  // gradient of its non-leaf output are released, so memory falls as the sweep proceeds.
  std::vector<std::shared_ptr<TensorImpl>> order = topological_order(ptr());
  std::reverse(order.begin(), order.end());
  for (std::shared_ptr<TensorImpl>& t : order) {
    if (!t->node) continue;  // a leaf: its gradient is complete once the sweep ends
    if (!t->grad.empty()) t->node->backward(*t);
    std::vector<float>().swap(t->grad);
    t->node.reset();
  }
}

}  // namespace qloss
