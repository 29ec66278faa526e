#include "engine/belief/murty.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace unisat {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kViaDummy = -1;  // predecessor marker: column reached through a dummy row

// Partition structure: with rows processed in index order, the rows a subproblem leaves free
// are always a suffix {first, ..., rows-1}; rows < first are forced to the columns of the
// subproblem's ancestors. A subproblem is therefore identified by (parent node, first row,
// forbidden-pair chain), and its solution can be recomputed bit-identically from its parent.

// A queued subproblem. Only its cost is kept; the solution itself is recomputed from the parent
// when (if) it is popped, so storage is O(1) per queued entry and O(rows + cols) per popped node.
struct QueueEntry {
  double key;          // priority: cost, clamped to be >= the parent's key
  double cost;         // sum of the original costs of the subproblem's optimal solution
  std::uint64_t seq;   // creation number: deterministic tie-break
  int parent;          // slot of the parent node, -1 for the root
  int row;             // first free row (the row whose parent column is forbidden)
  int forbidden_head;  // head of this subproblem's forbidden-pair chain, -1 if none
};

// std heap functions build a max-heap; this ordering puts the smallest (key, seq) on top.
struct PopsLater {
  bool operator()(const QueueEntry& a, const QueueEntry& b) const {
    if (a.key != b.key) return a.key > b.key;
    return a.seq > b.seq;
  }
};

// Forbidden (row, col) pairs form parent-linked chains shared between subproblems.
struct ForbiddenPair {
  int row;
  int col;
  int parent;
};

