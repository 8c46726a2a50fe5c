#include "reldyn/qp/dense_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "reldyn/core/error.hpp"

namespace reldyn::qp {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();
// Marks an equality or a slack's bound in the active set: neither is reported as active.
constexpr int kNotReported = -1;
// A normal whose component off the active normals' span is below this fraction of its norm (in
// the metric of H⁻¹) counts as dependent on them.
constexpr double kDependence = 1e-9;
// The reuse of the last active set: its drops and adds before it leaves the problem to the full solve.
constexpr int kReuseSteps = 4;

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Eigen::VectorXi;

// The dual LWR's 7 + 7 joints: the loops over its 14 variables (J's columns) and over a row's
// 7 or 14 nonzeros take compile-time trip counts, which the compiler unrolls and vectorises
// without loop counters or remainders; other sizes take the same loops with run-time counts
// (N = 0). The same operations in the same order either way: the same results.
constexpr int kArm = 7, kArms = 14;

// Σ a[i] b[i] in two interleaved sums: the compiler keeps a floating-point sum in order, so a
// single one is a chain of dependent adds it cannot vectorise; two make a vector lane each.
template <int N>
inline double dot_n(const double* a, const double* b, int len) {
  const int l = N > 0 ? N : len;
  double even = 0.0, odd = 0.0;
  int i = 0;
  for (; i + 1 < l; i += 2) {
    even += a[i] * b[i];
    odd += a[i + 1] * b[i + 1];
  }
  if (i < l) even += a[i] * b[i];
  return even + odd;
}

inline double dot(const double* a, const double* b, int len) {
  if (len == kArms) return dot_n<kArms>(a, b, len);
  if (len == kArm) return dot_n<kArm>(a, b, len);
  return dot_n<0>(a, b, len);
}

// y += a x over len entries.
template <int N>
inline void axpy_n(double a, const double* __restrict x, double* __restrict y, int len) {
  const int l = N > 0 ? N : len;
  for (int i = 0; i < l; ++i) y[i] += x[i] * a;
}

inline void axpy(double a, const double* x, double* y, int len) {
  if (len == kArms)
    axpy_n<kArms>(a, x, y, len);
  else
    axpy_n<0>(a, x, y, len);
}

// The Givens rotation (cc, ss) of two columns a, b in Goldfarb and Idnani's form (xny = ss / (1 + cc)).
template <int N>
inline void rotate_n(double* __restrict a, double* __restrict b, double cc, double ss, double xny, int len) {
  const int l = N > 0 ? N : len;
  for (int k = 0; k < l; ++k) {
    const double t1 = a[k], t2 = b[k];
    a[k] = t1 * cc + t2 * ss;
    b[k] = xny * (t1 + a[k]) - t2;
  }
}

inline void rotate(double* a, double* b, double cc, double ss, double xny, int len) {
  if (len == kArms)
    rotate_n<kArms>(a, b, cc, ss, xny, len);
  else
    rotate_n<0>(a, b, cc, ss, xny, len);
}

// Whether every entry is finite: x · 0 is 0 for finite x, NaN otherwise; four sums the compiler
// keeps in vector lanes (Eigen's allFinite() tests an entry at a time).
inline bool all_finite(const MatrixXd& m) {
  const double* p = m.data();
  const Eigen::Index size = m.size();
  double a = 0.0, b = 0.0, c = 0.0, e = 0.0;
  Eigen::Index i = 0;
  for (; i + 3 < size; i += 4) {
    a += p[i] * 0.0;
    b += p[i + 1] * 0.0;
    c += p[i + 2] * 0.0;
    e += p[i + 3] * 0.0;
  }
  for (; i < size; ++i) a += p[i] * 0.0;
  return a + b + c + e == 0.0;
}

// Row i of the column-major A, read through its stride (Eigen's row expressions cost more in
// index arithmetic than in the sums here): its nonzero range [begin, end) (empty for a zero row)
// and squared norm.
struct RowRange {
  int begin = 0, end = 0;
  double squared_norm = 0.0;
};

inline RowRange row_range(const MatrixXd& A, int i) {
  const double* a = A.data() + i;
  RowRange range;
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    const double v = a[j * A.outerStride()];
    if (v == 0.0) continue;
    range.squared_norm += v * v;
    if (range.end == 0) range.begin = static_cast<int>(j);
    range.end = static_cast<int>(j) + 1;
  }
  return range;
}

// Σ a[j stride] x[j]: a row of the column-major A, read through its stride (Eigen's row
// expression costs more in index arithmetic than the sums; in two sums, as dot_n).
inline double strided_dot(const double* a, Eigen::Index stride, const double* x, Eigen::Index n) {
  double even = 0.0, odd = 0.0;
  Eigen::Index j = 0;
  for (; j + 1 < n; j += 2) {
    even += a[j * stride] * x[j];
    odd += a[(j + 1) * stride] * x[j + 1];
  }
  if (j < n) even += a[j * stride] * x[j];
  return even + odd;
}

// Goldfarb and Idnani's dual method (Math. Programming 27, 1983) on one-sided constraints
// C(:,k)ᵀ x + c0(k) ≥ 0 and equalities CE(:,i)ᵀ x + ce0(i) = 0, with the factorisation updates
// of their paper: J = L⁻ᵀ Q and the upper triangular R of the active normals, both kept by Givens
// rotations. Every buffer is sized for the largest problem; n, me, p select the leading parts.
// A variable bound is kept as its variable and sign, not as a column of C: its Jᵀ n is a row of
// J, its slack one entry of x. A general column is read only between its first and last nonzero
// (the controller's rows are per arm: half of each is zero).
struct DualActiveSet {
  DualActiveSet(int max_n, int max_me, int max_p)
      : G(max_n, max_n), J(max_n, max_n), R(max_n, max_n), C(max_n, max_p), CE(max_n, max_me),
        g0(max_n), c0(max_p), ce0(max_me), x(max_n), x_start(max_n), z(max_n), d(max_n), r(max_n + 1), u(max_n + 1), u_start(max_n + 1), inverse_diagonal(max_n),
        s(max_p), tolerance(max_p), inverse_norm(max_p), active(max_n + 1), candidate(max_p), preferred(max_p),
        id(max_p), bound_variable(max_p), bound_sign(max_p), first(max_p), length(max_p), twin(max_p), needs_slack(max_p), sibling(max_p), slack_var(max_p) {}

  enum class Outcome { solved, infeasible, inconsistent_equalities, iteration_limit, not_positive_definite };

