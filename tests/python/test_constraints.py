"""The constrained law from Python (docs/constraints.md): the distance rows between the arms
(constraints={"arm_distance": {min_m, pairs, omega}}) set, read back and acting, their capsules
fitted to the DualArm's setup; and the external joint torques the law counts in its prediction
(set_external_torques with constraint_external_torque)."""
from pathlib import Path

import numpy as np
import pytest

import reldyn

ROOT = Path(__file__).resolve().parents[2]
LWR = str(ROOT / "models" / "dual_lwr4.yaml")
# Both forearms bent towards each other: several forearm pairs within 0.3 m.
Q = np.array([0.3, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0, -0.3, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0])


@pytest.fixture(scope="module")
def arms():
    return reldyn.DualArm(LWR)


def step(c, arms, q=Q, dq=None):
    t = arms.terms(q)
    c.reset(q)
    return c.step(q, np.zeros(14) if dq is None else dq, position=t.p_rel, rotation=t.R_rel)


def test_arm_distance_is_set_and_read_back(arms):
    pairs = [["A:lwr_link_5", "B:lwr_link_5"], ["A:lwr_link_4", "torso"]]
    c = reldyn.Controller(arms, constraints={"arm_distance": {"min_m": 0.07, "pairs": pairs, "omega": 12.0}})
    assert c.config["constraint_arm_distance"] is True
    assert c.config["constraint_arm_distance_min_m"] == 0.07
    assert c.config["constraint_arm_distance_omega"] == 12.0
    assert c.config["constraint_arm_distance_pairs"] == "A:lwr_link_5 B:lwr_link_5, A:lwr_link_4 torso"
    step(c, arms)
    d = c.constraints["arm_distance"]
    assert d["pairs"] == [("A:lwr_link_5", "B:lwr_link_5"), ("A:lwr_link_4", "torso")]
    assert d["distance"].shape == (2,) and np.all(np.isfinite(d["distance"]))
    assert d["min_distance"] == pytest.approx(d["distance"].min())
    assert c.constraints["problem"]["A"].shape == (14 + 2, 14) and d["first_row"] == 14
    # The flat settings and "auto" as a scenario file gives them.
    auto = reldyn.Controller(arms, constraint_arm_distance=True, constraint_arm_distance_pairs="auto")
    step(auto, arms)
    assert len(auto.constraints["arm_distance"]["pairs"]) == 63
    assert auto.config["constraint_arm_distance_min_m"] == 0.05  # the default
    # configure() keeps them, and turning them off takes the rows out.
    auto.configure(kp=500)
    step(auto, arms)
    assert len(auto.constraints["arm_distance"]["pairs"]) == 63
    auto.configure(constraints={"arm_distance": False, "torque": True})
    step(auto, arms)
    assert "arm_distance" not in auto.constraints


def cvxopt_solution(p):
    """The QP min ½xᵀHx s.t. lower ≤ Ax ≤ upper, x_lower ≤ x ≤ x_upper, by Debian's cvxopt."""
    cvxopt = pytest.importorskip("cvxopt")
    from cvxopt import matrix, solvers
    n = p["H"].shape[0]
    G, h = [], []
    for M, lo, up in ((p["A"], p["lower"], p["upper"]), (np.eye(n), p["x_lower"], p["x_upper"])):
        for i in range(M.shape[0]):
            if np.isfinite(up[i]):
                G.append(M[i]); h.append(up[i])
            if np.isfinite(lo[i]):
                G.append(-M[i]); h.append(-lo[i])
    solvers.options.update({"show_progress": False, "abstol": 1e-11, "reltol": 1e-11, "feastol": 1e-11})
    r = solvers.qp(matrix(p["H"]), matrix(p["g"]), matrix(np.array(G)), matrix(np.array(h)))
    # "unknown": stopped short of the tight tolerances; its iterate counts if it is that close
    # (as tests/qp/test_qp_cvxopt.py's reference).
    gap = min(abs(r["gap"]) / max(1.0, abs(r["primal objective"])), abs(r["relative gap"] or np.inf))
    x = np.array(r["x"]).ravel()
    scale = max(1.0, np.linalg.norm(p["H"] @ x))  # g = 0: cvxopt's dual residual is not relative here
    close = r["primal infeasibility"] < 1e-9 and r["dual infeasibility"] < 1e-8 * scale and gap < 1e-8
    assert r["status"] == "optimal" or close, (r["status"], r["primal infeasibility"], r["dual infeasibility"], gap)
    return x


