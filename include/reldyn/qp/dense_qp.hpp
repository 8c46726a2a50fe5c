/// @file
/// A dense, strictly convex quadratic program solved by the Goldfarb–Idnani dual active-set
/// method (docs/constraints.md#the-solver):
///
///   min ½ xᵀHx + gᵀx   s.t.   A_eq x = b_eq,   lower ≤ A x ≤ upper,   x_lower ≤ x ≤ x_upper,
///
/// H positive definite; a side at ±infinity is absent. Sized once (Solver's constructor), then
/// solve() does not allocate. Each solve starts from the unconstrained minimum and adds violated
/// constraints, taking first those that were active in the previous solve (the warm start), with
/// a bounded number of iterations. When the inequality rows cannot all hold, the result is the
/// least-violation solution: the minimiser of the elastic problem
///
///   min ½ xᵀHx + gᵀx + ½ ρ ‖s‖²   s.t.   A_eq x = b_eq,   lower − s ≤ A x ≤ upper + s,   s ≥ 0,
///                                        x_lower ≤ x ≤ x_upper,
///
/// ρ = Settings::elastic_weight × mean(diag H): equality rows and bounds stay hard, general rows
/// give way, least in the 2-norm. That phase starts from the minimiser on the constraints the first
/// phase had active when it found the rows infeasible (those with a negative multiplier there
/// dropped). Status says which solution x is.
///
/// With g = 0, no equalities and x = 0 violating nothing, x = 0 is returned without factorising H
/// (the controller's cycles with no limit active); H is then checked only for a positive diagonal.
/// A caller that knows a factor of H⁻¹ (any F with F Fᵀ = H⁻¹) can give it to solve(): H is then
/// not factorised at all, only read for the result's objective.
///
/// With a given factor, a solve first reuses the last optimal solution's active set (a sequence
/// of nearby problems, as the controller's cycles are): the minimiser with those constraints held
/// as equalities, from the factor and the Cholesky factor of their Gram matrix, with constraints
/// whose multiplier is negative dropped and the most violated one added, a few times. Where no
/// constraint is violated and no multiplier negative, that point satisfies the problem's
/// optimality conditions, and so is its solution (the problem is strictly convex): it is returned
/// with no dual step (Result::reused). Otherwise the dual method solves the problem as above.
///
/// Eigen only (no reldyn_core dependency beyond reldyn/core/error.hpp).
#pragma once

#include <Eigen/Core>
#include <memory>

namespace reldyn::qp {

/// Numbers of variables, equality rows and general (two-sided) inequality rows.
struct Sizes {
  int variables = 0;
  int equalities = 0;
  int rows = 0;
};

struct Settings {
  /// Iterations (constraints added or dropped) per solve, elastic phase included; 0 = 3 × (variables + 2 × rows) + 10.
  int max_iterations = 0;
  /// A constraint counts as violated below −tolerance × (1 + |bound|), per unit norm of its row.
  double tolerance = 1e-10;
  /// ρ of the least-violation phase, relative to the mean diagonal of H.
  double elastic_weight = 1e6;
  /// With a caller-given factor, try the last optimal solution's active set first (above).
  bool reuse_active_set = true;
  /// Compute Result::objective and Result::violation after each solve (false: both NaN, for a
  /// caller that does not read them; qp::objective() and qp::violation() give them on request).
  bool evaluate = true;
};

enum class Status {
  optimal,          ///< x solves the problem
  least_violation,  ///< the rows were infeasible: x solves the elastic problem
  infeasible,       ///< even the equalities and bounds cannot hold together (x: last iterate)
  max_iterations,   ///< stopped at Settings::max_iterations (x: last iterate, not necessarily feasible)
  invalid,          ///< H not positive definite, a bound pair crossed, or a non-finite input (x = 0; a row with both sides infinite is not read)
};

/// Name of a status ("optimal", ...), for logs and errors.
const char* status_name(Status status);

struct Problem;
/// ½ xᵀHx + gᵀx (H's lower triangle).
double objective(const Problem& problem, const Eigen::VectorXd& x);
/// The largest violation of any row, bound or equality at x (0 if none).
double violation(const Problem& problem, const Eigen::VectorXd& x);

/// The problem data, sized by the constructor (caller fills them; sides at ±infinity are absent).
struct Problem {
  explicit Problem(const Sizes& sizes);
  Sizes sizes() const;

