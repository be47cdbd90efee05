#include "staircase/sem/supernodal_triangle.hpp"

#include <algorithm>
#include <array>
#include <cstddef>

namespace staircase::sem {
namespace {

// Wider runs gain nothing more (one index per shared row is already amortized) and keep the
// per-row chains short.
constexpr int kMaxWidth = 64;

using Index = std::size_t;

// acc[r] -= sum over the shared columns a (in their order) of block(a, r) x[columns[a]], for a run
// of W rows: the W sums stay in registers along the chain (the generic loop keeps them in memory,
// one store-to-load round per column).
template <int W>
void subtract_shared(double* acc, const double* block, const int* columns, int count, const double* x) {
  std::array<double, W> sum;
  for (int r = 0; r < W; ++r) sum[static_cast<Index>(r)] = acc[r];
  for (int a = 0; a < count; ++a) {
    const double xj = x[columns[a]];
    const double* b = block + static_cast<std::ptrdiff_t>(a) * W;
    for (int r = 0; r < W; ++r) sum[static_cast<Index>(r)] -= b[r] * xj;
  }
  for (int r = 0; r < W; ++r) acc[r] = sum[static_cast<Index>(r)];
}

}  // namespace

void SupernodalTriangle::build(Kind kind, int n, const std::vector<int>& p_in, const std::vector<int>& i_in,
                               const std::vector<double>& x_in) {
  // A refactorization with the pivots kept has the factors' pattern: the runs hold, only the values
  // are put in their places again.
  if (kind == kind_ && n == pattern_n_ && p_in == pattern_p_ && i_in == pattern_i_) {
    refill(x_in);
    return;
  }
  kind_ = kind;
  entry_.clear();  // transpose_reach's scratch follows the runs
  const bool lower = kind == Kind::unit_lower;
  if (!lower) diagonal_.assign(static_cast<Index>(n), 0.0);
  // Where each entry of the input goes (refill), through the entries of the working triangle.
  place_.assign(i_in.size(), Place{Place::none, 0});
  // U is grouped by rows: U^T by column, a lower triangle like L (transposed here: column k of U^T
  // is row k of U, its entries in increasing column order).
  const std::vector<int>* p = &p_in;
  const std::vector<int>* i = &i_in;
  const std::vector<double>* x = &x_in;
  // Build-only scratch (a full build follows a fresh factorization: rare), not kept.
  std::vector<int> transposed_p, transposed_i;
  std::vector<double> transposed_x;
  if (!lower) {  // U^T without its diagonal, which is kept apart
    transposed_p.assign(static_cast<Index>(n) + 1, 0);
    for (int k = 0; k < n; ++k)
      for (int q = p_in[static_cast<Index>(k)]; q < p_in[static_cast<Index>(k) + 1]; ++q)
        if (const int r = i_in[static_cast<Index>(q)]; r != k) ++transposed_p[static_cast<Index>(r) + 1];
    for (int k = 0; k < n; ++k) transposed_p[static_cast<Index>(k) + 1] += transposed_p[static_cast<Index>(k)];
    transposed_i.resize(static_cast<Index>(transposed_p[static_cast<Index>(n)]));
    transposed_x.resize(transposed_i.size());
    std::vector<int> next(transposed_p.begin(), transposed_p.end() - 1);
    for (int k = 0; k < n; ++k)
      for (int q = p_in[static_cast<Index>(k)]; q < p_in[static_cast<Index>(k) + 1]; ++q) {
        const int r = i_in[static_cast<Index>(q)];
        if (r == k) {
          diagonal_[static_cast<Index>(k)] = x_in[static_cast<Index>(q)];
          place_[static_cast<Index>(q)] = Place{Place::diagonal, k};
          continue;
        }
        const int slot = next[static_cast<Index>(r)]++;
        place_[static_cast<Index>(q)] = Place{Place::none, slot};  // resolved below
        transposed_i[static_cast<Index>(slot)] = k;
        transposed_x[static_cast<Index>(slot)] = x_in[static_cast<Index>(q)];
      }
    p = &transposed_p;
    i = &transposed_i;
    x = &transposed_x;
  }
  std::vector<Place> working(i->size(), Place{Place::none, 0});  // by entry of the working triangle (L, or U^T)
  first_.clear();
  of_.assign(static_cast<Index>(n), 0);
  rows_p_.clear();
  rows_.clear();
  inside_p_.assign(static_cast<Index>(n) + 1, 0);
  inside_.clear();
  shared_p_.clear();
  shared_.clear();
  // L's columns hold their unit diagonal (klu_extract's L): skipped, so that every entry looked at
  // lies strictly below the diagonal.
  auto begin = [&](int k) { return (*p)[static_cast<Index>(k)]; };
  auto end = [&](int k) { return (*p)[static_cast<Index>(k) + 1]; };
  // mark[r] == a: row r is in column a.
  std::vector<int> mark(static_cast<Index>(n), -1), position(static_cast<Index>(n), -1);
  // Column b = a + 1 extends the run that ends with column a when rows(a) = {b} + rows(b).
  auto extends = [&](int a, int b) {
    if (end(a) - begin(a) != end(b) - begin(b) + 1) return false;
    for (int q = begin(a); q < end(a); ++q) mark[static_cast<Index>((*i)[static_cast<Index>(q)])] = a;
    if (mark[static_cast<Index>(b)] != a) return false;
    for (int q = begin(b); q < end(b); ++q)
      if (mark[static_cast<Index>((*i)[static_cast<Index>(q)])] != a) return false;
    return true;
  };
  int k0 = 0;
  while (k0 < n) {
    int k1 = k0 + 1;
    while (k1 < n && k1 - k0 < kMaxWidth && extends(k1 - 1, k1)) ++k1;
    const int s = static_cast<int>(first_.size());
    first_.push_back(k0);
    const int width = k1 - k0;
    // The shared rows (L) or columns (U): those of the run's last column, all beyond the run; for U
    // in decreasing order, the order of the backward pass.
    rows_p_.push_back(static_cast<int>(rows_.size()));
    shared_p_.push_back(static_cast<int>(shared_.size()));
    const Index shared_first = rows_.size();
    for (int q = begin(k1 - 1); q < end(k1 - 1); ++q)
      if (const int r = (*i)[static_cast<Index>(q)]; r >= k1) rows_.push_back(r);  // not L's diagonal
    // L: any order (the rows are independent); U: U^T's columns are in increasing order.
    if (!lower) std::reverse(rows_.begin() + static_cast<std::ptrdiff_t>(shared_first), rows_.end());
    const Index shared_count = rows_.size() - shared_first;
    for (Index a = 0; a < shared_count; ++a) position[static_cast<Index>(rows_[shared_first + a])] = static_cast<int>(a);
    shared_.resize(shared_.size() + shared_count * static_cast<Index>(width), 0.0);
    double* block = shared_.data() + shared_p_.back();
    for (int k = k0; k < k1; ++k) of_[static_cast<Index>(k)] = s;
    for (int k = k0; k < k1; ++k) {
      // Inside the run column k holds rows k+1 .. k1-1 (all present). L: kept by column k, the
      // update of those rows by x_k. U: entry U(k, r) is kept with column r, whose x_r updates row k.
      for (int q = begin(k); q < end(k); ++q) {
        const int r = (*i)[static_cast<Index>(q)];
        if (r < k1) continue;
        const Index a = static_cast<Index>(position[static_cast<Index>(r)]);
        // L: one row of width values per shared row, in increasing k (the order of its updates).
        // U: one row of width values per shared column (in the decreasing order of the pass), one
        // per row k of the run: the updates of the run's rows by that column's x.
        const Index at = a * static_cast<Index>(width) + static_cast<Index>(k - k0);
        block[at] = (*x)[static_cast<Index>(q)];
        working[static_cast<Index>(q)] = Place{Place::shared, static_cast<int>(static_cast<Index>(shared_p_.back()) + at)};
      }
    }
    for (int k = k0; k < k1; ++k) {
      // L: column k's inside entries L(r, k), r = k+1 .. k1-1; U: column k's, U(r, k), r = k0 .. k-1.
      inside_p_[static_cast<Index>(k)] = static_cast<int>(inside_.size());
      const int count = lower ? k1 - 1 - k : k - k0;
      inside_.resize(inside_.size() + static_cast<Index>(count), 0.0);
    }
    for (int k = k0; k < k1; ++k)
      for (int q = begin(k); q < end(k); ++q) {
        const int r = (*i)[static_cast<Index>(q)];
        if (r >= k1 || r == k) continue;  // shared, or L's unit diagonal
        const int at = lower ? inside_p_[static_cast<Index>(k)] + (r - k - 1)   // L(r, k)
                             : inside_p_[static_cast<Index>(r)] + (k - k0);      // U(k, r)
        inside_[static_cast<Index>(at)] = (*x)[static_cast<Index>(q)];
        working[static_cast<Index>(q)] = Place{Place::inside, at};
      }
    k0 = k1;
  }
  first_.push_back(n);
  rows_p_.push_back(static_cast<int>(rows_.size()));
  shared_p_.push_back(static_cast<int>(shared_.size()));
  inside_p_[static_cast<Index>(n)] = static_cast<int>(inside_.size());
  for (Index q = 0; q < place_.size(); ++q) {
    if (lower) place_[q] = working[q];
    else if (place_[q].where == Place::none) place_[q] = working[static_cast<Index>(place_[q].index)];
  }
  pattern_n_ = n;
  pattern_p_ = p_in;
  pattern_i_ = i_in;
}

void SupernodalTriangle::refill(const std::vector<double>& x) {
  for (Index q = 0; q < place_.size(); ++q) {
    const Place at = place_[q];
    switch (at.where) {
      case Place::shared: shared_[static_cast<Index>(at.index)] = x[q]; break;
      case Place::inside: inside_[static_cast<Index>(at.index)] = x[q]; break;
      case Place::diagonal: diagonal_[static_cast<Index>(at.index)] = x[q]; break;
      case Place::none: break;
    }
  }
}

void SupernodalTriangle::forward_supernode(double* w, int s, int from) const {
  const int k0 = first_[static_cast<Index>(s)], k1 = first_[static_cast<Index>(s) + 1];
  const int width = k1 - k0;
  for (int k = from; k < k1; ++k) {
    const double xk = w[k];
    const double* in = inside_.data() + inside_p_[static_cast<Index>(k)];
    for (int r = k + 1; r < k1; ++r) w[r] -= in[r - k - 1] * xk;
  }
  const int* rows = rows_.data() + rows_p_[static_cast<Index>(s)];
  const int count = rows_p_[static_cast<Index>(s) + 1] - rows_p_[static_cast<Index>(s)];
  const double* block = shared_.data() + shared_p_[static_cast<Index>(s)] + (from - k0);
  const double* x = w + from;
  const int used = k1 - from;
  for (int r = 0; r < count; ++r) {
    const double* b = block + static_cast<std::ptrdiff_t>(r) * width;
    double wi = w[rows[r]];
    for (int c = 0; c < used; ++c) wi -= b[c] * x[c];
    w[rows[r]] = wi;
  }
}

void SupernodalTriangle::forward(double* w) const {
  for (int s = 0; s < supernodes(); ++s) forward_supernode(w, s, first_[static_cast<Index>(s)]);
}

void SupernodalTriangle::forward_many(double* w, int m) const {
  const auto at = [m](int k) { return static_cast<std::ptrdiff_t>(k) * m; };
  for (int s = 0; s < supernodes(); ++s) {
    const int k0 = first_[static_cast<Index>(s)], k1 = first_[static_cast<Index>(s) + 1];
    const int width = k1 - k0;
    for (int k = k0; k < k1; ++k) {
      const double* xk = w + at(k);
      const double* in = inside_.data() + inside_p_[static_cast<Index>(k)];
      for (int r = k + 1; r < k1; ++r) {
        double* wr = w + at(r);
        const double l = in[r - k - 1];
        for (int j = 0; j < m; ++j) wr[j] -= l * xk[j];
      }
    }
    const int* rows = rows_.data() + rows_p_[static_cast<Index>(s)];
    const int count = rows_p_[static_cast<Index>(s) + 1] - rows_p_[static_cast<Index>(s)];
    const double* block = shared_.data() + shared_p_[static_cast<Index>(s)];
    for (int r = 0; r < count; ++r) {
      const double* b = block + static_cast<std::ptrdiff_t>(r) * width;
      double* wi = w + at(rows[r]);
      for (int c = 0; c < width; ++c) {
        const double bc = b[c];
        const double* xc = w + at(k0 + c);
        for (int j = 0; j < m; ++j) wi[j] -= bc * xc[j];
      }
    }
  }
}

void SupernodalTriangle::forward_on(double* w, const std::vector<int>& reach) const {
  Index a = 0;
  while (a < reach.size()) {
    const int k = reach[a];
    const int s = of_[static_cast<Index>(k)];
    forward_supernode(w, s, k);  // the reach holds k+1 .. k1-1 too: column k's rows inside the run
    const int end = first_[static_cast<Index>(s) + 1];
    while (a < reach.size() && reach[a] < end) ++a;
  }
}

void SupernodalTriangle::backward(double* w) const {
  // By rows of U, in supernodes of rows [k0, k1): x_k = (w_k - sum_j U(k, j) x_j) / U(k, k), the
  // sum over j > k in decreasing j (KLU's order): first the shared columns, for all rows of the run
  // at once (one index and one x_j per column), then those inside the run.
  std::array<double, kMaxWidth> acc;
  for (int s = supernodes() - 1; s >= 0; --s) {
    const int k0 = first_[static_cast<Index>(s)], k1 = first_[static_cast<Index>(s) + 1];
    const int width = k1 - k0;
    for (int r = 0; r < width; ++r) acc[static_cast<Index>(r)] = w[k0 + r];
    const int* columns = rows_.data() + rows_p_[static_cast<Index>(s)];
    const int count = rows_p_[static_cast<Index>(s) + 1] - rows_p_[static_cast<Index>(s)];
    const double* block = shared_.data() + shared_p_[static_cast<Index>(s)];
    switch (width) {  // the common widths with the sums in registers (the grains' 3 DOFs, pairs of grains)
      case 1: subtract_shared<1>(acc.data(), block, columns, count, w); break;
      case 2: subtract_shared<2>(acc.data(), block, columns, count, w); break;
      case 3: subtract_shared<3>(acc.data(), block, columns, count, w); break;
      case 6: subtract_shared<6>(acc.data(), block, columns, count, w); break;
      default:
        for (int a = 0; a < count; ++a) {
          const double xj = w[columns[a]];
          const double* b = block + static_cast<std::ptrdiff_t>(a) * width;
          for (int r = 0; r < width; ++r) acc[static_cast<Index>(r)] -= b[r] * xj;
        }
    }
    for (int k = k1 - 1; k >= k0; --k) {
      const double xk = acc[static_cast<Index>(k - k0)] / diagonal_[static_cast<Index>(k)];
      w[k] = xk;
      const double* in = inside_.data() + inside_p_[static_cast<Index>(k)];
      for (int r = 0; r < k - k0; ++r) acc[static_cast<Index>(r)] -= in[r] * xk;
    }
  }
}

void SupernodalTriangle::backward_many(double* w, int m) const {
  // backward's order of operations for every column: the shared columns first, then those inside.
  const auto at = [m](int k) { return static_cast<std::ptrdiff_t>(k) * m; };
  std::vector<double> acc(static_cast<Index>(kMaxWidth) * static_cast<Index>(m));
  for (int s = supernodes() - 1; s >= 0; --s) {
    const int k0 = first_[static_cast<Index>(s)], k1 = first_[static_cast<Index>(s) + 1];
    const int width = k1 - k0;
    std::copy(w + at(k0), w + at(k1), acc.begin());
    const int* columns = rows_.data() + rows_p_[static_cast<Index>(s)];
    const int count = rows_p_[static_cast<Index>(s) + 1] - rows_p_[static_cast<Index>(s)];
    const double* block = shared_.data() + shared_p_[static_cast<Index>(s)];
    for (int a = 0; a < count; ++a) {
      const double* xj = w + at(columns[a]);
      const double* b = block + static_cast<std::ptrdiff_t>(a) * width;
      for (int r = 0; r < width; ++r) {
        const double br = b[r];
        double* ar = acc.data() + at(r);
        for (int j = 0; j < m; ++j) ar[j] -= br * xj[j];
      }
    }
    for (int k = k1 - 1; k >= k0; --k) {
      const double d = diagonal_[static_cast<Index>(k)];
      double* wk = w + at(k);
      const double* ak = acc.data() + at(k - k0);
      for (int j = 0; j < m; ++j) wk[j] = ak[j] / d;
      const double* in = inside_.data() + inside_p_[static_cast<Index>(k)];
      for (int r = 0; r < k - k0; ++r) {
        const double ir = in[r];
        double* ar = acc.data() + at(r);
        for (int j = 0; j < m; ++j) ar[j] -= ir * wk[j];
      }
    }
  }
}

void SupernodalTriangle::transpose_reach(const int* rows, int count, std::vector<int>& reach) const {
  // Row k of U holds the columns k+1 .. k1-1 of its run and the run's shared columns S: entering a
  // run at k reaches k .. k1-1 and, through S, each shared column c (entering c's run at c).
  const int runs = supernodes();
  if (static_cast<int>(entry_.size()) != runs) {
    entry_.assign(static_cast<Index>(runs), -1);
    for (int s = 0; s < runs; ++s) entry_[static_cast<Index>(s)] = first_[static_cast<Index>(s) + 1];
  }
  visited_.clear();
  stack_.clear();
  auto enter = [&](int k) {
    const int s = of_[static_cast<Index>(k)];
    const int end = first_[static_cast<Index>(s) + 1];
    int& entry = entry_[static_cast<Index>(s)];
    if (entry == end) {  // first visit: its shared columns lead on
      visited_.push_back(s);
      stack_.push_back(s);
    }
    entry = std::min(entry, k);
  };
  for (int a = 0; a < count; ++a) enter(rows[a]);
  while (!stack_.empty()) {
    const int s = stack_.back();
    stack_.pop_back();
    for (int q = rows_p_[static_cast<Index>(s)]; q < rows_p_[static_cast<Index>(s) + 1]; ++q) enter(rows_[static_cast<Index>(q)]);
  }
  std::sort(visited_.begin(), visited_.end());
  reach.clear();
  for (int s : visited_) {
    const int end = first_[static_cast<Index>(s) + 1];
    for (int k = entry_[static_cast<Index>(s)]; k < end; ++k) reach.push_back(k);
    entry_[static_cast<Index>(s)] = end;
  }
}

void SupernodalTriangle::transpose_forward_on(double* g, const std::vector<int>& reach) const {
  // U^T g = b by rows of U in increasing order: g_k = (b_k - sum_(j < k) U(j, k) g_j) / U(k, k),
  // then row k's entries U(k, c) update the later rows c. Within a run the rows before the entry
  // point are zero (not in the reach).
  Index a = 0;
  while (a < reach.size()) {
    const int from = reach[a];
    const int s = of_[static_cast<Index>(from)];
    const int k0 = first_[static_cast<Index>(s)], k1 = first_[static_cast<Index>(s) + 1];
    const int width = k1 - k0;
    for (int k = from; k < k1; ++k) {
      const double* in = inside_.data() + inside_p_[static_cast<Index>(k)];  // U(k0 .. k-1, k)
      double gk = g[k];
      for (int r = from - k0; r < k - k0; ++r) gk -= in[r] * g[k0 + r];
      g[k] = gk / diagonal_[static_cast<Index>(k)];
    }
    const int* columns = rows_.data() + rows_p_[static_cast<Index>(s)];
    const int count = rows_p_[static_cast<Index>(s) + 1] - rows_p_[static_cast<Index>(s)];
    const double* block = shared_.data() + shared_p_[static_cast<Index>(s)];
    for (int c = 0; c < count; ++c) {
      const double* b = block + static_cast<std::ptrdiff_t>(c) * width;
      double gc = g[columns[c]];
      for (int r = from - k0; r < width; ++r) gc -= b[r] * g[k0 + r];
      g[columns[c]] = gc;
    }
    while (a < reach.size() && reach[a] < k1) ++a;
  }
}

}  // namespace staircase::sem
