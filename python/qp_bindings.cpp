// reldyn.solve_qp: the controller's dense QP solver (reldyn/qp/dense_qp.hpp) on one problem, so
// that Python can check it against another solver (tests/qp) and users can try it.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <limits>
#include <optional>

#include "bindings.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/qp/dense_qp.hpp"

namespace py = pybind11;

namespace reldyn::python {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

template <class T>
T or_default(const std::optional<T>& value, const T& fallback) {
  return value ? *value : fallback;
}

void check_shape(const char* what, Eigen::Index rows, Eigen::Index cols, Eigen::Index want_rows, Eigen::Index want_cols) {
  if (rows != want_rows || cols != want_cols)
    throw Error(std::string("solve_qp: ") + what + " must be " + std::to_string(want_rows) + " x " +
                std::to_string(want_cols) + ", got " + std::to_string(rows) + " x " + std::to_string(cols));
}

py::dict solve(const MatrixXd& H, const VectorXd& g, const std::optional<MatrixXd>& A_eq,
               const std::optional<VectorXd>& b_eq, const std::optional<MatrixXd>& A,
               const std::optional<VectorXd>& lower, const std::optional<VectorXd>& upper,
               const std::optional<VectorXd>& x_lower, const std::optional<VectorXd>& x_upper, double elastic_weight,
               int max_iterations, int repeat, const std::optional<MatrixXd>& inverse_factor) {
  const int n = static_cast<int>(g.size());
  const int me = A_eq ? static_cast<int>(A_eq->rows()) : 0;
  const int m = A ? static_cast<int>(A->rows()) : 0;
  constexpr double inf = std::numeric_limits<double>::infinity();
  qp::Problem p(qp::Sizes{n, me, m});
  check_shape("H", H.rows(), H.cols(), n, n);
  p.H = H;
  p.g = g;
  if (A_eq) {
    check_shape("A_eq", A_eq->rows(), A_eq->cols(), me, n);
    p.A_eq = *A_eq;
    const VectorXd b = or_default(b_eq, VectorXd(VectorXd::Zero(me)));
    check_shape("b_eq", b.size(), 1, me, 1);
    p.b_eq = b;
  }
  if (A) {
    check_shape("A", A->rows(), A->cols(), m, n);
    p.A = *A;
    p.lower = or_default(lower, VectorXd(VectorXd::Constant(m, -inf)));
    p.upper = or_default(upper, VectorXd(VectorXd::Constant(m, inf)));
    check_shape("lower", p.lower.size(), 1, m, 1);
    check_shape("upper", p.upper.size(), 1, m, 1);
  }
  p.x_lower = or_default(x_lower, VectorXd(VectorXd::Constant(n, -inf)));
  p.x_upper = or_default(x_upper, VectorXd(VectorXd::Constant(n, inf)));
  check_shape("x_lower", p.x_lower.size(), 1, n, 1);
  check_shape("x_upper", p.x_upper.size(), 1, n, 1);
  if (inverse_factor) check_shape("inverse_factor", inverse_factor->rows(), inverse_factor->cols(), n, n);
  qp::Settings settings;
  settings.elastic_weight = elastic_weight;
  settings.max_iterations = max_iterations;
  qp::Solver solver(qp::Sizes{n, me, m}, settings);
  std::vector<int> iterations;
  std::vector<bool> reused;
  for (int k = 0; k < std::max(repeat, 1); ++k) {
    const qp::Result& r = inverse_factor ? solver.solve(p, *inverse_factor) : solver.solve(p);
    iterations.push_back(r.iterations);
    reused.push_back(r.reused);
  }
  const qp::Result& r = solver.result();
  py::dict out;
  out["x"] = r.x;
  out["status"] = qp::status_name(r.status);
  out["iterations"] = iterations;
  out["reused"] = reused;
  out["active"] = std::vector<int>(solver.active_set(), solver.active_set() + r.active);
  out["objective"] = r.objective;
  out["violation"] = r.violation;
  return out;
}

}  // namespace

void bind_qp(py::module_& m) {
  m.def("solve_qp", &solve, py::arg("H"), py::arg("g"), py::kw_only(), py::arg("A_eq") = py::none(),
        py::arg("b_eq") = py::none(), py::arg("A") = py::none(), py::arg("lower") = py::none(),
        py::arg("upper") = py::none(), py::arg("x_lower") = py::none(), py::arg("x_upper") = py::none(),
        py::arg("elastic_weight") = qp::Settings{}.elastic_weight, py::arg("max_iterations") = 0,
        py::arg("repeat") = 1, py::arg("inverse_factor") = py::none(),
        R"(Solves min ½xᵀHx + gᵀx s.t. A_eq x = b_eq, lower ≤ A x ≤ upper, x_lower ≤ x ≤ x_upper with the
controller's dense Goldfarb–Idnani solver (docs/constraints.md). Missing sides are ±inf. repeat > 1
solves the same problem again, each time from the last solution's active set (iterations and
reused list each solve's dual steps and whether that set, reused, solved it).
inverse_factor: any F with F Fᵀ = H⁻¹, which the solver then starts from instead of factorising H;
only with it is the last active set reused outright (without it, it orders the constraints' adds).
Returns {x, status, iterations, reused, active (one-sided ids), objective, violation}; status is
"optimal", "least_violation" (rows infeasible: the elastic problem's minimiser, weight
elastic_weight × mean diag H), "infeasible", "max_iterations" or "invalid".)");
}

}  // namespace reldyn::python
