// autograd.cpp: grad mode, the tape record, and the reverse sweep (micrograd's backward()).
#include "core/autograd.h"

#include <algorithm>
#include <unordered_map>
#include <unordered_set>

#include "core/error.h"
#include "core/parallel.h"
#include "core/profile.h"

namespace qloss {

static thread_local bool g_grad_enabled = true;

bool grad_enabled() { return g_grad_enabled; }

GradModeScope::GradModeScope(bool on) : previous_(g_grad_enabled) { g_grad_enabled = on; }
GradModeScope::~GradModeScope() { g_grad_enabled = previous_; }

static thread_local int g_group = -1;

NodeGroup::NodeGroup(int id) : previous_(g_group) { g_group = id; }
NodeGroup::~NodeGroup() { g_group = previous_; }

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

// One reverse sweep: the nodes outputs before inputs (the topological order reversed), the leaf
// hook and, for it, how many nodes still to run use each leaf.
struct Sweep {
  std::vector<std::shared_ptr<TensorImpl>> order;
  const LeafHook* on_leaf;
  std::unordered_map<TensorImpl*, int64_t> uses;  // leaf -> nodes still to run that use it
};

// A node's backward, if its output received a gradient; timed as its op's stage on the sweep's
// thread (stage timers are per thread).
static void run_node(TensorImpl& t, bool timed) {
  if (t.grad.empty()) return;
  StageTimer timer(timed && profile_ops_enabled() ? backward_stage(t.node->op) : nullptr);
  t.node->backward(t);
}

// After a node has run: its closure (and the tensors it saved) and its output's gradient go at once.
static void release(TensorImpl& t) {
  t.node->backward = nullptr;
  std::vector<float>().swap(t.grad);
}

// Then, on the sweep's thread: each leaf whose last user this was goes to the hook; the node goes.
static void retire(Sweep& s, TensorImpl& t) {
  if (s.on_leaf)
    for (const auto& in : t.node->inputs)
      if (in->requires_grad && !in->node && --s.uses[in.get()] == 0) (*s.on_leaf)(*in);
  t.node.reset();
}

// Up to `threads` groups (NodeGroup) that follow each other from position i of the order, and
// the nodes between them, when their backwards may run at once: no node of a later group makes a
// tensor that an earlier node of the wave (another group's, or an ungrouped one between them)
// takes as input, and no two of them write one gradient buffer. The ungrouped nodes between
// them run after the groups, in their order; so every gradient buffer receives its terms in the
// sweep's order, and the bits are those of the plain sweep. Fewer than two groups: no wave.
struct Wave {
  std::vector<std::vector<size_t>> groups;  // positions of each group's nodes, in order
  size_t end = 0;                           // one past the wave's last position
};

static Wave find_wave(const Sweep& s, size_t i, int threads) {
  Wave w;
  std::unordered_set<TensorImpl*> inputs, written;  // of the wave's nodes outside the open group
  std::vector<TensorImpl*> open_inputs, open_written;
  auto close_group = [&] {
    inputs.insert(open_inputs.begin(), open_inputs.end());
    written.insert(open_written.begin(), open_written.end());
    open_inputs.clear(), open_written.clear();
  };
  auto conflicts = [&](const TensorImpl& t) {
    if (inputs.count(const_cast<TensorImpl*>(&t))) return true;
    for (const auto& in : t.node->inputs)
      if (in->requires_grad && written.count(in.get())) return true;
    return false;
  };
  auto note = [&](const TensorImpl& t, std::vector<TensorImpl*>& in_to, std::vector<TensorImpl*>& written_to) {
    for (const auto& in : t.node->inputs) {
      in_to.push_back(in.get());
      if (in->requires_grad) written_to.push_back(in.get());
    }
  };
  for (size_t j = i; j < s.order.size(); ++j) {
    const TensorImpl& t = *s.order[j];
    if (!t.node) continue;  // a leaf: nothing runs
    const int g = t.node->group;
    const bool same = !w.groups.empty() && g >= 0 && g == s.order[w.groups.back().front()]->node->group;
    if (!same && g >= 0) {  // a new group
      if (int(w.groups.size()) == threads) break;
      bool seen = false;
      for (const auto& grp : w.groups) seen = seen || s.order[grp.front()]->node->group == g;
      if (seen) break;
      close_group();
      w.groups.emplace_back();
    }
    if (g < 0) {  // ungrouped: runs after the groups, if another group follows
      if (w.groups.empty() || int(w.groups.size()) == threads) break;
      close_group();
      note(t, open_inputs, open_written);
      close_group();
      continue;
    }
    if (w.groups.size() > 1 && conflicts(t)) {  // this group must wait: the wave ends before it
      w.groups.pop_back();
      w.end = w.groups.back().back() + 1;
      break;
    }
    note(t, open_inputs, open_written);
    w.groups.back().push_back(j);
    w.end = j + 1;
  }
  if (w.groups.size() < 2) w.groups.clear();
  return w;
}

// Runs every node once, outputs before inputs. After a node has run, its closure (and the tensors
// it saved) and the gradient of the non-leaf output are released at once, so memory falls as the
// sweep proceeds; the graph is gone when backward returns. With a hook, each leaf goes to it after
// the last node that uses it. Consecutive groups (NodeGroup) run as waves, one group per thread
// (find_wave); then the wave is retired in the sweep's order. A wave at 1 thread is never formed,
// and a wave's arithmetic is the plain sweep's: the same bits at any thread count.
static Sweep sweep_from(const std::shared_ptr<TensorImpl>& root, const LeafHook* on_leaf) {
  Sweep s{topological_order(root), on_leaf, {}};
  std::reverse(s.order.begin(), s.order.end());
  return s;
}

// The wave that starts at position i, if one does (an empty one otherwise).
static Wave wave_at(const Sweep& s, size_t i, int threads) {
  const TensorImpl& t = *s.order[i];
  return threads > 1 && t.node && t.node->group >= 0 ? find_wave(s, i, threads) : Wave{};
}

static void reverse_sweep(const std::shared_ptr<TensorImpl>& root, const LeafHook* on_leaf) {
  Sweep s = sweep_from(root, on_leaf);
  if (on_leaf)
    for (const auto& t : s.order)
      if (t->node)
        for (const auto& in : t->node->inputs)
          if (in->requires_grad && !in->node) ++s.uses[in.get()];
  const int threads = threads_here();
  for (size_t i = 0; i < s.order.size();) {
    const Wave w = wave_at(s, i, threads);
    if (!w.groups.empty()) {
      StageTimer timer(profile_ops_enabled() ? "backward: groups at once" : nullptr);
      parallel_jobs(int64_t(w.groups.size()), [&](int64_t g) {
        for (size_t j : w.groups[size_t(g)]) {
          run_node(*s.order[j], false);
          release(*s.order[j]);
        }
      });
    }
    // In the sweep's order, to the wave's end (without a wave: the one node at i), on this thread:
    // a node the wave did not run (an ungrouped one) runs, every node retires.
    for (const size_t end = w.groups.empty() ? i + 1 : w.end; i < end; ++i) {
      TensorImpl& t = *s.order[i];
      if (t.node && t.node->backward) {
        run_node(t, true);
        release(t);
      }
      if (t.node) retire(s, t);
      s.order[i].reset();
    }
  }
}

std::vector<std::vector<int>> backward_waves(const Tensor& root, int threads) {
  std::vector<std::vector<int>> waves;
  if (!root.defined() || !root.requires_grad() || root.is_leaf()) return waves;
  const Sweep s = sweep_from(root.ptr(), nullptr);
  for (size_t i = 0; i < s.order.size();) {
    const Wave w = wave_at(s, i, threads);
    if (w.groups.empty()) {
      ++i;
      continue;
    }
    waves.emplace_back();
    for (const auto& g : w.groups) waves.back().push_back(s.order[g.front()]->node->group);
    i = w.end;
  }
  return waves;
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