def test_distance_rows_act_and_hold(arms):
    # 0.40 m kept between the forearms at Q, where they are closer: rows violated, the QP moves them apart.
    c = reldyn.Controller(arms, kp=400, kv=40, constraints={"arm_distance": {"min_m": 0.40, "pairs": "auto"}})
    tau = step(c, arms)
    k = c.constraints
    d = k["arm_distance"]
    assert d["min_distance"] < 0.40 and d["active"] >= 1 and k["active"] >= 1
    assert k["status"] == "optimal", k["status"]
    assert np.abs(tau - k["tau_unconstrained"]).max() > 1e-3
    p, x = k["problem"], k["solution"]
    rows = slice(d["first_row"], None)
    assert np.all(p["A"][rows] @ x >= p["lower"][rows] - 1e-8)
    scale = max(1.0, np.abs(x).max())
    np.testing.assert_allclose(x, cvxopt_solution(p), atol=1e-6 * scale, rtol=0)
    # Far enough apart for every pair: τ = τ_u.
    c.configure(constraints={"arm_distance": {"min_m": 0.0, "omega": 1.0}})
    tau = step(c, arms)
    assert c.constraints["arm_distance"]["active"] == 0
    assert np.abs(tau - c.constraints["tau_unconstrained"]).max() <= 1e-9


@pytest.mark.parametrize("pairs,message", [
    ([["A:no_such_link", "B:lwr_link_5"]], "no_such_link"),
    ([["A:lwr_link_5", "A:lwr_link_6"]], "A:lwr_link_5"),
    ([["A:lwr_link_5"]], r"pairs' must be a list of \[link, link\] pairs"),
    (5, r"pairs' must be \"auto\" or a list"),
    ([], "names no pair"),
])
def test_bad_pairs_name_the_problem(arms, pairs, message):
    with pytest.raises(reldyn.Error, match=message):
        reldyn.Controller(arms, constraints={"arm_distance": {"pairs": pairs}})


def test_bad_distance_settings_are_errors(arms):
    with pytest.raises(reldyn.Error, match=r"constraints.arm_distance.omega. must be > 0"):
        reldyn.Controller(arms, constraints={"arm_distance": {"omega": 0.0}})
    with pytest.raises(reldyn.Error, match="constraints.arm_distance.radius' is not a known key"):
        reldyn.Controller(arms, constraints={"arm_distance": {"radius": 0.1}})


def test_task_weights_set_the_objective(arms):
    # H = A⁻¹ + (J_R A⁻¹)ᵀ D Λ_R D (J_R A⁻¹), D = √(w_m − 1) Ω + √(w_f − 1) (I − Ω): the motion and
    # force axes weighed apart (docs/constraints.md#the-constrained-law).
    t = arms.terms(Q)
    inverse = np.zeros((14, 14))
    inverse[:7, :7], inverse[7:, 7:] = np.linalg.inv(t.A.M), np.linalg.inv(t.B.M)
    T = np.asarray(t.J_R) @ inverse
    motion = np.diag([1.0, 0.0, 1.0, 1.0, 1.0, 1.0])
    for w_m, w_f in [(4.0, 9.0), (1.0, 1e4), (25.0, 25.0)]:
        c = reldyn.Controller(arms, kp=400, kv=40, position_axes=[1, 0, 1],
                              constraints={"torque": True, "task_weight": w_m, "task_force_weight": w_f})
        step(c, arms)
        D = np.sqrt(w_m - 1.0) * motion + np.sqrt(w_f - 1.0) * (np.eye(6) - motion)
        expected = inverse + T.T @ D @ np.asarray(t.Lambda_R) @ D @ T
        H = c.constraints["problem"]["H"]
        assert np.abs(H - expected).max() <= 1e-8 * np.abs(expected).max(), (w_m, w_f)
    with pytest.raises(reldyn.Error, match="constraint_task_force_weight"):
        reldyn.Controller(arms, constraints={"torque": True, "task_force_weight": 0.5})


def test_approach_time_bounds_the_speed_towards_a_limit(arms):
    """constraint_position_approach_s = T: a joint closes on its limit minus the margin no faster than
    room / T at the next sample (docs/constraints.md): where that binds, the rows of two times
    differ by (room / T₁ − room / T₂) / dt."""
    dt, limit, margin = 1.0 / 125.0, 2.0, 0.05
    dq = np.full(14, 1.5)  # every joint towards its upper limit

    def upper(approach_s):
        c = reldyn.Controller(arms, rate_hz=125, joint_lower=np.full(14, -limit), joint_upper=np.full(14, limit),
                              constraints={"joint_position": {"margin_rad": margin, "approach_s": approach_s}})
        assert c.config["constraint_position_approach_s"] == approach_s
        step(c, arms, dq=dq)
        return c.constraints["problem"]["upper"][:14]  # the bound on q̈ less the free q̈

    room = limit - margin - Q
    np.testing.assert_allclose(upper(1.0) - upper(2.0), (room / 1.0 - room / 2.0) / dt, rtol=1e-9, atol=1e-6)
    assert np.all(upper(0.0) > upper(2.0))  # off: the stop at the torque's deceleration alone is looser here
    with pytest.raises(reldyn.Error, match="approach_s. must be >= 0"):
        reldyn.Controller(arms, constraints={"joint_position": {"approach_s": -1.0}})


