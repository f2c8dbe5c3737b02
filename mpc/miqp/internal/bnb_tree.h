#pragma once

/// @file
/// Bookkeeping shared by BranchAndBound and FaceBranchAndBound: the chain of
/// decisions that defines a node, the set of open nodes (a stack, then a heap
/// ordered by bound) and the pool of parent working sets used as warm starts.
/// Not part of the API.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/contract.h"
#include "hmpc/mpc/miqp/bnb_types.h"
#include "hmpc/mpc/qp/dense_qp_solver.h"

namespace hmpc::mpc::internal {

/// One decision on the path from the root: `item` (a binary's position, or a
/// disjunction group) takes `choice` (0/1, or a face). `parent` is the
/// previous decision of the path, -1 at the root.
struct Decision {
  int parent = -1;
  int item = -1;
  int choice = -1;
};

/// A node created but not yet relaxed.
struct OpenNode {
  int decision = -1;          ///< Last decision of its path (-1: the root).
  int depth = 0;              ///< Number of decisions on its path.
  int warm_slot = -1;         ///< Parent's working set in the WorkingSetPool; -1 = cold start.
  double bound = -kInfinity;  ///< Parent's relaxation cost: a lower bound for this node.
  long long order = 0;        ///< Creation counter: ties broken deterministically.
};

/// The open nodes: a LIFO stack (depth-first) until SwitchToBestBound(), a
/// binary heap on (bound, deepest, newest) after. Deterministic.
class OpenNodeSet {
 public:
  void Reserve(int capacity) { nodes_.reserve(static_cast<size_t>(capacity)); }
  void Clear() {
    nodes_.clear();
    best_bound_ = false;
  }
  [[nodiscard]] bool empty() const { return nodes_.empty(); }
  [[nodiscard]] int size() const { return static_cast<int>(nodes_.size()); }
  /// The bytes of the open nodes.
  [[nodiscard]] std::size_t bytes() const { return nodes_.size() * sizeof(OpenNode); }
  [[nodiscard]] const std::vector<OpenNode>& nodes() const { return nodes_; }
  /// True after SwitchToBestBound(): Pop() gives the node with the smallest bound.
  [[nodiscard]] bool best_bound() const { return best_bound_; }

  void Push(const OpenNode& node) {
    nodes_.push_back(node);
    if (best_bound_) std::push_heap(nodes_.begin(), nodes_.end(), Worse);
  }
  OpenNode Pop() {
    if (best_bound_) std::pop_heap(nodes_.begin(), nodes_.end(), Worse);
    const OpenNode node = nodes_.back();
    nodes_.pop_back();
    return node;
  }
  void SwitchToBestBound() {
    if (best_bound_) return;
    best_bound_ = true;
    std::make_heap(nodes_.begin(), nodes_.end(), Worse);
  }
  /// The smallest bound among the open nodes; +∞ if none.
  [[nodiscard]] double MinBound() const {
    double bound = kInfinity;
    for (const OpenNode& node : nodes_) bound = std::min(bound, node.bound);
    return bound;
  }

 private:
  // Heap order: "a comes out after b".
  static bool Worse(const OpenNode& a, const OpenNode& b) {
    if (a.bound != b.bound) return a.bound > b.bound;
    if (a.depth != b.depth) return a.depth < b.depth;
    return a.order < b.order;
  }

