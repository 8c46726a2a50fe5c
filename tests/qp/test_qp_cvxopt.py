"""reldyn.solve_qp (the controller's Goldfarb–Idnani solver) against cvxopt.solvers.qp (Debian's
python3-cvxopt, an interior-point method): random strictly convex problems with mixed active sets,
degenerate constraint sets and infeasible ones, to 1e-6 in the solution and the objective."""
import numpy as np
import pytest

cvxopt = pytest.importorskip("cvxopt")
from cvxopt import matrix, solvers  # noqa: E402

import reldyn  # noqa: E402

solvers.options.update(show_progress=False, abstol=1e-11, reltol=1e-11, feastol=1e-11, maxiters=200)
TOL = 1e-6


def reference(H, g, A_eq=None, b_eq=None, A=None, lower=None, upper=None, x_lower=None, x_upper=None):
    """cvxopt on the same problem: each finite side becomes a row of G x <= h."""
    n = len(g)
    G, h = [], []
    for M, lo, up in ((A, lower, upper), (np.eye(n), x_lower, x_upper)):
        if M is None:
            continue
        for i in range(M.shape[0]):
            if lo is not None and np.isfinite(lo[i]):
                G.append(-M[i]), h.append(-lo[i])
            if up is not None and np.isfinite(up[i]):
                G.append(M[i]), h.append(up[i])
    args = [matrix(H), matrix(g)]
    args += [matrix(np.array(G)), matrix(np.array(h))] if G else [None, None]
    if A_eq is not None and len(A_eq):
        args += [matrix(A_eq), matrix(b_eq)]
    sol = solvers.qp(*args)
    # "unknown": stopped short of the (tight) tolerances; its iterate counts if it is that close.
    gap = min(abs(sol["gap"]), abs(sol["relative gap"] or np.inf))
    close = sol["primal infeasibility"] < 1e-9 and sol["dual infeasibility"] < 1e-8 and gap < 1e-8
    assert sol["status"] == "optimal" or close, (sol["status"], sol["primal infeasibility"], sol["gap"])
    x = np.array(sol["x"]).ravel()
    return x, 0.5 * x @ H @ x + g @ x


def random_pd(rng, n, condition=1e3):
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return Q @ np.diag(np.logspace(0, np.log10(condition), n)) @ Q.T


def check(ours, x_ref, f_ref, status="optimal"):
    assert ours["status"] == status
    np.testing.assert_allclose(ours["x"], x_ref, atol=TOL, rtol=0)
    assert abs(ours["objective"] - f_ref) <= TOL * max(1.0, abs(f_ref))


def random_problem(rng, n, m, me, offset=2.0):
    """A feasible problem around x0 whose unconstrained minimum lies `offset` away: rows active."""
    H = random_pd(rng, n)
    x0 = rng.standard_normal(n)
    g = -H @ (x0 + offset * rng.standard_normal(n))
    A = rng.standard_normal((m, n))
    ax0 = A @ x0
    lower = ax0 - rng.uniform(0.0, 0.5, m)
    upper = ax0 + rng.uniform(0.0, 0.5, m)
    kind = rng.integers(0, 3, m)  # one-sided rows too
    lower[kind == 1] = -np.inf
    upper[kind == 2] = np.inf
    x_lower = np.where(rng.random(n) < 0.5, x0 - rng.uniform(0.0, 1.0, n), -np.inf)
    x_upper = np.where(rng.random(n) < 0.5, x0 + rng.uniform(0.0, 1.0, n), np.inf)
    A_eq = rng.standard_normal((me, n))
    return dict(H=H, g=g, A_eq=A_eq, b_eq=A_eq @ x0, A=A, lower=lower, upper=upper, x_lower=x_lower, x_upper=x_upper)


