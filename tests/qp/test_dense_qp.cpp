// The dense QP solver's paths against each other (its comparison with cvxopt is
// tests/qp/test_qp_cvxopt.py): the least-violation phase started from the first phase's active set
// (solve()) against the same phase started from the unconstrained minimum (solve_least_violation()).
#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "reldyn/qp/dense_qp.hpp"

namespace reldyn::qp {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Random {
  explicit Random(unsigned seed) : rng(seed) {}
  std::mt19937 rng;
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(rng); }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }
  VectorXd normal(int n) { return VectorXd::NullaryExpr(n, [this] { return normal(); }); }
  MatrixXd normal(int r, int c) { return MatrixXd::NullaryExpr(r, c, [this] { return normal(); }); }
};

// A problem around x0 (rows one- and two-sided, half the variables bounded, some equalities)
// whose unconstrained minimum lies away from it, made infeasible by contradicting rows: a row's
// sides crossed, a row and its negation asking opposite things, and duplicates of those.
Problem infeasible_problem(Random& r) {
  const int n = r.integer(4, 20);
  const int m = r.integer(n / 2 + 4, 3 * n);
  const int me = r.integer(0, n / 3);
  Problem p(Sizes{n, me, m});
  const MatrixXd B = r.normal(n, n);
  p.H = B * B.transpose() + n * MatrixXd::Identity(n, n);
  const VectorXd x0 = r.normal(n);
  p.g = -p.H * (x0 + 2.0 * r.normal(n));
  p.A = r.normal(m, n);
  for (int i = 0; i < m; ++i) {
    const double at = p.A.row(i).dot(x0);
    const int kind = r.integer(0, 2);
    if (kind != 1) p.lower(i) = at - r.uniform(0.0, 0.5);
    if (kind != 2) p.upper(i) = at + r.uniform(0.0, 0.5);
  }
  for (int j = 0; j < n; ++j) {
    // Wide enough that the equalities and bounds hold together (the elastic problem keeps them hard).
    if (r.uniform(0.0, 1.0) < 0.5) p.x_lower(j) = x0(j) - r.uniform(0.5, 1.5);
    if (r.uniform(0.0, 1.0) < 0.5) p.x_upper(j) = x0(j) + r.uniform(0.5, 1.5);
  }
  p.A_eq = r.normal(me, n);
  p.b_eq = p.A_eq * x0;
  p.lower(0) = p.A.row(0).dot(x0) + r.uniform(0.1, 0.5);
  p.upper(0) = kInf;
  p.A.row(1) = -p.A.row(0);
  p.lower(1) = -kInf;
  p.upper(1) = -p.lower(0) - r.uniform(0.1, 0.5);
  p.lower(2) = p.A.row(2).dot(x0) + 0.5;
  p.upper(2) = p.lower(2) - r.uniform(0.1, 0.5);
  p.A.row(3) = 2.0 * p.A.row(0);  // a scaled duplicate of a contradicting row
  p.lower(3) = 2.0 * p.lower(0);
  p.upper(3) = kInf;
  return p;
}

// Some F with F Fᵀ = H⁻¹ that is not triangular.
MatrixXd inverse_factor(const MatrixXd& H, Random& r) {
  const MatrixXd L_inverse_t = H.llt().matrixL().solve(MatrixXd::Identity(H.rows(), H.cols())).transpose();
  const Eigen::HouseholderQR<MatrixXd> qr(r.normal(H.rows(), H.cols()));
  return L_inverse_t * qr.householderQ() * MatrixXd::Identity(H.rows(), H.cols());
}

void expect_same(const Result& hot, const Result& cold, double tolerance, int seed) {
  ASSERT_EQ(hot.status, Status::least_violation) << "seed " << seed;
  ASSERT_EQ(cold.status, Status::least_violation) << "seed " << seed;
  const double scale = std::max(1.0, cold.x.cwiseAbs().maxCoeff());
  EXPECT_LE((hot.x - cold.x).cwiseAbs().maxCoeff(), tolerance * scale) << "seed " << seed;
  EXPECT_NEAR(hot.objective, cold.objective, tolerance * std::max(1.0, std::abs(cold.objective))) << "seed " << seed;
  EXPECT_NEAR(hot.violation, cold.violation, tolerance * std::max(1.0, cold.violation)) << "seed " << seed;
}

// The first phase finds the rows infeasible and hands its active set to the least-violation
// phase, which starts from the minimiser on it: the same solution as the least-violation phase
// alone, from the unconstrained minimum, on the least-violation problems of 1e2 and 1e3 (well
// conditioned: the solution is defined to well below the tolerance), with and without a given
// factor of H⁻¹. Many problems: in a few percent the first phase's set has a negative multiplier in
// the least-violation problem, which the start must drop (the dual steps do not always recover from it).
TEST(DenseQp, LeastViolationHotStartEqualsColdStart) {
  constexpr int kProblems = 1000;
  int hot_iterations = 0, cold_iterations = 0;
  for (int seed = 0; seed < kProblems; ++seed) {
    Random r(1000 + seed);
    const Problem p = infeasible_problem(r);
    Settings settings;
    settings.elastic_weight = seed % 2 ? 1e2 : 1e3;
    Solver hot(p.sizes(), settings), cold(p.sizes(), settings);
    const Result& h = hot.solve(p);
    const Result& c = cold.solve_least_violation(p);
    expect_same(h, c, 1e-8, seed);
    hot_iterations += h.iterations;
    cold_iterations += c.iterations;
    const MatrixXd F = inverse_factor(p.H, r);
    expect_same(hot.solve(p, F), cold.solve_least_violation(p, &F), 1e-8, seed);
  }
  std::printf("iterations over %d problems: %d (first phase and the hot-started least-violation phase), %d (the least-violation phase alone)\n",
              kProblems, hot_iterations, cold_iterations);
}