  std::vector<OpenNode> nodes_;
  bool best_bound_ = false;
};

/// Working sets of relaxed parents, each shared by its open children
/// (reference counted). Slots are recycled, so the pool only grows to the
/// largest number of parents with open children. A slot keeps the active
/// entries only (a working set has at most n of its m + n constraints active:
/// their normals are independent), so the pool costs O(slots · n), not
/// O(slots · (m + n)); Get() spreads a slot back into a dense WorkingSet,
/// O(m + n). The slots' entries share one block of n per slot, allocated
/// uninitialized: Reserve() costs one allocation, and memory is touched only by
/// the slots a search uses.
class WorkingSetPool {
 public:
  void Reserve(int slots, int rows, int variables) {
    stride_ = std::max(variables, 1);
    slots_.resize(static_cast<size_t>(slots));
    entries_.reset(new Entry[static_cast<size_t>(slots) * static_cast<size_t>(stride_)]);
    dense_.rows.reserve(static_cast<size_t>(rows));
    dense_.bounds.reserve(static_cast<size_t>(variables));
    free_.reserve(static_cast<size_t>(slots));
    Clear();
  }
  void Clear() {
    free_.clear();
    for (int i = static_cast<int>(slots_.size()) - 1; i >= 0; --i) free_.push_back(i);
    for (Slot& slot : slots_) slot.references = 0;
    bytes_in_use_ = 0;
  }
  /// Stores the active entries of `set` for `references` children; returns its slot.
  int Store(const WorkingSet& set, int references) {
    if (free_.empty()) Grow();
    const int index = free_.back();
    free_.pop_back();
    Slot& slot = slots_[static_cast<size_t>(index)];
    slot.num_rows = static_cast<int>(set.rows.size());
    slot.num_bounds = static_cast<int>(set.bounds.size());
    slot.size = 0;
    Entry* const entries = SlotEntries(index);
    const auto add = [&](int id, ActiveSide side) {
      HMPC_DEMAND(slot.size < stride_);  // at most n active (the file comment)
      entries[slot.size++] = Entry{id, side};
    };
    for (int i = 0; i < slot.num_rows; ++i) {
      if (set.rows[static_cast<size_t>(i)] != ActiveSide::kInactive) {
        add(i, set.rows[static_cast<size_t>(i)]);
      }
    }
    for (int j = 0; j < slot.num_bounds; ++j) {
      if (set.bounds[static_cast<size_t>(j)] != ActiveSide::kInactive) {
        add(slot.num_rows + j, set.bounds[static_cast<size_t>(j)]);
      }
    }
    slot.references = references;
    bytes_in_use_ += SlotBytes(slot);
    return index;
  }
  /// The bytes of the working sets in use (the active entries of every slot
  /// that an open node still refers to).
  [[nodiscard]] std::size_t bytes() const { return bytes_in_use_; }
  /// The stored working set, dense; valid until the next Get().
  [[nodiscard]] const WorkingSet& Get(int slot_index) {
    const Slot& slot = slots_[static_cast<size_t>(slot_index)];
    dense_.rows.assign(static_cast<size_t>(slot.num_rows), ActiveSide::kInactive);
    dense_.bounds.assign(static_cast<size_t>(slot.num_bounds), ActiveSide::kInactive);
    const Entry* const entries = SlotEntries(slot_index);
    for (int e = 0; e < slot.size; ++e) {
      const Entry& entry = entries[e];
      if (entry.id < slot.num_rows) {
        dense_.rows[static_cast<size_t>(entry.id)] = entry.side;
      } else {
        dense_.bounds[static_cast<size_t>(entry.id - slot.num_rows)] = entry.side;
      }
    }
    return dense_;
  }
  /// One child is done with `slot` (-1 is ignored).
  void Release(int slot) {
    if (slot < 0) return;
    Slot& entry = slots_[static_cast<size_t>(slot)];
    if (--entry.references == 0) {
      free_.push_back(slot);
      bytes_in_use_ -= SlotBytes(entry);
    }
  }

 private:
  struct Entry {  // trivial: the block is left uninitialized
    int id;       // row, or m + bound
    ActiveSide side;
  };
  struct Slot {
    int size = 0;  // entries in use, at SlotEntries(index)
    int num_rows = 0;
    int num_bounds = 0;
    int references = 0;
  };
  static std::size_t SlotBytes(const Slot& slot) {
    return sizeof(Slot) + static_cast<std::size_t>(slot.size) * sizeof(Entry);
  }
  [[nodiscard]] Entry* SlotEntries(int index) {
    return entries_.get() + static_cast<size_t>(index) * static_cast<size_t>(stride_);
  }
  // More parents with open children than reserved: twice the slots (the
  // stored entries move with them).
  void Grow() {
    const size_t old_slots = slots_.size();
    const size_t new_slots = std::max<size_t>(2 * old_slots, 1);
    std::unique_ptr<Entry[]> entries(new Entry[new_slots * static_cast<size_t>(stride_)]);
    for (size_t i = 0; i < old_slots; ++i) {
      std::copy_n(SlotEntries(static_cast<int>(i)), slots_[i].size,
                  entries.get() + i * static_cast<size_t>(stride_));
    }
    entries_ = std::move(entries);
    slots_.resize(new_slots);
    for (size_t i = new_slots; i-- > old_slots;) free_.push_back(static_cast<int>(i));
  }

  std::vector<Slot> slots_;
  std::unique_ptr<Entry[]> entries_;  // slots_.size() × stride_
  int stride_ = 1;                    // n: the most active entries of a working set
  std::vector<int> free_;
  WorkingSet dense_;
  std::size_t bytes_in_use_ = 0;  // Σ SlotBytes() of the slots in use
};

/// True iff |H_ij − H_ji| ≤ 1e-9 · max(1, max |H_ij|) everywhere. No allocation.
inline bool IsSymmetric(const Eigen::MatrixXd& H) {
  double scale = 1.0;
  double asymmetry = 0.0;
  for (Eigen::Index j = 0; j < H.cols(); ++j) {
    for (Eigen::Index i = 0; i < H.rows(); ++i) {
      scale = std::max(scale, std::abs(H(i, j)));
      asymmetry = std::max(asymmetry, std::abs(H(i, j) - H(j, i)));
    }
  }
  return asymmetry <= 1e-9 * scale;
}

}  // namespace hmpc::mpc::internal