  MatrixXd G, J, R, C, CE;
  VectorXd g0, c0, ce0, x, x_start, z, d, r, u, u_start, inverse_diagonal, s, tolerance, inverse_norm;
  // candidate(k): column k may be added (inactive, and not left out of this solve as dependent).
  VectorXi active, candidate, preferred, id;
  VectorXi bound_variable;  // per column: the bounded variable, or −1 for a general column of C
  VectorXd bound_sign;      // +1 lower bound (x_j ≥ ...), −1 upper
  VectorXi first, length;   // a general column's nonzero range
  VectorXi twin;            // k − 1 if column k is the negated column k − 1 (a row's two sides), else −1
  // The elastic problem's slacks are variables only from when their row is first added: before,
  // a slack is 0 and decoupled from the rest, so the iterates are those of the problem with every
  // slack a variable, on fewer variables. needs_slack(k): column k's row has no slack yet;
  // sibling(k): the row's other side's column (they share the slack), or −1.
  VectorXi needs_slack, sibling;
  VectorXi slack_var;       // column k's slack variable (its +1 entry, kept apart from its range), or −1
  double rho = 0.0;         // the slacks' weight
  int n = 0, me = 0, p = 0, iq = 0;
  // Columns [bounds_begin, bounds_end) are the variable bounds, the others general (the rows
  // appended by solve_with_added_rows come after the bounds).
  int bounds_begin = 0, bounds_end = 0;
  double r_norm = 1.0;
  bool dependent = false;  // of the last directions()
  int equalities_active = 0;  // equalities in the active set (dependent ones are left out)
  bool factored = false;      // J, R and the multipliers describe x (false: the x = 0 shortcut)
  // Appends variable n: a slack of the elastic problem, weight rho, decoupled from the others
  // (its column of J is its own axis, in the null space of the active normals, x = 0 on it).
  void append_slack() {
    const int v = n++;
    G(v, v) = rho;
    g0(v) = 0.0;
    x(v) = 0.0;
    J.row(v).head(n).setZero();
    J.col(v).head(n).setZero();
    J(v, v) = 1.0 / std::sqrt(rho);
  }

  // Column k's row gets its slack variable: +1 in both its sides' columns.
  void give_slack(int k) {
    const int v = n;
    append_slack();
    for (const int col : {k, sibling(k)}) {
      if (col < 0) continue;
      slack_var(col) = v;
      needs_slack(col) = 0;
    }
  }
  // A caller-given F with F Fᵀ = H⁻¹ for the leading given_n variables (null: factorise G).
  const MatrixXd* given_factor = nullptr;
  int given_n = 0;

  // A cheap necessary condition for G > 0, for the solve that skips the factorisation.
  bool positive_diagonal() const {
    for (int j = 0; j < n; ++j) {
      if (!(G(j, j) > 0.0)) return false;
    }
    return true;
  }

  // G = L Lᵀ in G's lower triangle, J = L⁻ᵀ, x = −G⁻¹ g0.
  bool factor() {
    for (int j = 0; j < n; ++j) {
      // Column j minus the earlier columns' parts, one contiguous column update each (G is
      // column-major: a row-wise inner product would stride through memory).
      double* column = &G(0, j);
      for (int k = 0; k < j; ++k) {
        const double a = G(j, k);
        const double* earlier = &G(0, k);
        for (int i = j; i < n; ++i) column[i] -= a * earlier[i];
      }
      if (!(column[j] > 0.0)) return false;
      const double ljj = std::sqrt(column[j]);
      column[j] = ljj;
      const double inverse = 1.0 / ljj;
      inverse_diagonal(j) = inverse;  // the solves below multiply: a division per entry is their latency
      for (int i = j + 1; i < n; ++i) column[i] *= inverse;
    }
    for (int c = 0; c < n; ++c) {  // Lᵀ J(:,c) = e_c: J is upper triangular
      for (int i = n - 1; i >= 0; --i) {
        double v = i == c ? 1.0 : 0.0;
        if (i > c) {
          J(i, c) = 0.0;
          continue;
        }
        for (int k = i + 1; k <= c; ++k) v -= G(k, i) * J(k, c);
        J(i, c) = v * inverse_diagonal(i);
      }
    }
    for (int i = 0; i < n; ++i) {  // L y = −g0, then Lᵀ x = y
      double v = -g0(i);
      for (int k = 0; k < i; ++k) v -= G(i, k) * x(k);
      x(i) = v * inverse_diagonal(i);
    }
    for (int i = n - 1; i >= 0; --i) {
      double v = x(i);
      for (int k = i + 1; k < n; ++k) v -= G(k, i) * x(k);
      x(i) = v * inverse_diagonal(i);
    }
    return true;
  }

  // J = blkdiag(F, G's diagonal beyond F to the power −½) from the given F (the elastic phase's
  // slacks: their block of G is diagonal), x = −J Jᵀ g0.
  bool use_factor() {
    const int m = given_n;
    J.topLeftCorner(n, n).setZero();
    J.topLeftCorner(m, m) = *given_factor;
    for (int i = m; i < n; ++i) {
      if (!(G(i, i) > 0.0)) return false;
      J(i, i) = 1.0 / std::sqrt(G(i, i));
    }
    x.head(n).setZero();
    if (g0.head(n).isZero(0.0)) return true;
    z.head(n).noalias() = J.topLeftCorner(n, n).transpose() * g0.head(n);
    x.head(n).noalias() = J.topLeftCorner(n, n) * z.head(n);  // a negated product would be a temporary
    x.head(n) = -x.head(n);
    return true;
  }

  // d = Jᵀ n for inequality column k.
  // Plain loops over J's contiguous columns: at these sizes Eigen's general matrix-vector kernel
  // costs more in its set-up than in its sums.
  void transform_normal(int k) {
    const int j = bound_variable(k);
    if (j >= 0) {
      d.head(n) = bound_sign(k) * J.row(j).head(n).transpose();
      return;
    }
    const int f = first(k), len = length(k), slack = slack_var(k);
    const double* normal = &C(f, k);
    for (int c = 0; c < n; ++c) {
      const double* column = &J(f, c);
      d(c) = (slack >= 0 ? J(slack, c) : 0.0) + dot(column, normal, len);
    }
  }

  // n_kᵀ v for inequality column k.
  template <class V>
  double normal_dot(int k, const V& v) const {
    const int j = bound_variable(k);
    if (j >= 0) return bound_sign(k) * v(j);
    const int f = first(k), len = length(k), slack = slack_var(k);
    const double* normal = &C(f, k);
    return (slack >= 0 ? v(slack) : 0.0) + dot(normal, v.data() + f, len);
  }

