// index_table.h: a hash set of indices into the caller's own arrays, compared by what they index.
//
// Welding vertices and finding duplicate faces of a mesh of n elements need a set of the
// elements seen so far. A node-based std::unordered_map or std::set spends 48-64 bytes per
// element (a heap node and a bucket); this table holds only the element's int index in an
// open-addressing array (linear probing, at most half full, doubled when it would be more): 8 to
// 16 bytes per element. `hash(i)` and `equal(i, j)` read the elements themselves. The indices an
// insertion returns do not depend on the table's size, so results are the same as with any other
// exact set.
#pragma once
#include <cstdint>
#include <vector>

namespace qloss {

template <class Hash, class Equal>
class IndexTable {
 public:
  IndexTable(Hash hash, Equal equal) : hash_(hash), equal_(equal), slots_(16, -1) {}

  // The index already in the table that is equal to i, or i itself after inserting it.
  int find_or_insert(int i) {
    if (2 * (count_ + 1) > slots_.size()) grow();
    for (size_t s = slot_of(i);; s = (s + 1) & (slots_.size() - 1)) {
      if (slots_[s] < 0) {
        slots_[s] = i;
        ++count_;
        return i;
      }
      if (equal_(slots_[s], i)) return slots_[s];
    }
  }

 private:
  size_t slot_of(int i) const { return size_t(hash_(i)) & (slots_.size() - 1); }

  void grow() {
    std::vector<int> old(slots_.size() * 2, -1);
    old.swap(slots_);
    for (const int i : old) {
      if (i < 0) continue;
      size_t s = slot_of(i);
      while (slots_[s] >= 0) s = (s + 1) & (slots_.size() - 1);
      slots_[s] = i;
    }
  }

  Hash hash_;
  Equal equal_;
  std::vector<int> slots_;  // an index, or -1 for an empty slot; the size is a power of two
  size_t count_ = 0;
};

}  // namespace qloss