// A sequence of nearby problems, as the controller's cycles are, each solved by a solver that
// reuses the last active set and by one that forgets it before each solve: the same status and
// solution. The unconstrained minimum drifts through the rows and bounds, so that constraints
// enter and leave the active set; a row is a scaled duplicate of another (dependent normals);
// now and then a row's sides cross (infeasible: least violation), a bound or the factor is NaN
// (invalid).
// Every other step its last two rows come without sides and are added after the solve
// (solve_with_added_rows, which reuses a reused solution's set again), against a fresh solve of
// the whole problem.
TEST(DenseQp, ReusedActiveSetEqualsAFreshSolve) {
  int solves = 0, reused = 0, set_changes = 0, added = 0, added_reused = 0;
  for (int seed = 0; seed < 40; ++seed) {
    Random r(5000 + seed);
    const int n = r.integer(4, 16), m = r.integer(n, 3 * n);
    const MatrixXd B = r.normal(n, n), A0 = r.normal(m, n), dA = r.normal(m, n);
    const VectorXd centre = r.normal(n), start = r.normal(n), drift = r.normal(n);
    Problem p(Sizes{n, 0, m});
    Solver reusing(p.sizes()), fresh(p.sizes());
    int last_active = -1;
    for (int step = 0; step < 60; ++step) {
      const double t = 0.05 * step;
      p.H = B * B.transpose() + (n + std::sin(t)) * MatrixXd::Identity(n, n);
      p.g = -p.H * (start + t * drift);
      p.A = A0 + 0.1 * std::sin(t) * dA;
      p.A.row(m - 1) = 2.0 * p.A.row(0);
      for (int i = 0; i < m; ++i) {
        const double at = p.A.row(i).dot(centre), half = i % 3 == 0 ? kInf : 1.0 + 0.2 * (i % 4);
        p.lower(i) = at - half;
        p.upper(i) = i % 2 ? at + half : kInf;
      }
      for (int j = 0; j < n; j += 2) {
        p.x_lower(j) = centre(j) - 1.5;
        p.x_upper(j) = centre(j) + 1.5;
      }
      if (step % 20 == 13) p.upper(1) = p.lower(1) - 0.5;  // crossed: infeasible
      if (step == 37) p.x_lower(0) = std::numeric_limits<double>::quiet_NaN();
      MatrixXd F = inverse_factor(p.H, r);
      if (step == 44 || step == 45) F(0, 0) = std::numeric_limits<double>::quiet_NaN();  // invalid, reused or not
      fresh.forget_active_set();
      if (step % 2 == 1) {  // the last two rows added after a solve without them
        const Problem whole = p;
        p.lower.tail(2).setConstant(-kInf);
        p.upper.tail(2).setConstant(kInf);
        reusing.solve(p, F);
        p = whole;
        const Result& a = reusing.solve_with_added_rows(p, &F);
        const Result& b = fresh.solve(p, F);
        ASSERT_EQ(a.status, b.status) << "seed " << seed << ", step " << step << " (rows added)";
        EXPECT_LE((a.x - b.x).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, b.x.cwiseAbs().maxCoeff()))
            << "seed " << seed << ", step " << step << " (rows added)";
        ++added;
        added_reused += a.reused;
        continue;
      }
      const Result& a = reusing.solve(p, F);
      const Result& b = fresh.solve(p, F);
      ASSERT_EQ(a.status, b.status) << "seed " << seed << ", step " << step;
      EXPECT_FALSE(b.reused);
      const double scale = std::max(1.0, b.x.cwiseAbs().maxCoeff());
      EXPECT_LE((a.x - b.x).cwiseAbs().maxCoeff(), 1e-8 * scale) << "seed " << seed << ", step " << step;
      EXPECT_EQ(a.active, b.active) << "seed " << seed << ", step " << step;
      if (a.reused) {
        EXPECT_EQ(a.status, Status::optimal);
        EXPECT_NEAR(a.objective, b.objective, 1e-9 * std::max(1.0, std::abs(b.objective)));
        EXPECT_LE(a.violation, 1e-8 * scale);
      }
      ++solves;
      reused += a.reused;
      set_changes += last_active >= 0 && b.active != last_active;
      last_active = b.active;
    }
  }
  std::printf("%d solves: %d of them reused the last active set (its size changed %d times); %d with rows added "
              "after a solve: %d of them reused its set\n", solves, reused, set_changes, added, added_reused);
  EXPECT_GE(reused, solves / 3) << "the sequence is meant to reuse its sets mostly";
  EXPECT_GE(set_changes, solves / 20) << "and to change them now and then";
  EXPECT_GE(added_reused, added / 3);
}

// Settings::evaluate off: NaN in the result, the same figures on request.
TEST(DenseQp, ObjectiveAndViolationOnRequest) {
  Random r(77);
  const Problem p = infeasible_problem(r);
  Settings quiet;
  quiet.evaluate = false;
  Solver with(p.sizes()), without(p.sizes(), quiet);
  const Result& a = with.solve(p);
  const Result& b = without.solve(p);
  EXPECT_TRUE(std::isnan(b.objective) && std::isnan(b.violation));
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(objective(p, b.x), a.objective);
  EXPECT_EQ(violation(p, b.x), a.violation);
}

}  // namespace
}  // namespace reldyn::qp