  // From d = Jᵀ n_p: z = J(:, iq:) d(iq:) (the primal step); r = R⁻¹ d(:iq) (the dual step).
  void directions() {
    const double all = d.head(n).squaredNorm(), free = d.segment(iq, n - iq).squaredNorm();
    // n_p in the span of the active normals, to rounding: the primal step is zero.
    dependent = free <= kDependence * kDependence * all;
    z.head(n).setZero();
    double* zp = z.data();
    for (int c = iq; c < n; ++c) axpy(d(c), &J(0, c), zp, n);  // z = J(:, iq:) d(iq:), a column at a time (contiguous)
    for (int i = iq - 1; i >= 0; --i) {
      double v = d(i);
      for (int j = i + 1; j < iq; ++j) v -= R(i, j) * r(j);
      r(i) = v / R(i, i);
    }
  }

  // Appends the normal whose d = Jᵀ n_p is in d; false if it depends on the active ones.
  bool add_constraint() {
    for (int j = n - 1; j >= iq + 1; --j) {
      double cc = d(j - 1), ss = d(j);
      const double h = std::sqrt(cc * cc + ss * ss);  // no overflow at these magnitudes; hypot is slow
      if (h == 0.0) continue;
      d(j) = 0.0;
      ss /= h;
      cc /= h;
      // cc ≥ 0: the sign as a factor, not a branch (it is the data's, so a branch mispredicts).
      const double sign = cc < 0.0 ? -1.0 : 1.0;
      cc *= sign;
      ss *= sign;
      d(j - 1) = sign * h;
      rotate(&J(0, j - 1), &J(0, j), cc, ss, ss / (1.0 + cc), n);
    }
    ++iq;
    for (int i = 0; i < iq; ++i) R(i, iq - 1) = d(i);
    if (dependent || std::abs(d(iq - 1)) <= kEps * r_norm) return false;
    r_norm = std::max(r_norm, std::abs(d(iq - 1)));
    return true;
  }

  // Drops active constraint `column` (an inequality), with the pending one at active(iq).
  void drop_constraint(int column) {
    int qq = -1;
    for (int i = equalities_active; i < iq; ++i) {
      if (active(i) == column) {
        qq = i;
        break;
      }
    }
    if (qq < 0) return;
    for (int i = qq; i < iq - 1; ++i) {
      active(i) = active(i + 1);
      u(i) = u(i + 1);
      for (int k = 0; k <= i + 1; ++k) R(k, i) = R(k, i + 1);  // the rest of the column is not read
    }
    active(iq - 1) = active(iq);
    u(iq - 1) = u(iq);
    active(iq) = 0;
    u(iq) = 0.0;
    for (int j = 0; j < iq; ++j) R(j, iq - 1) = 0.0;
    --iq;
    for (int j = qq; j < iq; ++j) {
      double cc = R(j, j), ss = R(j + 1, j);
      const double h = std::sqrt(cc * cc + ss * ss);  // no overflow at these magnitudes; hypot is slow
      if (h == 0.0) continue;
      cc /= h;
      ss /= h;
      R(j + 1, j) = 0.0;
      const double sign = cc < 0.0 ? -1.0 : 1.0;  // as in add_constraint
      cc *= sign;
      ss *= sign;
      R(j, j) = sign * h;
      const double xny = ss / (1.0 + cc);
      for (int k = j + 1; k < iq; ++k) {
        const double t1 = R(j, k), t2 = R(j + 1, k);
        R(j, k) = t1 * cc + t2 * ss;
        R(j + 1, k) = xny * (t1 + R(j, k)) - t2;
      }
      rotate(&J(0, j), &J(0, j + 1), cc, ss, xny, n);
    }
  }

  double slack(int k) const { return c0(k) + normal_dot(k, x); }

  // The violated constraint to add: the most violated (per unit normal) of those active in the
  // previous solve, else the most violated of all; −1 if none. One pass that also sets the
  // violated candidates' slacks s (the others' are not needed); a two-sided row's upper
  // side (twin(k) = k − 1) reuses its lower side's product.
  int most_violated() {
    Search search;
    scan<false>(0, bounds_begin, search);
    scan<true>(bounds_begin, bounds_end, search);
    scan<false>(bounds_end, p, search);
    return search.best_preferred >= 0 ? search.best_preferred : search.best;
  }

  struct Search {
    int best = -1, best_preferred = -1;
    double worst = 0.0, worst_preferred = 0.0;
    int last = -2;  // the last column whose product was taken (never −1: twin's "none")
    double last_dot = 0.0;
  };

  // most_violated's pass over columns [from, to), all bounds or all general: a loop per kind, so
  // that no branch on the kind (which alternates with the data) is taken per column.
  template <bool Bounds>
  void scan(int from, int to, Search& search) {
    for (int k = from; k < to; ++k) {
      if (!candidate(k)) continue;
      double product;
      if (Bounds) {
        product = bound_sign(k) * x(bound_variable(k));
      } else if (twin(k) == search.last) {
        product = -search.last_dot;
      } else {
        const int f = first(k), slack = slack_var(k);
        product = (slack >= 0 ? x(slack) : 0.0) + dot(&C(f, k), x.data() + f, length(k));
        search.last = k;
        search.last_dot = product;
      }
      const double sk = c0(k) + product;
      if (sk >= -tolerance(k)) continue;
      s(k) = sk;
      const double v = sk * inverse_norm(k);
      if (v < search.worst) {
        search.worst = v;
        search.best = k;
      }
      if (preferred(k) && v < search.worst_preferred) {
        search.worst_preferred = v;
        search.best_preferred = k;
      }
    }
  }

  Outcome solve(int max_iterations, int& iterations) {
    reset();
    // The unconstrained minimum of g = 0 is x = 0 whatever H: if it violates nothing, it is the
    // solution, and H need not be factorised (the controller's cycles with no limit active).
    if (me == 0 && g0.head(n).isZero(0.0)) {
      x.head(n).setZero();
      if (most_violated() < 0) return positive_diagonal() ? Outcome::solved : Outcome::not_positive_definite;
    }
    const Outcome started = start();
    if (started != Outcome::solved) return started;
    return iterate(max_iterations, iterations);
  }

  // The same from the minimiser on the given columns (`count` of them, ids into C): a hot start
  // (the elastic phase from the first phase's active set). Those whose multiplier there is
  // negative are dropped, most negative first, until the point is dual feasible, which is all
  // the dual steps need of their start; each column added or dropped counts as an iteration.
  Outcome solve_from(const int* columns, int count, int max_iterations, int& iterations) {
    reset();
    const Outcome started = start();
    if (started != Outcome::solved) return started;
    for (int i = 0; i < count; ++i) {
      const int k = columns[i];
      if (++iterations > max_iterations) return Outcome::iteration_limit;
      if (needs_slack(k)) give_slack(k);
      transform_normal(k);
      dependent = d.segment(iq, n - iq).squaredNorm() <= kDependence * kDependence * d.head(n).squaredNorm();
      active(iq) = k;
      if (add_constraint())
        candidate(k) = 0;
      else
        --iq;
    }
    x_start.head(n) = x.head(n);  // the minimiser on the equalities (the slacks appended as 0)
    for (;;) {
      minimise_on_active_set();
      int worst = -1;
      double most_negative = 0.0;
      for (int i = equalities_active; i < iq; ++i) {
        if (u(i) < most_negative) {
          most_negative = u(i);
          worst = active(i);
        }
      }
      if (worst < 0) break;
      if (++iterations > max_iterations) return Outcome::iteration_limit;
      active(iq) = 0;  // no pending column for drop_constraint to move
      u(iq) = 0.0;
      drop_constraint(worst);
      candidate(worst) = 1;
    }
    return iterate(max_iterations, iterations);
  }