class MurtySolver {
 public:
  explicit MurtySolver(const Eigen::MatrixXd& cost)
      : cost_(cost), n_(static_cast<int>(cost.rows())), m_(static_cast<int>(cost.cols())) {
    double max_abs = 0.0;
    work_.resize(static_cast<std::size_t>(n_) * m_);
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < m_; ++j) {
        const double x = cost(i, j);
        assert(!std::isnan(x) && x != -kInf && "cost entries must be finite or +inf");
        work_[static_cast<std::size_t>(i) * m_ + j] = x;
        if (x != kInf) max_abs = std::max(max_abs, std::abs(x));
      }
    }
    // Slack for the early-abort test below: far above the rounding error of the duals.
    abort_slack_ = 1e-9 * (1.0 + max_abs * n_);
    const std::size_t ms = static_cast<std::size_t>(m_);
    row4col_.resize(ms);
    dist_.resize(ms);
    pred_.resize(ms);
    rem_.resize(ms);
    scratch_cols_.resize(static_cast<std::size_t>(n_));
    scratch_u_.resize(static_cast<std::size_t>(n_));
    scratch_v_.resize(ms);
  }

  std::vector<Assignment> run(int k) {
    std::vector<Assignment> out;
    assert(n_ > 0 && n_ <= m_ && k > 0);

    const int root = alloc_slot();
    if (!detail::solve_dense_with_duals(work_.data(), n_, m_, cols_of(root), u_of(root),
                                        v_of(root))) {
      return out;
    }
    const double root_cost = solution_cost(cols_of(root));
    // Reservations are capped: k may be huge ("all of them").
    const std::size_t k_cap = std::min<std::size_t>(static_cast<std::size_t>(k), 4096);
    const std::size_t queued_cap =
        std::min<std::size_t>(k_cap * static_cast<std::size_t>(n_), 4096);
    out.reserve(k_cap);
    bound_.reserve(k_cap);
    heap_.reserve(queued_cap);
    forbidden_.reserve(queued_cap);
    heap_.push_back(QueueEntry{root_cost, root_cost, next_seq_++, -1, 0, -1});
    need_ = k;
    note_queued(root_cost);

    while (!heap_.empty() && static_cast<int>(out.size()) < k) {
      std::pop_heap(heap_.begin(), heap_.end(), PopsLater{});
      const QueueEntry e = heap_.back();
      heap_.pop_back();
      note_popped();

      apply_forbidden(e.forbidden_head);
      int node = root;
      if (e.parent >= 0) {
        // Recompute the solution exactly as it was computed when the entry was queued.
        node = alloc_slot();
        [[maybe_unused]] const bool ok = solve_child(e.parent, e.row, node, kInf);
        assert(ok && solution_cost(cols_of(node)) == e.cost);
        release_slot(e.parent);
      }
      const int* cols = cols_of(node);
      out.push_back(Assignment{std::vector<int>(cols, cols + n_), solution_cost(cols)});
      if (static_cast<int>(out.size()) < k) expand(node, e);
      restore_forbidden(e.forbidden_head);
      release_slot(node);
    }

    // Keys are non-decreasing by construction; the reported sums can only disagree with that
    // by rounding on (mathematical) ties. A stable sort makes the output exactly ordered.
    std::stable_sort(out.begin(), out.end(),
                     [](const Assignment& a, const Assignment& b) { return a.cost < b.cost; });
    return out;
  }

 private:
  int* cols_of(int slot) { return slot_cols_.data() + static_cast<std::ptrdiff_t>(slot) * n_; }
  double* u_of(int slot) { return slot_u_.data() + static_cast<std::ptrdiff_t>(slot) * n_; }
  double* v_of(int slot) { return slot_v_.data() + static_cast<std::ptrdiff_t>(slot) * m_; }

  // Slots hold the solution and duals of popped nodes; a slot lives while it is being expanded
  // or has queued children (reference count).
  int alloc_slot() {
    int s;
    if (!free_slots_.empty()) {
      s = free_slots_.back();
      free_slots_.pop_back();
    } else {
      s = num_slots_++;
      const std::size_t ns = static_cast<std::size_t>(num_slots_);
      slot_cols_.resize(ns * n_);
      slot_u_.resize(ns * n_);
      slot_v_.resize(ns * m_);
      slot_refs_.resize(ns);
    }
    slot_refs_[s] = 1;
    return s;
  }
  void release_slot(int s) {
    assert(slot_refs_[s] > 0);
    if (--slot_refs_[s] == 0) free_slots_.push_back(s);
  }

  void apply_forbidden(int head) {
    for (int c = head; c >= 0; c = forbidden_[c].parent) {
      work_[static_cast<std::size_t>(forbidden_[c].row) * m_ + forbidden_[c].col] = kInf;
    }
  }
  void restore_forbidden(int head) {
    for (int c = head; c >= 0; c = forbidden_[c].parent) {
      work_[static_cast<std::size_t>(forbidden_[c].row) * m_ + forbidden_[c].col] =
          cost_(forbidden_[c].row, forbidden_[c].col);
    }
  }

  double solution_cost(const int* cols) const {
    double total = 0.0;
    for (int i = 0; i < n_; ++i) total += cost_(i, cols[i]);
    assert(std::isfinite(total));
    return total;
  }

  // Optimal solution of the child of `parent` that forces rows < r and forbids r its parent
  // column, written to dst_cols/u/v. work_ must hold the parent's forbidden pairs.
  bool solve_child(int parent, int r, int* dst_cols, double* dst_u, double* dst_v,
                   double max_increase) {
    const int* pcols = cols_of(parent);
    std::copy(pcols, pcols + n_, dst_cols);
    std::copy(u_of(parent), u_of(parent) + n_, dst_u);
    std::copy(v_of(parent), v_of(parent) + m_, dst_v);
    const std::size_t rs = static_cast<std::size_t>(r) * m_ + pcols[r];
    const double saved = work_[rs];
    work_[rs] = kInf;
    const bool ok = reoptimise(dst_cols, dst_u, dst_v, r, max_increase);
    work_[rs] = saved;
    return ok;
  }
  bool solve_child(int parent, int r, int dst_slot, double max_increase) {
    return solve_child(parent, r, cols_of(dst_slot), u_of(dst_slot), v_of(dst_slot), max_increase);
  }

  // Pruning bound. need_ = number of results still to be produced; bound_ is a max-heap that
  // holds the keys of the need_ smallest queued entries (plus, at its bottom, stale keys of
  // popped entries: popped keys never exceed queued ones, so they never reach the top).
  // Once need_ entries are queued, an entry with key >= threshold() can never be popped
  // before them (it also has a larger seq), so it is not queued at all. This changes nothing
  // in the output, it only saves work.
  double threshold() const {
    assert(need_ > 0);  // only consulted while results are still wanted
    return live_ >= need_ ? bound_.front() : kInf;
  }
  void note_queued(double key) {
    if (live_ < need_) {
      bound_.push_back(key);
      std::push_heap(bound_.begin(), bound_.end());
      ++live_;
    } else {
      assert(key < bound_.front());
      std::pop_heap(bound_.begin(), bound_.end());
      bound_.back() = key;
      std::push_heap(bound_.begin(), bound_.end());
    }
  }
  void note_popped() {
    // The popped entry was the smallest queued one, hence in the tracked set; it turns stale.
    assert(live_ > 0 && need_ > 0);
    --live_;
    --need_;
  }

  // Murty partition of the popped node: for each free row r (in index order), the child
  // forces the earlier rows to their current columns and forbids (r, col[r]). Children are
  // solved now for their cost and recomputed from this node if popped.
  void expand(int node, const QueueEntry& e) {
    const double node_cost = solution_cost(cols_of(node));
    for (int r = e.row; r < n_; ++r) {
      const double limit = threshold();
      // A child costs node_cost + (its shortest path length): stop its search once that
      // exceeds the limit by more than any rounding error.
      const double max_increase = limit == kInf ? kInf : limit - node_cost + abort_slack_;
      if (!solve_child(node, r, scratch_cols_.data(), scratch_u_.data(), scratch_v_.data(),
                       max_increase)) {
        continue;  // infeasible, or certainly too expensive
      }
      const double cost = solution_cost(scratch_cols_.data());
      const double key = std::max(cost, e.key);
      if (key >= limit) continue;  // exact test: would never be popped
      forbidden_.push_back(ForbiddenPair{r, cols_of(node)[r], e.forbidden_head});
      heap_.push_back(
          QueueEntry{key, cost, next_seq_++, node, r, static_cast<int>(forbidden_.size()) - 1});
      std::push_heap(heap_.begin(), heap_.end(), PopsLater{});
      note_queued(key);
      ++slot_refs_[node];
    }
  }

  // Re-solves a subproblem from its parent's optimal state by one shortest augmenting path.
  //
  // On entry col4row/u/v hold the parent's optimal solution and duals, row r has just been
  // forbidden its column s = col4row[r] (work_ holds +inf there), and rows < r are forced:
  // they are removed together with their columns. The rectangular problem is viewed as square,
  // padded with (cols - rows) zero-cost dummy rows that own the columns no real row uses.
  // Dual feasibility of the dummies forces all dummy-owned columns to share one dual value V
  // with v[j] <= V everywhere, so the dummies need no storage: from a dummy-owned column the
  // reduced cost to column j is V - v[j]. With row r unassigned, s is the only free column of
  // the padded problem, so the augmenting path from r must end at s; the parent's duals stay
  // feasible (costs only went up, columns only went away), which makes one Dijkstra search
  // sufficient for optimality.
  // Not inlined so that the recomputation of a popped child runs the very same machine code
  // (same rounding) as its first computation.
  // Returns false if the subproblem is infeasible or its cost exceeds the parent's by more
  // than max_increase (the search is abandoned as soon as that is certain).
  [[gnu::noinline]] bool reoptimise(int* col4row, double* u, double* v, int r,
                                    double max_increase) {
    const int s = col4row[r];
    int* const row4col = row4col_.data();
    double* const dist = dist_.data();
    int* const pred = pred_.data();
    int* const rem = rem_.data();  // [0, num_rem) unscanned, [num_rem, num_cols) scanned

    std::fill(row4col, row4col + m_, -1);
    for (int i = 0; i < n_; ++i) {
      if (i != r) row4col[col4row[i]] = i;
    }
    int num_cols = 0;
    bool have_dummy = false;
    double big_v = 0.0;  // V, the common dual of dummy-owned columns
    for (int j = 0; j < m_; ++j) {
      const int owner = row4col[j];
      if (owner >= 0 && owner < r) continue;  // column removed with its forced row
      rem[num_cols++] = j;
      dist[j] = kInf;
      if (owner < 0 && j != s && !have_dummy) {
        have_dummy = true;
        big_v = v[j];
      }
    }
    assert(have_dummy == (m_ > n_));
    int num_rem = num_cols;

    double lowest = kInf;
    // Relaxes all unscanned columns from real row i at distance `base`; returns the position
    // in rem of the closest unscanned column (ties: prefer the sink) and sets `lowest`.
    auto relax_row = [&](int i, double base) {
      const double* ci = work_.data() + static_cast<std::ptrdiff_t>(i) * m_;
      const double ui = u[i];
      lowest = kInf;
      int best = -1;
      for (int it = 0; it < num_rem; ++it) {
        const int j = rem[it];
        const double red = base + ci[j] - ui - v[j];
        if (red < dist[j]) {
          dist[j] = red;
          pred[j] = i;
        }
        if (dist[j] < lowest || (dist[j] == lowest && j == s)) {
          lowest = dist[j];
          best = it;
        }
      }
      return best;
    };
    // Same, from the (interchangeable) dummy rows.
    auto relax_dummy = [&](double base) {
      lowest = kInf;
      int best = -1;
      for (int it = 0; it < num_rem; ++it) {
        const int j = rem[it];
        const double red = base + (big_v - v[j]);
        if (red < dist[j]) {
          dist[j] = red;
          pred[j] = kViaDummy;
        }
        if (dist[j] < lowest || (dist[j] == lowest && j == s)) {
          lowest = dist[j];
          best = it;
        }
      }
      return best;
    };

    int dummy_head = -1;  // first dummy-owned column reached; every dummy path leaves from it
    double dummy_dist = 0.0;
    double min_val = 0.0;
    int best = relax_row(r, 0.0);
    while (true) {
      if (!(lowest < kInf)) return false;  // s unreachable: subproblem infeasible
      min_val = lowest;
      if (min_val > max_increase) return false;  // lower bound on the increase already too big
      const int j = rem[best];
      --num_rem;
      rem[best] = rem[num_rem];
      rem[num_rem] = j;
      if (j == s) break;
      const int owner = row4col[j];
      if (owner >= 0) {
        best = relax_row(owner, min_val);
        continue;
      }
      // First dummy-owned column: all dummy-owned columns are at this same distance (zero
      // reduced cost between them), so scan them as one block, then relax from the dummies.
      dummy_head = j;
      dummy_dist = min_val;
      for (int it = num_rem - 1; it >= 0; --it) {
        const int jj = rem[it];
        if (row4col[jj] < 0 && jj != s) {
          dist[jj] = min_val;
          --num_rem;
          rem[it] = rem[num_rem];
          rem[num_rem] = jj;
        }
      }
      best = relax_dummy(min_val);
    }

    // Dual update over the scanned columns (and the rows owning them).
    u[r] += min_val;
    const double new_big_v = dummy_head >= 0 ? big_v - (min_val - dummy_dist) : big_v;
    for (int it = num_rem; it < num_cols; ++it) {
      const int j = rem[it];
      if (j == s) continue;
      const int owner = row4col[j];
      if (owner >= 0) {
        const double delta = min_val - dist[j];
        u[owner] += delta;
        v[j] -= delta;
      } else {
        v[j] = new_big_v;
      }
    }

    // Augment from s back to r. A dummy hop hands column j to a dummy (j leaves the real
    // solution) and continues from dummy_head, which a real row takes over.
    int j = s;
    while (true) {
      const int p = pred[j];
      if (p == kViaDummy) {
        assert(dummy_head >= 0 && j != dummy_head);
        row4col[j] = -1;
        v[j] = new_big_v;  // exact: keep all dummy-owned duals identical
        j = dummy_head;
        continue;
      }
      assert(p >= 0 && p < n_);
      const int prev = col4row[p];
      row4col[j] = p;
      col4row[p] = j;
      if (p == r) break;
      j = prev;
    }
    return true;
  }

  const Eigen::MatrixXd& cost_;
  const int n_;
  const int m_;
  std::vector<double> work_;  // row-major costs with the current forbidden pairs set to +inf

  // Slot pools (solution and duals of popped nodes still referenced).
  std::vector<int> slot_cols_;
  std::vector<double> slot_u_;
  std::vector<double> slot_v_;
  std::vector<int> slot_refs_;
  std::vector<int> free_slots_;
  int num_slots_ = 0;

  std::vector<QueueEntry> heap_;
  std::vector<double> bound_;  // see threshold()
  int need_ = 0;
  int live_ = 0;
  double abort_slack_ = 0.0;
  std::vector<ForbiddenPair> forbidden_;
  std::uint64_t next_seq_ = 0;

  // Scratch for reoptimise / expand.
  std::vector<int> row4col_;
  std::vector<double> dist_;
  std::vector<int> pred_;
  std::vector<int> rem_;
  std::vector<int> scratch_cols_;
  std::vector<double> scratch_u_;
  std::vector<double> scratch_v_;
};

}  // namespace

std::vector<Assignment> murty_k_best(const Eigen::MatrixXd& cost, int k) {
  if (k <= 0) return {};
  const auto rows = cost.rows();
  if (rows == 0) return {Assignment{}};
  if (rows > cost.cols()) return {};
  MurtySolver solver(cost);
  return solver.run(k);
}

}  // namespace unisat