def test_external_torque_enters_the_prediction(arms):
    """With constraint_external_torque the joint rows' bounds on A⁻¹δτ move by −A⁻¹τ_ext (q̈ of
    τ_u is A⁻¹(τ_u − h − g + τ_ext)); without it τ_ext is kept unused."""
    rng = np.random.default_rng(3)
    ext = rng.uniform(-5.0, 5.0, 14)
    dq = rng.uniform(-0.3, 0.3, 14)
    for counted in (True, False):
        c = reldyn.Controller(arms, constraints={"joint_velocity": {"fraction": 0.9}, "external_torque": counted})
        assert c.config["constraint_external_torque"] is counted
        step(c, arms, dq=dq)
        before = c.constraints["problem"]
        t = arms.terms(Q)
        c.reset(Q)
        c.set_external_torques(ext)
        c.step(Q, dq, position=t.p_rel, rotation=t.R_rel)
        after = c.constraints["problem"]
        np.testing.assert_allclose(c.constraints["external_torque"], ext)
        shift = -before["A"][:14] @ ext if counted else np.zeros(14)
        np.testing.assert_allclose(after["upper"] - before["upper"], shift, atol=1e-9)
        np.testing.assert_allclose(after["lower"] - before["lower"], shift, atol=1e-9)
    with pytest.raises(reldyn.Error, match="tau_ext"):
        c.set_external_torques(np.zeros(13))
    with pytest.raises(reldyn.Error, match="tau_ext entry 1 'nan' is not finite"):
        c.set_external_torques(np.full(14, np.nan))
    c.set_external_torques(ext)
    c.reset(Q)  # and reset() forgets it
    assert np.all(c.constraints["external_torque"] == 0.0)


# The paper's experiments (make run: chain_cleaning.yaml, cabinet_doors.yaml) with every constraint
# family on: no limit is active there, so the runs are the same runs (issue #29 item 4).
CONSTRAINTS = {"joint_position": {"margin_rad": 0.05}, "joint_velocity": {"fraction": 0.9}, "torque": True,
               "latency_cycles": 1, "external_torque": True, "arm_distance": {"min_m": 0.05, "pairs": "auto"}}


@pytest.mark.parametrize("scenario,configuration,rate,extra", [
    ("chain_cleaning", "default", 125, {"disturbance": "horizontal"}),
    ("chain_cleaning", "default_1khz", 1000, {"disturbance": "none"}),
    ("cabinet_doors", "default", 125, {"jacobian": "relative"}),
])
def test_paper_experiments_unchanged_with_constraints_on(tmp_path, scenario, configuration, rate, extra):
    import yaml
    doc = yaml.safe_load((ROOT / "scenarios" / f"{scenario}.yaml").read_text())
    doc["setup"] = str(ROOT / "models" / "dual_lwr4.yaml")
    conf = doc["configurations"][configuration]
    # "tight": the same constraints with a speed limit the task breaks, so that they are seen to act
    tight = dict(CONSTRAINTS, joint_velocity={"fraction": 0.01})
    doc["configurations"] = {"off": conf, "on": dict(conf, constraints=CONSTRAINTS), "tight": dict(conf, constraints=tight)}
    doc["runs"] = [dict(configuration=name, rate_hz=rate, name=name, **extra) for name in ("off", "on", "tight")]
    path = tmp_path / f"{scenario}.yaml"
    path.write_text(yaml.safe_dump(doc))
    off, _ = reldyn.run_scenario(str(path), run="off", duration=4.0)
    on, _ = reldyn.run_scenario(str(path), run="on", duration=4.0)
    assert not off["diverged"] and not on["diverged"]
    assert on["qp_active_max"] == 0 and on["qp_infeasible_cycles"] == 0
    assert on["min_arm_distance_m"] > 0.05
    compared = 0
    for key, value in off.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or key.startswith(("qp_", "wall", "realtime")):
            continue
        assert on[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key
        compared += 1
    assert compared >= 10, compared
    acting, _ = reldyn.run_scenario(str(path), run="tight", duration=1.0)
    assert acting["qp_active_max"] >= 1