  // x and u of the minimiser on the active set from x_start, the minimiser on the equalities
  // (multipliers u_start): x = x_start + H⁻¹ N λ with Nᵀ x = −c0, where H⁻¹ N = J(:, :iq) R and
  // Nᵀ H⁻¹ N = Rᵀ R: Rᵀ w = −c0 − Nᵀ x_start, λ = R⁻¹ w, x = x_start + J(:, :iq) w.
  void minimise_on_active_set() {
    for (int i = 0; i < iq; ++i) {
      const int k = active(i);
      double b = i < equalities_active ? 0.0 : -c0(k) - normal_dot(k, x_start);
      for (int j = 0; j < i; ++j) b -= R(j, i) * r(j);
      r(i) = b / R(i, i);  // w
    }
    x.head(n) = x_start.head(n);
    for (int i = 0; i < iq; ++i) x.head(n) += r(i) * J.col(i).head(n);
    for (int i = iq - 1; i >= 0; --i) {
      double v = r(i);
      for (int j = i + 1; j < iq; ++j) v -= R(i, j) * u(j);
      u(i) = v / R(i, i);  // λ
    }
    for (int i = 0; i < equalities_active; ++i) u(i) += u_start(i);
  }

  void reset() {
    factored = false;
    iq = 0;
    r_norm = 1.0;
    equalities_active = 0;
    for (int k = 0; k < p; ++k) {
      candidate(k) = 1;
    }
  }

  // Factorises (or takes the given factor) and adds the equalities: x is then their minimiser.
  Outcome start() {
    if (!(given_factor ? use_factor() : factor())) return Outcome::not_positive_definite;
    factored = true;
    for (int i = 0; i < me; ++i) {
      const auto normal = CE.col(i);
      d.head(n).noalias() = J.topLeftCorner(n, n).transpose() * normal.head(n);
      directions();
      double t2 = 0.0;
      const double zn = z.head(n).dot(normal.head(n));
      if (!dependent) t2 = (-normal.head(n).dot(x.head(n)) - ce0(i)) / zn;
      x.head(n) += t2 * z.head(n);
      u(iq) = t2;
      for (int k = 0; k < iq; ++k) u(k) -= t2 * r(k);
      active(iq) = kNotReported;
      if (!add_constraint()) {
        --iq;  // dependent on the earlier rows: fine if it holds, else they contradict each other
        const double residual = normal.head(n).dot(x.head(n)) + ce0(i);
        if (std::abs(residual) > 1e-9 * (1.0 + std::abs(ce0(i)))) return Outcome::inconsistent_equalities;
      }
    }
    equalities_active = iq;
    u_start.head(iq) = u.head(iq);
    return Outcome::solved;
  }

  // The dual steps from the present iterate (a minimiser on its active set with multipliers
  // u ≥ 0) until no column is violated: after solve(), or after columns were appended.
  Outcome iterate(int max_iterations, int& iterations) {
    for (;;) {
      const int ip = most_violated();
      if (ip < 0) return Outcome::solved;
      if (++iterations > max_iterations) return Outcome::iteration_limit;
      if (needs_slack(ip)) give_slack(ip);
      u(iq) = 0.0;
      active(iq) = ip;
      for (;;) {  // until ip is added (full step) or found infeasible
        transform_normal(ip);
        directions();
        int l = -1;
        double t1 = kInf;
        for (int k = equalities_active; k < iq; ++k) {
          if (r(k) > 0.0 && u(k) / r(k) < t1) {
            t1 = u(k) / r(k);
            l = active(k);
          }
        }
        const double zn = normal_dot(ip, z);
        const double t2 = (!dependent && zn > 0.0) ? -s(ip) / zn : kInf;
        const double t = std::min(t1, t2);
        if (t == kInf) return Outcome::infeasible;
        for (int k = 0; k < iq; ++k) u(k) -= t * r(k);
        u(iq) += t;
        if (t2 < kInf) x.head(n) += t * z.head(n);
        if (t2 <= t1) {
          candidate(ip) = 0;  // added, or numerically dependent after all: left out of this solve
          if (!add_constraint()) --iq;
          break;
        }
        candidate(l) = 1;
        drop_constraint(l);
        s(ip) = slack(ip);
        if (++iterations > max_iterations) return Outcome::iteration_limit;
      }
    }
  }
};

Sizes checked_sizes(const Sizes& sizes) {
  if (sizes.variables < 1 || sizes.equalities < 0 || sizes.rows < 0)
    throw Error("qp: sizes must be variables >= 1, equalities >= 0, rows >= 0 (got " + std::to_string(sizes.variables) +
                ", " + std::to_string(sizes.equalities) + ", " + std::to_string(sizes.rows) + ")");
  return sizes;
}

}  // namespace

double objective(const Problem& pb, const VectorXd& x) {  // H's lower triangle, without a temporary
  const Eigen::Index n = pb.g.size();
  double f = pb.g.dot(x);
  for (Eigen::Index j = 0; j < n; ++j) {
    f += 0.5 * pb.H(j, j) * x(j) * x(j);
    for (Eigen::Index i = j + 1; i < n; ++i) f += pb.H(i, j) * x(i) * x(j);
  }
  return f;
}

double violation(const Problem& pb, const VectorXd& x) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < pb.b_eq.size(); ++i) worst = std::max(worst, std::abs(pb.A_eq.row(i).dot(x) - pb.b_eq(i)));
  const Eigen::Index stride = pb.A.outerStride();
  for (Eigen::Index i = 0; i < pb.lower.size(); ++i) {
    if (!(pb.lower(i) > -kInf || pb.upper(i) < kInf)) continue;  // no constraint (the controller's absent distance rows): not read
    const double v = strided_dot(pb.A.data() + i, stride, x.data(), x.size());
    worst = std::max({worst, pb.lower(i) - v, v - pb.upper(i)});
  }
  for (Eigen::Index j = 0; j < x.size(); ++j) worst = std::max({worst, pb.x_lower(j) - x(j), x(j) - pb.x_upper(j)});
  return worst;
}