  Eigen::MatrixXd H;               ///< variables × variables, positive definite (upper triangle not read)
  Eigen::VectorXd g;
  Eigen::MatrixXd A_eq;            ///< equalities × variables
  Eigen::VectorXd b_eq;
  Eigen::MatrixXd A;               ///< rows × variables
  Eigen::VectorXd lower, upper;    ///< per row; default −inf, +inf
  Eigen::VectorXd x_lower, x_upper;  ///< per variable; default −inf, +inf
};

struct Result {
  Eigen::VectorXd x;
  Status status = Status::invalid;
  int iterations = 0;        ///< constraints added or dropped, both phases
  int active = 0;            ///< active inequality sides (rows and bounds) at x
  double objective = 0.0;    ///< ½ xᵀHx + gᵀx (without the elastic term; NaN unless Settings::evaluate)
  double violation = 0.0;    ///< largest violation of any row, bound or equality at x (NaN unless Settings::evaluate)
  bool reused = false;       ///< the last solution's active set, reused, solved it (Settings::reuse_active_set)
};

/// The one-sided constraints the method works with: row i's lower side is 2i, its upper side
/// 2i + 1; bound j's lower side is 2 × rows + 2j, its upper side 2 × rows + 2j + 1.
class Solver {
 public:
  explicit Solver(const Sizes& sizes, const Settings& settings = {});
  ~Solver();
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;
  Solver(const Solver& other);  ///< a copy, warm start included
  Solver& operator=(const Solver& other);

  /// Solves; the problem must have this solver's sizes (throws reldyn::Error otherwise, the one
  /// check that can throw). Allocation-free.
  const Result& solve(const Problem& problem);
  /// The same with a caller-given factor: `inverse_factor` (variables × variables) is any F with
  /// F Fᵀ = H⁻¹ (e.g. L⁻ᵀ for H = L Lᵀ), which the method starts from instead of factorising H.
  /// It must be the problem's H's (not checked beyond its size and finiteness: a wrong factor
  /// solves another problem); a size mismatch throws reldyn::Error. Allocation-free.
  const Result& solve(const Problem& problem, const Eigen::MatrixXd& inverse_factor);
  /// Solves the elastic problem directly (status least_violation), without first trying the
  /// rows as hard constraints: for a caller who knows they are infeasible, e.g. rows added to a
  /// problem whose last solve was least_violation (a superset of infeasible rows is infeasible),
  /// where it gives what solve() would. inverse_factor: as above, or null. Allocation-free.
  const Result& solve_least_violation(const Problem& problem, const Eigen::MatrixXd* inverse_factor = nullptr);
  /// The last solve's problem with rows added: rows whose sides were both infinite there have a
  /// side now, nothing else changed (not checked: another change solves another problem). The
  /// last solution is dual feasible for it, so the method goes on from there (the last solve's
  /// phase: an added row gets a slack in the elastic problem) instead of starting again; the rows
  /// turning the problem infeasible lead to the elastic problem as in solve(). A full solve where
  /// the last one did not end at a solution or took the x = 0 shortcut. result().iterations: this
  /// call's. inverse_factor: as above, or null. Allocation-free.
  const Result& solve_with_added_rows(const Problem& problem, const Eigen::MatrixXd* inverse_factor = nullptr);
  const Result& result() const;
  const Sizes& sizes() const;
  const Settings& settings() const;

  /// The next solve starts without a warm start.
  void forget_active_set();
  /// The one-sided constraints active at the last solution (ids above), count = result().active.
  const int* active_set() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reldyn::qp
