// fast/wave_sweep.cpp: the fast tier's reverse sweep, backward(root, hook) — the plain sweep of
// core/autograd.cpp (Tensor::backward: every node's rule, outputs before inputs), plus:
//   * each leaf handed to a hook as soon as its gradient is complete (Adam inside the backward,
//     tools/train/overlap.h), so the gradients of the whole model never exist together;
//   * consecutive NodeGroups (the decoder's patches) run at once, one thread each (find_wave),
//     with the plain sweep's bits at any thread count;
//   * each node's backward timed as its op's stage for `qloss bench --ops`.
// Plain counterpart: Tensor::backward() (core/autograd.cpp); tests/core/test_tensor.cpp holds the
// two to the same gradients.
#include "core/fast/wave_sweep.h"

#include <algorithm>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "core/error.h"
#include "core/fast/parallel_jobs.h"
#include "core/parallel.h"
#include "core/profile.h"

namespace qloss {

NodeGroup::NodeGroup(int id) : previous_(recording_group()) { recording_group() = id; }
NodeGroup::~NodeGroup() { recording_group() = previous_; }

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

}  // namespace qloss