const char* status_name(Status status) {
  switch (status) {
    case Status::optimal: return "optimal";
    case Status::least_violation: return "least_violation";
    case Status::infeasible: return "infeasible";
    case Status::max_iterations: return "max_iterations";
    case Status::invalid: return "invalid";
  }
  return "?";
}

Problem::Problem(const Sizes& sizes_in) {
  const Sizes s = checked_sizes(sizes_in);
  H = MatrixXd::Identity(s.variables, s.variables);
  g = VectorXd::Zero(s.variables);
  A_eq = MatrixXd::Zero(s.equalities, s.variables);
  b_eq = VectorXd::Zero(s.equalities);
  A = MatrixXd::Zero(s.rows, s.variables);
  lower = VectorXd::Constant(s.rows, -kInf);
  upper = VectorXd::Constant(s.rows, kInf);
  x_lower = VectorXd::Constant(s.variables, -kInf);
  x_upper = VectorXd::Constant(s.variables, kInf);
}

Sizes Problem::sizes() const {
  return Sizes{static_cast<int>(g.size()), static_cast<int>(b_eq.size()), static_cast<int>(lower.size())};
}

struct Solver::Impl {
  Impl(const Sizes& s, const Settings& st)
      : sizes(s),
        settings(st),
        // The elastic phase's problem is the largest: a slack per row, a bound per slack.
        core(s.variables + s.rows, s.equalities, 3 * s.rows + 2 * s.variables),
        was_active(2 * s.rows + 2 * s.variables),
        phase_one(2 * s.rows + 2 * s.variables),
        active_ids(2 * s.rows + 2 * s.variables),
        start_columns(3 * s.rows + 2 * s.variables),
        built_row(VectorXi::Zero(s.rows)),
        reuse_v(s.variables, s.variables),
        reuse_gram(s.variables, s.variables),
        reuse_lambda(s.variables),
        reuse_b(s.variables),
        reuse_t(s.variables),
        reuse_w(s.variables),
        reuse_row(s.variables),
        reuse_ids(s.variables),
        present(s.rows + 1),
        row_value(s.rows) {
    result.x = VectorXd::Zero(s.variables);
    was_active.setZero();
    phase_one.setZero();
    if (settings.max_iterations <= 0) settings.max_iterations = 3 * (s.variables + 2 * s.rows) + 10;
  }

  Sizes sizes;
  Settings settings;
  DualActiveSet core;
  VectorXi was_active;  // per one-sided id: active in the last solve (the warm start)
  // Per one-sided id: in the first phase's active set when it found the rows infeasible, or the
  // constraint it could not add (the elastic phase's warm start).
  VectorXi phase_one;
  bool elastic_pass = false;
  VectorXi active_ids;
  VectorXi start_columns;  // the elastic phase's hot start: its columns of the first phase's active set
  VectorXi built_row;         // per row: it had a side at the last build (it has columns)
  bool built_elastic = false;  // the last build was the elastic problem's
  bool resumable = false;      // the last solve ended at a solution the core still holds
  Result result;
  // The last active set's reuse (Settings::reuse_active_set): per constraint of its set the normal through the
  // factor, V = Fᵀ N (a column each), and its bound b; their Gram matrix VᵀV's Cholesky factor;
  // the multipliers λ; t = Fᵀ g.
  MatrixXd reuse_v, reuse_gram;
  VectorXd reuse_lambda, reuse_b, reuse_t, reuse_w, reuse_row;
  VectorXi reuse_ids;      // the reused active set
  VectorXi present;        // the rows with a side, present_count of them, of which the first `leading` rows
  int present_count = 0, leading = 0;
  VectorXd row_value;      // A x on the leading rows
  bool reuse_kept = false; // the last solve reused its active set: reuse_ids, V and t are its
  bool reuse_ready = false;  // the last solve ended optimal, its active set in active_ids

  // Column i of V and the bound b_i of one-sided constraint `id` (n_iᵀ x ≥ b_i, its sign folded
  // in); false where that side is absent now.
  bool reuse_normal(const Problem& pb, const MatrixXd& F, int id, int i) {
    const int n = sizes.variables, m = sizes.rows;
    const bool upper = id % 2 == 1;
    const double sign = upper ? -1.0 : 1.0;
    double* v = &reuse_v(0, i);
    if (id >= 2 * m) {  // a variable bound: n = ±e_j, v = ±F(j, :)ᵀ
      const int j = (id - 2 * m) / 2;
      const double bound = upper ? pb.x_upper(j) : pb.x_lower(j);
      if (!std::isfinite(bound)) return false;
      for (int c = 0; c < n; ++c) v[c] = sign * F(j, c);
      reuse_b(i) = sign * bound;
      return true;
    }
    const int r = id / 2;
    const double bound = upper ? pb.upper(r) : pb.lower(r);
    if (!std::isfinite(bound)) return false;
    const double* a = pb.A.data() + r;
    const Eigen::Index stride = pb.A.outerStride();
    const RowRange range = row_range(pb.A, r);  // the controller's rows are per arm
    const int begin = range.begin, end = range.end;
    for (int j = begin; j < end; ++j) reuse_row(j) = sign * a[j * stride];
    reuse_b(i) = sign * bound;
    const int length = end - begin;
    if (length <= 0) {  // a zero row
      for (int c = 0; c < n; ++c) v[c] = 0.0;
    } else if (length == kArm) {  // one arm's row (the controller's joint rows): the fixed-size dot
      for (int c = 0; c < n; ++c) v[c] = dot_n<kArm>(&F(begin, c), &reuse_row(begin), kArm);
    } else {
      for (int c = 0; c < n; ++c) v[c] = dot(&F(begin, c), &reuse_row(begin), length);
    }
    return true;
  }

  // λ from V and the bounds (in reuse_b): VᵀV λ = b + Vᵀ t, by Cholesky. Returns the active
  // constraint with the most negative multiplier, −1 if none is negative, −2 if the normals are
  // numerically dependent.
  int reuse_multipliers(int k, bool has_g) {
    const int n = sizes.variables;
    for (int c = 0; c < k; ++c) {
      for (int r = c; r < k; ++r) reuse_gram(r, c) = dot(&reuse_v(0, r), &reuse_v(0, c), n);
      reuse_lambda(c) = reuse_b(c) + (has_g ? dot(&reuse_v(0, c), reuse_t.data(), n) : 0.0);
    }
    for (int c = 0; c < k; ++c) {  // in place, lower triangle
      const double diagonal = reuse_gram(c, c);
      for (int j = 0; j < c; ++j) reuse_gram(c, c) -= reuse_gram(c, j) * reuse_gram(c, j);
      if (!(reuse_gram(c, c) > kDependence * kDependence * diagonal)) return -2;
      reuse_gram(c, c) = std::sqrt(reuse_gram(c, c));
      for (int r = c + 1; r < k; ++r) {
        double v = reuse_gram(r, c);
        for (int j = 0; j < c; ++j) v -= reuse_gram(r, j) * reuse_gram(c, j);
        reuse_gram(r, c) = v / reuse_gram(c, c);
      }
    }
    for (int i = 0; i < k; ++i) {
      double v = reuse_lambda(i);
      for (int j = 0; j < i; ++j) v -= reuse_gram(i, j) * reuse_lambda(j);
      reuse_lambda(i) = v / reuse_gram(i, i);
    }
    int most = -1;
    double most_negative = 0.0;
    for (int i = k - 1; i >= 0; --i) {
      double v = reuse_lambda(i);
      for (int j = i + 1; j < k; ++j) v -= reuse_gram(j, i) * reuse_lambda(j);
      reuse_lambda(i) = v / reuse_gram(i, i);
      if (!std::isfinite(reuse_lambda(i))) return -2;
      if (reuse_lambda(i) < most_negative) {
        most_negative = reuse_lambda(i);
        most = i;
      }
    }
    return most;
  }

