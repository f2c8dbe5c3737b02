#pragma once

/// @file
/// Bookkeeping shared by BranchAndBound and FaceBranchAndBound: the chain of
/// decisions that defines a node, the set of open nodes (a stack, then a heap
/// ordered by bound) and the pool of parent working sets used as warm starts.
/// Not part of the API.

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Core>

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
/// entries only (a working set has at most n of its m + n constraints active),
/// so the pool costs O(slots · n), not O(slots · (m + n)); Get() spreads a slot
/// back into a dense WorkingSet, O(m + n).
class WorkingSetPool {
 public:
  void Reserve(int slots, int rows, int variables) {
    slots_.resize(static_cast<size_t>(slots));
    for (Slot& slot : slots_) slot.active.reserve(static_cast<size_t>(variables));
    dense_.rows.reserve(static_cast<size_t>(rows));
    dense_.bounds.reserve(static_cast<size_t>(variables));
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
    if (free_.empty()) {
      slots_.emplace_back();
      free_.push_back(static_cast<int>(slots_.size()) - 1);
    }
    const int index = free_.back();
    free_.pop_back();
    Slot& slot = slots_[static_cast<size_t>(index)];
    slot.num_rows = static_cast<int>(set.rows.size());
    slot.num_bounds = static_cast<int>(set.bounds.size());
    slot.active.clear();
    for (int i = 0; i < slot.num_rows; ++i) {
      if (set.rows[static_cast<size_t>(i)] != ActiveSide::kInactive) {
        slot.active.emplace_back(i, set.rows[static_cast<size_t>(i)]);
      }
    }
    for (int j = 0; j < slot.num_bounds; ++j) {
      if (set.bounds[static_cast<size_t>(j)] != ActiveSide::kInactive) {
        slot.active.emplace_back(slot.num_rows + j, set.bounds[static_cast<size_t>(j)]);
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
    for (const auto& [id, side] : slot.active) {
      if (id < slot.num_rows) {
        dense_.rows[static_cast<size_t>(id)] = side;
      } else {
        dense_.bounds[static_cast<size_t>(id - slot.num_rows)] = side;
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
  struct Slot {
    std::vector<std::pair<int, ActiveSide>> active;  // (id: row, or m + bound), side
    int num_rows = 0;
    int num_bounds = 0;
    int references = 0;
  };
  static std::size_t SlotBytes(const Slot& slot) {
    return sizeof(Slot) + slot.active.size() * sizeof(slot.active[0]);
  }

  std::vector<Slot> slots_;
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