@pytest.mark.parametrize("seed", range(40))
def test_random(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 21))
    p = random_problem(rng, n, m=int(rng.integers(0, 3 * n)), me=int(rng.integers(0, n // 2 + 1)))
    ours = reldyn.solve_qp(**p)
    check(ours, *reference(**p))
    assert ours["violation"] < 1e-9
    # The same from a caller-given factor of H⁻¹ (not triangular: L⁻ᵀ times an orthogonal matrix).
    given = reldyn.solve_qp(**p, inverse_factor=inverse_factor(rng, p["H"]))
    check(given, *reference(**p))
    assert given["violation"] < 1e-9


def inverse_factor(rng, H):
    """Some F with F Fᵀ = H⁻¹, not the solver's own triangular one."""
    Q, _ = np.linalg.qr(rng.standard_normal(H.shape))
    return np.linalg.inv(np.linalg.cholesky(H)).T @ Q


def test_mixed_active_sets_are_exercised():
    counts = [len(reldyn.solve_qp(**random_problem(np.random.default_rng(s), 14, 40, 0, offset))["active"])
              for s, offset in enumerate(np.linspace(0.02, 2.0, 20))]
    assert min(counts) >= 1 and max(counts) >= 6 and len(set(counts)) >= 4, counts


def test_warm_start_same_solution_fewer_iterations():
    rng = np.random.default_rng(7)
    p = random_problem(rng, 14, 40, 0)
    once = reldyn.solve_qp(**p)
    twice = reldyn.solve_qp(**p, repeat=2)
    np.testing.assert_allclose(twice["x"], once["x"], atol=1e-12)
    assert len(once["active"]) >= 3
    assert twice["iterations"][1] <= twice["iterations"][0]
    assert twice["reused"] == [False, False]  # without a factor the last set only orders the adds


def test_a_given_factor_reuses_the_last_active_set():
    rng = np.random.default_rng(7)
    p = random_problem(rng, 14, 40, 0)
    once = reldyn.solve_qp(**p)
    twice = reldyn.solve_qp(**p, repeat=2, inverse_factor=inverse_factor(rng, p["H"]))
    assert once["status"] == twice["status"] == "optimal" and len(once["active"]) >= 3
    assert twice["reused"] == [False, True] and twice["iterations"][1] == 0
    np.testing.assert_allclose(twice["x"], once["x"], atol=1e-9)
    assert sorted(twice["active"]) == sorted(once["active"])


def test_duplicate_and_dependent_rows():
    rng = np.random.default_rng(11)
    for _ in range(10):
        p = random_problem(rng, 8, 10, 0)
        A, lo, up = p["A"], p["lower"], p["upper"]
        # A row twice, a row as the sum of two others with the bounds summed (active together),
        # and a scaled copy.
        extra = np.vstack([A[0], A[1] + A[2], 3.0 * A[3]])
        extra_lo = np.array([lo[0], lo[1] + lo[2], 3.0 * lo[3]])
        extra_up = np.array([up[0], up[1] + up[2], 3.0 * up[3]])
        p.update(A=np.vstack([A, extra]), lower=np.concatenate([lo, extra_lo]), upper=np.concatenate([up, extra_up]))
        check(reldyn.solve_qp(**p), *reference(**p))


def test_duplicate_equalities():
    rng = np.random.default_rng(12)
    p = random_problem(rng, 6, 8, 2)
    ref = reference(**p)
    # cvxopt needs full-rank equalities; ours takes a consistent repeated one.
    dup = dict(p, A_eq=np.vstack([p["A_eq"], 2.0 * p["A_eq"][0]]), b_eq=np.append(p["b_eq"], 2.0 * p["b_eq"][0]))
    check(reldyn.solve_qp(**dup), *ref)
    bad = dict(dup, b_eq=np.append(p["b_eq"], 2.0 * p["b_eq"][0] + 1.0))
    assert reldyn.solve_qp(**bad)["status"] == "infeasible"


def elastic_reference(p, weight):
    """The least-violation problem written out for cvxopt: a slack s_i >= 0 per row."""
    n, m = len(p["g"]), p["A"].shape[0]
    rho = weight * np.mean(np.diag(p["H"]))
    H = np.block([[p["H"], np.zeros((n, m))], [np.zeros((m, n)), rho * np.eye(m)]])
    g = np.concatenate([p["g"], np.zeros(m)])
    # lower - s <= A x <= upper + s  as two row sets on [x; s].
    A2 = np.vstack([np.hstack([p["A"], np.eye(m)]), np.hstack([p["A"], -np.eye(m)])])
    lo2 = np.concatenate([p["lower"], np.full(m, -np.inf)])
    up2 = np.concatenate([np.full(m, np.inf), p["upper"]])
    x_lo = np.concatenate([p["x_lower"], np.zeros(m)])
    x_up = np.concatenate([p["x_upper"], np.full(m, np.inf)])
    x, _ = reference(H, g, A=A2, lower=lo2, upper=up2, x_lower=x_lo, x_upper=x_up)
    x = x[:n]
    return x, 0.5 * x @ p["H"] @ x + p["g"] @ x


@pytest.mark.parametrize("weight", [1e2, 1e3])
@pytest.mark.parametrize("seed", range(8))
def test_infeasible_rows_give_the_least_violation(seed, weight):
    rng = np.random.default_rng(100 + seed)
    p = random_problem(rng, 10, 12, 0)
    # Contradictions: a row's bounds crossed, and two rows asking opposite things of one direction.
    p["lower"][0], p["upper"][0] = p["upper"][0] + 0.3, np.inf
    p["A"][1], p["lower"][1], p["upper"][1] = -p["A"][0], -np.inf, -p["lower"][0] - 0.5
    p["lower"][2], p["upper"][2] = 1.0, 0.5
    feasible_only = reldyn.solve_qp(**dict(p, A=p["A"][3:], lower=p["lower"][3:], upper=p["upper"][3:]))
    assert feasible_only["status"] == "optimal"
    ours = reldyn.solve_qp(**p, elastic_weight=weight)
    check(ours, *elastic_reference(p, weight), status="least_violation")
    assert ours["violation"] > 0.1
    given = reldyn.solve_qp(**p, elastic_weight=weight, inverse_factor=inverse_factor(rng, p["H"]))
    check(given, *elastic_reference(p, weight), status="least_violation")


def test_hard_constraints_that_contradict_are_reported():
    H, g = np.eye(2), np.zeros(2)
    r = reldyn.solve_qp(H, g, A_eq=np.array([[1.0, 0.0]]), b_eq=np.array([5.0]), x_upper=np.array([1.0, 1.0]))
    assert r["status"] == "infeasible"


def test_bad_input():
    assert reldyn.solve_qp(np.diag([1.0, -1.0]), np.zeros(2))["status"] == "invalid"
    assert reldyn.solve_qp(np.eye(2), np.array([0.0, np.nan]))["status"] == "invalid"
    assert reldyn.solve_qp(np.eye(2), np.zeros(2), x_lower=np.ones(2), x_upper=np.zeros(2))["status"] == "invalid"
    with pytest.raises(reldyn.Error, match="inverse_factor must be 2 x 2"):
        reldyn.solve_qp(np.eye(2), np.zeros(2), inverse_factor=np.eye(3))
    with pytest.raises(reldyn.Error, match="A must be 3 x 2"):
        reldyn.solve_qp(np.eye(2), np.zeros(2), A=np.ones((3, 3)))


def test_iteration_limit():
    rng = np.random.default_rng(3)
    p = random_problem(rng, 14, 40, 0)
    assert len(reldyn.solve_qp(**p)["active"]) >= 3
    assert reldyn.solve_qp(**p, max_iterations=1)["status"] == "max_iterations"


def recorded_cycles():
    """The constrained law's own QPs: the posture pulls A's joint 4 towards an upper limit set
    0.15 rad above it, with every joint family on, 125 Hz, in a perfect-model closed loop."""
    from pathlib import Path
    setup = Path(__file__).resolve().parents[2] / "models" / "dual_lwr4.yaml"
    arms = reldyn.DualArm(str(setup))
    q = np.array([0.3, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0, -0.3, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0])
    upper = np.full(14, 2.9)
    upper[3] = q[3] + 0.15
    c = reldyn.Controller(arms, kp=400, kv=40, rate_hz=125.0, posture_kp=60.0, posture_kd=4.0, joint_upper=upper,
                          joint_lower=np.full(14, -2.9), joint_velocity_limit=np.full(14, 1.9),
                          torque_limit=np.full(14, 100.0), constraints={"joint_position": {"margin_rad": 0.05},
                                                                       "joint_velocity": {"fraction": 0.9}, "torque": True})
    posture = q.copy()
    posture[3] += 0.75
    c.reset(posture)  # the posture task's q_d: 0.6 rad past the limit
    t = arms.terms(q)
    dq = np.zeros(14)
    dt = 1.0 / 125.0
    out = []
    for k in range(120):
        tau = c.step(q, dq, position=t.p_rel, rotation=t.R_rel)
        info = c.constraints
        if info["active"] > 0 and k % 4 == 0:
            out.append(info)
        terms = arms.terms(q, dq)
        ddq = np.concatenate([np.linalg.solve(a.M, tau[i * 7:(i + 1) * 7] - a.h - a.g)
                              for i, a in enumerate((terms.A, terms.B))])
        q = q + dq * dt + 0.5 * ddq * dt * dt
        dq = dq + ddq * dt
    return out


def test_recorded_cycle_problems():
    cycles = recorded_cycles()
    assert len(cycles) >= 5, len(cycles)
    for info in cycles:
        p = info["problem"]
        x, f = reference(**p)
        scale = max(1.0, np.abs(x).max())
        np.testing.assert_allclose(info["solution"], x, atol=TOL * scale, rtol=0)
        assert abs(info["objective"] - f) <= TOL * max(1.0, abs(f))
        ours = reldyn.solve_qp(**p)
        np.testing.assert_allclose(ours["x"], info["solution"], atol=1e-12)