  // The most violated constraint at x, per unit norm, beyond the method's own tolerance
  // (DualActiveSet's columns: 1e-10 (1 + |bound|) per unit norm): its one-sided id, −1 if none,
  // −2 for a NaN or crossed bound or a non-finite value, which the full solve reports.
  int reuse_most_violated(const Problem& pb, const VectorXd& x) {
    const int n = sizes.variables;
    const double tol = settings.tolerance;
    int worst = -1;
    double worst_excess = 0.0;
    const auto side = [&](int id, double excess, double bound, double norm) {
      // excess > 0 only near a bound: the row's norm is needed there alone.
      if (excess > 0.0 && excess > tol * (1.0 + std::abs(bound)) * norm && excess / norm > worst_excess) {
        worst_excess = excess / norm;
        worst = id;
      }
    };
    leading_values(pb, x);
    const Eigen::Index stride = pb.A.outerStride();
    for (int r = 0; r < present_count; ++r) {
      const int i = present(r);
      const double lo = pb.lower(i), hi = pb.upper(i);
      const double v = i < leading ? row_value(i) : strided_dot(pb.A.data() + i, stride, x.data(), n);
      if (!std::isfinite(v)) return -2;
      if (lo - v <= 0.0 && v - hi <= 0.0) continue;
      const double norm = std::sqrt(row_range(pb.A, i).squared_norm);
      if (lo > -kInf) side(2 * i, lo - v, lo, norm);
      if (hi < kInf) side(2 * i + 1, v - hi, hi, norm);
    }
    const int bounds = 2 * sizes.rows;
    for (int j = 0; j < n; ++j) {
      const double lo = pb.x_lower(j), hi = pb.x_upper(j);
      if (!(lo <= hi)) return -2;
      if (lo > -kInf) side(bounds + 2 * j, lo - x(j), lo, 1.0);
      if (hi < kInf) side(bounds + 2 * j + 1, x(j) - hi, hi, 1.0);
    }
    return worst;
  }

  // A x on the leading rows, which all have a side (the controller's joint rows), a column at a
  // time: contiguous, where a row's product would stride through A.
  void leading_values(const Problem& pb, const VectorXd& x) {
    row_value.head(leading).setZero();
    for (int j = 0; j < sizes.variables; ++j) axpy(x(j), &pb.A(0, j), row_value.data(), leading);
  }

  // The rows with a side (present), false for a NaN or crossed side, which the full solve reports.
  // leading: how many of the first rows have a side.
  bool present_rows_of(const Problem& pb) {
    const double* lower = pb.lower.data();
    const double* upper = pb.upper.data();
    present_count = 0;
    for (int i = 0; i < sizes.rows; ++i) {  // no branch per row: most of the controller's are absent
      present(present_count) = i;
      present_count += (lower[i] != -kInf) | (upper[i] != kInf);
    }
    leading = 0;
    while (leading < present_count && present(leading) == leading) ++leading;
    for (int r = 0; r < present_count; ++r) {
      const double lo = lower[present(r)], hi = upper[present(r)];
      if (!(lo <= hi) || lo == kInf || hi == -kInf) return false;
    }
    return true;
  }

  // Drops active constraint i of the reused set (its id, column of V and bound).
  void reuse_drop(int i, int& k) {
    const int n = sizes.variables;
    for (int j = i; j + 1 < k; ++j) {
      reuse_ids(j) = reuse_ids(j + 1);
      reuse_b(j) = reuse_b(j + 1);
      reuse_v.col(j).head(n) = reuse_v.col(j + 1).head(n);
    }
    --k;
  }

  // The last solution's active set tried on this problem (those of its sides still present):
  // x = F (V λ − t) minimises on those constraints held as equalities; with λ ≥ 0 and nothing
  // violated it satisfies the problem's optimality conditions, so it is the solution (the
  // problem is strictly convex). A constraint
  // with a negative multiplier is dropped, the most violated one added, a few times (kReuseSteps);
  // false: solve as usual. Equalities and an infinite or NaN H are left to the full solve.
  // added_rows: the problem of the last solve, one that reused its set, with rows added: its
  // normals, kept in V, still hold.
  bool reuse_solve(const Problem& pb, const MatrixXd& F, bool added_rows) {
    const bool go_on = added_rows && reuse_kept;
    reuse_kept = false;
    if (!settings.reuse_active_set || !reuse_ready || sizes.equalities > 0 || !present_rows_of(pb)) return false;
    if (!go_on && !all_finite(pb.H)) return false;
    const int n = sizes.variables;
    const bool has_g = !pb.g.isZero(0.0);
    int k = 0;
    if (go_on) {
      k = result.active;
    } else {
      if (has_g) reuse_t.noalias() = F.transpose() * pb.g;
      for (int i = 0; i < result.active; ++i) {  // a side absent now is no constraint
        reuse_ids(k) = active_ids(i);
        k += reuse_normal(pb, F, reuse_ids(k), k);
      }
    }
    int steps = 0;
    for (;;) {
      const int negative = reuse_multipliers(k, has_g);
      if (negative == -2) return false;
      if (negative >= 0) {
        if (++steps > kReuseSteps) return false;
        reuse_drop(negative, k);
        continue;
      }
      reuse_w.setZero();
      if (has_g) reuse_w = -reuse_t;
      for (int i = 0; i < k; ++i) axpy(reuse_lambda(i), &reuse_v(0, i), reuse_w.data(), n);
      result.x.setZero();
      for (int c = 0; c < n; ++c) axpy(reuse_w(c), &F(0, c), result.x.data(), n);  // x = F w, contiguous columns
      const int violated = reuse_most_violated(pb, result.x);
      if (violated == -1) {
        if (!result.x.allFinite()) return false;  // a NaN factor: the full solve reports it
        break;
      }
      if (violated == -2 || k == n || ++steps > kReuseSteps) return false;
      reuse_ids(k) = violated;
      if (!reuse_normal(pb, F, violated, k)) return false;
      ++k;
    }
    result.iterations = steps;
    result.active = k;
    reuse_kept = true;
    was_active.setZero();
    for (int i = 0; i < k; ++i) {
      active_ids(i) = reuse_ids(i);
      was_active(reuse_ids(i)) = 1;
    }
    return true;
  }

  void add_column(int& k, int id, double c0, double tolerance_scale, double norm) {
    core.c0(k) = c0;
    core.id(k) = id;
    core.preferred(k) = id >= 0 ? (was_active(id) | (elastic_pass ? phase_one(id) : 0)) : 0;
    core.tolerance(k) = settings.tolerance * (1.0 + std::abs(c0)) * tolerance_scale;
    core.inverse_norm(k) = 1.0 / std::max(norm, 1e-300);
    ++k;
  }

  void add_bound(int& k, int id, int variable, double sign, double c0) {
    core.bound_variable(k) = variable;
    core.bound_sign(k) = sign;
    core.twin(k) = -1;
    core.needs_slack(k) = 0;
    core.slack_var(k) = -1;
    core.sibling(k) = -1;
    add_column(k, id, c0, 1.0, 1.0);
  }

  // One-sided columns of the problem; with `elastic`, each row with a side gets a slack s ≥ 0
  // (variables n, n + 1, ... in row order). A row with both sides infinite is no constraint: it
  // is skipped unread (the controller's absent distance rows).
  void build(const Problem& pb, bool elastic) {
    const int n = sizes.variables, m = sizes.rows;
    int with_side = 0;
    for (int i = 0; i < m; ++i) with_side += has_side(pb, i);
    const int nv = n;  // the elastic problem's slacks are appended as their rows are added
    (void)with_side;
    DualActiveSet& c = core;
    c.n = nv;
    c.me = sizes.equalities;
    // G is read only in its lower triangle, and with a given factor only on its diagonal (the
    // shortcut's check, the slacks' weights).
    if (c.given_factor)
      c.G.diagonal().head(n) = pb.H.diagonal();
    else
      c.G.topLeftCorner(n, n).triangularView<Eigen::Lower>() = pb.H.triangularView<Eigen::Lower>();
    c.g0.head(nv).setZero();
    c.g0.head(n) = pb.g;
    built_elastic = elastic;
    if (elastic) c.rho = settings.elastic_weight * pb.H.diagonal().mean();
    for (int i = 0; i < c.me; ++i) {
      c.CE.col(i).head(nv).setZero();
      c.CE.col(i).head(n) = pb.A_eq.row(i).transpose();
      c.ce0(i) = -pb.b_eq(i);
    }
    int k = 0;
    for (int i = 0; i < m; ++i) {
      built_row(i) = has_side(pb, i);
      if (!built_row(i)) continue;
      add_row(pb, i, elastic, k);
    }
    c.bounds_begin = k;
    for (int j = 0; j < n; ++j) {
      for (int side = 0; side < 2; ++side) {
        const double bound = side == 0 ? pb.x_lower(j) : pb.x_upper(j);
        if (!std::isfinite(bound)) continue;
        const double sign = side == 0 ? 1.0 : -1.0;
        add_bound(k, 2 * m + 2 * j + side, j, sign, -sign * bound);
      }
    }
    c.bounds_end = k;
    c.p = k;
  }

  // Row i's columns (a side each) from column k on; in the elastic problem each will get the
  // row's slack when first added (DualActiveSet::give_slack).
  void add_row(const Problem& pb, int i, bool elastic, int& k) {
    DualActiveSet& c = core;
    const double* a = pb.A.data() + i;
    const Eigen::Index stride = pb.A.outerStride();
    const RowRange range = row_range(pb.A, i);
    const int begin = range.begin, end = range.end;
    const double row_norm = std::sqrt(range.squared_norm);
    const int first_column = k;
    for (int side = 0; side < 2; ++side) {
      const double bound = side == 0 ? pb.lower(i) : pb.upper(i);
      if (!std::isfinite(bound)) continue;
      const double sign = side == 0 ? 1.0 : -1.0;
      double* column = &c.C(0, k);
      for (int j = begin; j < end; ++j) column[j] = sign * a[j * stride];
      c.bound_variable(k) = -1;
      c.first(k) = end > begin ? begin : 0;
      c.length(k) = end - begin;
      // The upper side's normal is the lower side's negated, but for a slack's +1.
      c.twin(k) = side == 1 && !elastic && std::isfinite(pb.lower(i)) ? k - 1 : -1;
      c.needs_slack(k) = elastic;
      c.slack_var(k) = -1;
      c.sibling(k) = -1;
      if (k > first_column) {
        c.sibling(k) = k - 1;
        c.sibling(k - 1) = k;
      }
      add_column(k, 2 * i + side, -sign * bound, std::max(row_norm, 1e-300),
                 elastic ? std::sqrt(row_norm * row_norm + 1.0) : row_norm);
    }
    // No bound s ≥ 0: a negative slack only tightens its row and costs ½ρs², so the elastic
    // problem's minimiser has s ≥ 0 without it, and the method need not add and drop it.
  }

  // Appends the columns of the rows that have a side now and had none at the last build (with a
  // slack each in the elastic problem); false if there are none.
  bool append_rows(const Problem& pb) {
    DualActiveSet& c = core;
    int k = c.p;
    const int before = k;
    for (int i = 0; i < sizes.rows; ++i) {
      if (built_row(i) || !has_side(pb, i)) continue;
      built_row(i) = 1;
      const int first_new = k;
      add_row(pb, i, built_elastic, k);
      for (int j = first_new; j < k; ++j) {
        c.candidate(j) = 1;
      }
    }
    c.p = k;
    return k > before;
  }

  static bool finite_row(const MatrixXd& A, int i) {
    const double* a = A.data() + i;
    double zero = 0.0;  // stays 0 unless an entry is infinite or NaN
    for (Eigen::Index j = 0; j < A.cols(); ++j) zero += a[j * A.outerStride()] * 0.0;
    return zero == 0.0;
  }

  static bool has_side(const Problem& pb, int i) { return pb.lower(i) > -kInf || pb.upper(i) < kInf; }

  bool valid_row(const Problem& pb, int i) const {
    if (std::isnan(pb.lower(i)) || std::isnan(pb.upper(i)) || pb.lower(i) == kInf || pb.upper(i) == -kInf) return false;
    return !has_side(pb, i) || finite_row(pb.A, i);  // a row without sides is not read
  }

  bool valid(const Problem& pb) const {
    if (!pb.H.allFinite() || !pb.g.allFinite() || !pb.A_eq.allFinite() || !pb.b_eq.allFinite()) return false;
    for (int i = 0; i < sizes.rows; ++i) {
      if (!valid_row(pb, i)) return false;
    }
    for (int j = 0; j < sizes.variables; ++j) {
      if (std::isnan(pb.x_lower(j)) || std::isnan(pb.x_upper(j)) || pb.x_lower(j) > pb.x_upper(j)) return false;
    }
    return true;
  }

  // The rows added since the last build, the only data solve_with_added_rows lets change.
  bool valid_added_rows(const Problem& pb) const {
    for (int i = 0; i < sizes.rows; ++i) {
      if (!built_row(i) && !valid_row(pb, i)) return false;
    }
    return true;
  }

  void evaluate(const Problem& pb) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    result.objective = settings.evaluate ? objective(pb, result.x) : nan;
    result.violation = settings.evaluate ? violation(pb, result.x) : nan;
  }

  enum class Mode { full, elastic_only, added_rows };

  const Result& solve(const Problem& pb, const MatrixXd* factor, Mode mode = Mode::full) {
    const Sizes s = pb.sizes();
    if (s.variables != sizes.variables || s.equalities != sizes.equalities || s.rows != sizes.rows ||
        pb.H.rows() != s.variables || pb.H.cols() != s.variables || pb.A_eq.rows() != s.equalities ||
        pb.A_eq.cols() != s.variables || pb.A.rows() != s.rows || pb.A.cols() != s.variables ||
        pb.upper.size() != s.rows || pb.x_lower.size() != s.variables || pb.x_upper.size() != s.variables)
      throw Error("qp: the problem's sizes differ from the solver's (" + std::to_string(sizes.variables) +
                  " variables, " + std::to_string(sizes.equalities) + " equalities, " + std::to_string(sizes.rows) +
                  " rows)");
    if (factor && (factor->rows() != s.variables || factor->cols() != s.variables))
      throw Error("qp: the given factor of H's inverse must be " + std::to_string(s.variables) + " x " +
                  std::to_string(s.variables) + " (got " + std::to_string(factor->rows()) + " x " +
                  std::to_string(factor->cols()) + ")");
    result.iterations = 0;
    // Rows added to a solution of a reused set: reused again, from that solution's active set.
    const bool reusable = mode == Mode::full || (mode == Mode::added_rows && !resumable);
    result.reused = reusable && factor && reuse_solve(pb, *factor, mode == Mode::added_rows);
    if (result.reused) {
      result.status = Status::optimal;
      resumable = false;  // the core holds no factorisation of it: rows added start again
      evaluate(pb);
      return result;
    }
    reuse_ready = false;
    result.active = 0;
    core.given_factor = factor;
    core.given_n = s.variables;
    const bool resume = mode == Mode::added_rows && resumable;
    resumable = false;
    if (resume ? !valid_added_rows(pb) : (!valid(pb) || (factor && !factor->allFinite()))) {
      result.x.setZero();
      result.status = Status::invalid;
      result.objective = 0.0;
      result.violation = kInf;
      return result;
    }
    using Outcome = DualActiveSet::Outcome;
    Outcome outcome = Outcome::infeasible;
    bool elastic = false;
    if (resume) {
      // The last solution is dual feasible for the problem with more rows: the dual steps go on
      // from it (only the new columns can be violated).
      elastic = built_elastic;
      outcome = append_rows(pb) ? core.iterate(settings.max_iterations, result.iterations) : Outcome::solved;
    } else if (mode != Mode::elastic_only) {
      build(pb, false);
      outcome = core.solve(settings.max_iterations, result.iterations);
    }
    if (!elastic && outcome == Outcome::infeasible) {
      // The elastic problem's solution keeps most of what made the rows infeasible active: it
      // starts from the minimiser on those (the first phase's active set and the column it could
      // not add), and adds them first where they are dropped.
      for (int i = core.equalities_active; mode != Mode::elastic_only && i <= core.iq; ++i) {
        const int id = core.id(core.active(i));
        if (id >= 0) phase_one(id) = 1;
      }
      elastic_pass = true;
      build(pb, true);
      elastic_pass = false;
      int count = 0;
      for (int k = 0; k < core.p; ++k) {
        if (core.id(k) >= 0 && phase_one(core.id(k))) start_columns(count++) = k;
      }
      phase_one.setZero();
      outcome = count > 0 ? core.solve_from(start_columns.data(), count, settings.max_iterations, result.iterations)
                          : core.solve(settings.max_iterations, result.iterations);
      elastic = true;
    }
    Status status = elastic ? Status::least_violation : Status::optimal;
    resumable = outcome == Outcome::solved && core.factored;
    switch (outcome) {
      case Outcome::solved: break;
      case Outcome::infeasible:
      case Outcome::inconsistent_equalities: status = Status::infeasible; break;
      case Outcome::iteration_limit: status = Status::max_iterations; break;
      case Outcome::not_positive_definite: status = Status::invalid; break;
    }
    result.status = status;
    if (status == Status::invalid) core.x.setZero();
    result.x = core.x.head(sizes.variables);
    was_active.setZero();
    for (int i = core.equalities_active; i < core.iq; ++i) {
      const int id = core.id(core.active(i));
      if (id == kNotReported) continue;
      was_active(id) = 1;
      active_ids(result.active++) = id;
    }
    reuse_ready = status == Status::optimal;
    evaluate(pb);
    return result;
  }
};

Solver::Solver(const Sizes& sizes, const Settings& settings)
    : impl_(std::make_unique<Impl>(checked_sizes(sizes), settings)) {}
Solver::~Solver() = default;
Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;
Solver::Solver(const Solver& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
Solver& Solver::operator=(const Solver& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}

const Result& Solver::solve(const Problem& problem) { return impl_->solve(problem, nullptr); }
const Result& Solver::solve(const Problem& problem, const MatrixXd& inverse_factor) {
  return impl_->solve(problem, &inverse_factor);
}
const Result& Solver::solve_least_violation(const Problem& problem, const MatrixXd* inverse_factor) {
  return impl_->solve(problem, inverse_factor, Impl::Mode::elastic_only);
}
const Result& Solver::solve_with_added_rows(const Problem& problem, const MatrixXd* inverse_factor) {
  return impl_->solve(problem, inverse_factor, Impl::Mode::added_rows);
}
const Result& Solver::result() const { return impl_->result; }
const Sizes& Solver::sizes() const { return impl_->sizes; }
const Settings& Solver::settings() const { return impl_->settings; }
void Solver::forget_active_set() {
  impl_->was_active.setZero();
  impl_->resumable = false;
  impl_->reuse_ready = false;
}
const int* Solver::active_set() const { return impl_->active_ids.data(); }

}  // namespace reldyn::qp
