"""The Python module's singularity handling and the controller's fault reporting
(docs/reliability.md sections 1 and 4), checked against independent numpy computations from
the module's own per-arm terms: Λ_R⁻¹ = J_R A_T⁻¹ J_Rᵀ, its clamped / damped inverse, the
eq. (6) torque, the controller's task wrench. Run by ctest with PYTHONPATH at build/python."""
import math
from pathlib import Path

import numpy as np
import pytest

import reldyn

ROOT = Path(__file__).resolve().parents[2]
LWR = "models/dual_lwr4.yaml"
RNG = np.random.default_rng(23)
SINGULAR = "relative Jacobian is singular here"


@pytest.fixture(autouse=True)
def in_repository(monkeypatch):
    monkeypatch.chdir(ROOT)


@pytest.fixture(scope="module")
def dual_arm():
    return reldyn.DualArm(str(ROOT / LWR))


# ---- independent numpy computations -------------------------------------------------------------

def joint_inertia_inverse(t):
    n_A, n_B = t.A.M.shape[0], t.B.M.shape[0]
    inv = np.zeros((n_A + n_B, n_A + n_B))
    inv[:n_A, :n_A], inv[n_A:, n_A:] = np.linalg.inv(t.A.M), np.linalg.inv(t.B.M)
    return inv


def inverse_inertia(t):
    """Λ_R⁻¹ = J_R A_T⁻¹ J_Rᵀ, symmetrised."""
    L = t.J_R @ joint_inertia_inverse(t) @ t.J_R.T
    return 0.5 * (L + L.T)


def clamped(L_inv, sigma_min):
    s, V = np.linalg.eigh(L_inv)
    return V @ np.diag(1.0 / np.maximum(s, sigma_min)) @ V.T


def damped(L_inv, sigma_min):
    return np.linalg.inv(L_inv + sigma_min * np.eye(6))


def gravity(t):
    return np.concatenate([t.A.g, t.B.g])


def relative_error(actual, expected):
    return np.linalg.norm(actual - expected) / np.linalg.norm(expected)


# ---- the rank-deficient configuration of tests/test_singularity.cpp -----------------------------

def shoulder(d, arm):
    """The LWR's shoulder in the world and its reach, from the arm model alone: q = 0 points the
    straight arm along base z, q2 = π/2 along −x."""
    q = np.zeros(d.dof)
    part = slice(0, d.dof_A) if arm == "A" else slice(d.dof_A, d.dof)
    up = getattr(d.terms(q, singularity="clamp"), arm)
    q[part.start + 1] = math.pi / 2
    side = getattr(d.terms(q, singularity="clamp"), arm)
    s = np.array([0.0, 0.0, side.p[2]])
    reach = up.p[2] - s[2]
    assert side.p[0] == pytest.approx(-reach, abs=1e-12)
    return up.base_in_world.p + up.base_in_world.R @ s, up.base_in_world.R, part


def point_along(d, R_base, part, direction, sign_q2):
    """q1, q2 pointing the straight arm (q4 = q6 = 0) along the world direction; None outside
    0.95 of the limits. The straight arm points along Rz(q1) R(−y, q2) z = (−s2 c1, −s2 s1, c2)."""
    b = R_base.T @ direction
    q2 = sign_q2 * math.acos(np.clip(b[2], -1.0, 1.0))
    s2 = math.sin(q2)
    q = np.array([math.atan2(-b[1] / s2, -b[0] / s2), q2, 0.3, 0.0, -0.4, 0.0, 0.5])
    lower, upper = d.limits["lower"][part], d.limits["upper"][part]
    return q if np.all(q >= 0.95 * lower) and np.all(q <= 0.95 * upper) else None


def collinear_configuration(d):
    """Both arms straight along the line through their shoulders (J_R loses rank)."""
    s_A, R_A, part_A = shoulder(d, "A")
    s_B, R_B, part_B = shoulder(d, "B")
    u = (s_B - s_A) / np.linalg.norm(s_B - s_A)
    for dir_A in (1.0, -1.0):
        for dir_B in (1.0, -1.0):
            for sign_A in (1.0, -1.0):
                for sign_B in (1.0, -1.0):
                    q_A = point_along(d, R_A, part_A, dir_A * u, sign_A)
                    q_B = point_along(d, R_B, part_B, dir_B * u, sign_B)
                    if q_A is not None and q_B is not None:
                        return np.concatenate([q_A, q_B])
    pytest.fail("no collinear configuration inside the joint limits")


@pytest.fixture(scope="module", params=["collinear", "zero"])
def singular_q(request, dual_arm):
    return collinear_configuration(dual_arm) if request.param == "collinear" else np.zeros(dual_arm.dof)


def regular_configurations(d, count):
    lim = np.minimum(d.limits["upper"], np.radians(150))
    return [RNG.uniform(-0.8 * lim, 0.8 * lim) for _ in range(count)]


# ---- singularity handling -----------------------------------------------------------------------

def test_the_singular_configurations_lose_rank(dual_arm, singular_q):
    t = dual_arm.terms(singular_q, singularity="clamp")
    s = np.linalg.svd(t.J_R, compute_uv=False)
    assert s[-1] / s[0] < 1e-12, s          # rank(J_R) = 5 ...
    assert s[-2] / s[0] > 1e-3, s           # ... not less
    assert np.linalg.eigvalsh(inverse_inertia(t))[0] < 1e-12


def test_none_at_rank_loss(dual_arm, singular_q):
    """terms() gives what exists and None for what does not (as `reldyn terms` prints null);
    torque() has nothing to return and raises."""
    for t in (dual_arm.terms(singular_q), dual_arm.terms(singular_q, singularity="none")):
        assert t.singular
        assert t.Lambda_R is None and t.Jbar_R is None and t.null_space is None and t.tau is None
        assert t.J_R.shape == (6, dual_arm.dof) and np.all(np.isfinite(t.Lambda_R_paper))
        d = t.to_dict()
        assert d["singular"] and d["Lambda_R"] is None and d["tau"] is None and d["Jbar_R"] is None
    assert not dual_arm.terms(np.full(dual_arm.dof, 0.3)).singular
    with pytest.raises(reldyn.Error, match=SINGULAR):
        dual_arm.torque(singular_q, singularity="none")


@pytest.mark.parametrize("sigma_min", [1e-4, 1e-3, 1e-2])
@pytest.mark.parametrize("handling", ["clamp", "damped"])
def test_regularised_terms_at_rank_loss(dual_arm, singular_q, handling, sigma_min):
    u = np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.2])
    t = dual_arm.terms(singular_q, u=u, singularity=handling, min_eigenvalue=sigma_min)
    assert t.regularised is True
    assert t.condition_number >= 1e12
    L = t.Lambda_R
    for name in ("Lambda_R", "Jbar_R", "null_space", "tau"):
        assert np.all(np.isfinite(getattr(t, name))), name
    assert np.allclose(L, L.T, rtol=0, atol=1e-9 / sigma_min)
    eigenvalues = np.linalg.eigvalsh(0.5 * (L + L.T))
    assert eigenvalues[0] > 0
    # ≤ 1/σ_min up to rounding: the computed Λ⁻¹ has an eigenvalue of ≈ ±1e-13 here.
    assert np.linalg.norm(L, 2) <= (1 + 1e-8) / sigma_min
    # The regularised inverse of numpy's own Λ_R⁻¹.
    expected = (clamped if handling == "clamp" else damped)(inverse_inertia(t), sigma_min)
    assert relative_error(L, expected) < 1e-8
    assert np.linalg.norm(L, 2) == pytest.approx(1 / sigma_min, rel=1e-6)  # the lost direction
    # Eq. (6) at q̇ = 0 (no J̇q̇, no h): τ = J_Rᵀ Λ u + g, through terms() and torque().
    tau = t.J_R.T @ expected @ u + gravity(t)
    assert relative_error(t.tau, tau) < 1e-8
    assert np.array_equal(dual_arm.torque(singular_q, u=u, singularity=handling, min_eigenvalue=sigma_min), t.tau)
    # J̄ = A_T⁻¹ J_Rᵀ Λ with the regularised Λ.
    assert relative_error(t.Jbar_R, joint_inertia_inverse(t) @ t.J_R.T @ expected) < 1e-8


def test_clamp_is_exact_at_regular_configurations(dual_arm):
    for q in regular_configurations(dual_arm, 10):
        dq, u = RNG.uniform(-1, 1, dual_arm.dof), RNG.uniform(-1, 1, 6)
        exact = dual_arm.terms(q, dq, u)
        clamp = dual_arm.terms(q, dq, u, singularity="clamp")
        assert exact.regularised is False and clamp.regularised is False
        for name in ("Lambda_R", "Jbar_R", "null_space", "tau"):
            assert np.array_equal(getattr(clamp, name), getattr(exact, name)), name
        assert np.array_equal(dual_arm.torque(q, dq, u, singularity="clamp"), exact.tau)
        assert clamp.condition_number == exact.condition_number
        # ‖Λ⁻¹‖₁ ‖Λ‖₁ from numpy, and the exact Λ is the inverse of numpy's Λ⁻¹.
        L_inv = inverse_inertia(exact)
        assert relative_error(exact.Lambda_R, np.linalg.inv(L_inv)) < 1e-9
        kappa = np.linalg.norm(L_inv, 1) * np.linalg.norm(np.linalg.inv(L_inv), 1)
        assert exact.condition_number == pytest.approx(kappa, rel=1e-8)
        assert exact.condition_number < 1e6
        # damped changes Λ everywhere, by (Λ⁻¹ + σ_min I)⁻¹, and says so.
        damp = dual_arm.terms(q, dq, u, singularity="damped", min_eigenvalue=1e-3)
        assert damp.regularised is True
        assert not np.array_equal(damp.Lambda_R, exact.Lambda_R)
        assert relative_error(damp.Lambda_R, damped(L_inv, 1e-3)) < 1e-9


def test_clamp_with_a_large_threshold_regularises_a_regular_configuration(dual_arm):
    """min_eigenvalue above the smallest eigenvalue of Λ⁻¹ clamps it: the flag follows the data."""
    q = np.full(dual_arm.dof, 0.3)
    L_inv = inverse_inertia(dual_arm.terms(q))
    s = np.linalg.eigvalsh(L_inv)
    sigma_min = math.sqrt(s[0] * s[1])  # between the two smallest
    t = dual_arm.terms(q, singularity="clamp", min_eigenvalue=sigma_min)
    assert t.regularised is True
    assert relative_error(t.Lambda_R, clamped(L_inv, sigma_min)) < 1e-9
    assert np.linalg.norm(t.Lambda_R, 2) == pytest.approx(1 / sigma_min, rel=1e-9)


# ---- bad options --------------------------------------------------------------------------------

BAD_EIGENVALUES = [(0.0, "must be > 0, got 0"), (-1e-3, "must be > 0, got -0.001"), (math.nan, "must be finite, got nan"),
                   (math.inf, "must be finite, got inf"), (-math.inf, "must be finite, got -inf")]


def test_unknown_singularity(dual_arm):
    q = np.full(dual_arm.dof, 0.3)
    message = "'singularity' must be one of none, clamp or damped, got 'clip'"
    for call in (lambda: dual_arm.terms(q, singularity="clip"),
                 lambda: dual_arm.torque(q, singularity="clip"),
                 lambda: reldyn.Controller(dual_arm, singularity="clip")):
        with pytest.raises(reldyn.Error) as e:
            call()
        assert str(e.value).endswith(message)
    with pytest.raises(reldyn.Error, match="controller: 'singularity' must be a string"):
        reldyn.Controller(dual_arm, singularity=1)


@pytest.mark.parametrize("value,text", BAD_EIGENVALUES)
@pytest.mark.parametrize("singularity", ["none", "clamp", "damped"])
def test_bad_min_eigenvalue(dual_arm, value, text, singularity):
    q = np.full(dual_arm.dof, 0.3)
    message = f"'min_eigenvalue' {text}"
    c = reldyn.Controller(dual_arm)
    for call in (lambda: dual_arm.terms(q, singularity=singularity, min_eigenvalue=value),
                 lambda: dual_arm.torque(q, singularity=singularity, min_eigenvalue=value),
                 lambda: reldyn.Controller(dual_arm, singularity=singularity, min_eigenvalue=value),
                 lambda: c.configure(singularity=singularity, min_eigenvalue=value)):
        with pytest.raises(reldyn.Error) as e:
            call()
        assert str(e.value).endswith(message), str(e.value)
    assert c.config["singularity"] == "none" and c.config["min_eigenvalue"] == 1e-3  # unchanged
    with pytest.raises(reldyn.Error, match="controller: 'min_eigenvalue' must be numeric"):
        c.configure(min_eigenvalue="small")


def test_controller_singularity_settings(dual_arm):
    c = reldyn.Controller(dual_arm)
    assert c.config["singularity"] == "none" and c.config["min_eigenvalue"] == 1e-3
    c.configure(singularity="damped", min_eigenvalue=0.01)
    assert c.config["singularity"] == "damped" and c.config["min_eigenvalue"] == 0.01


# ---- the controller at the rank loss ------------------------------------------------------------

def test_controller_at_rank_loss(dual_arm):
    q = collinear_configuration(dual_arm)
    t = dual_arm.terms(q, singularity="clamp")
    limit = dual_arm.limits["effort"]
    target = t.p_rel + [0.07, 0, 0]  # a 7 cm jump
    c = reldyn.Controller(dual_arm, kp=100.0, kv=20.0, torque_limit=limit)
    c.reset(q)
    with pytest.raises(reldyn.Error, match=SINGULAR):
        c.step(q, np.zeros(dual_arm.dof), position=target, rotation=t.R_rel)
    c.configure(singularity="clamp")
    c.reset(q)
    for _ in range(50):
        tau = c.step(q, np.zeros(dual_arm.dof), position=target, rotation=t.R_rel)
        assert np.all(np.isfinite(tau)) and np.all(np.abs(tau) <= limit)
        assert c.regularised is True and c.condition_number >= 1e12 and c.fault is None
    # Unified composition at q̇ = 0, no posture task: τ = J_Rᵀ Λ_clamp (−K_p e) + g.
    L = clamped(inverse_inertia(t), 1e-3)
    expected = t.J_R.T @ L @ (-100.0 * c.error) + gravity(t)
    assert relative_error(c.tau_requested, expected) < 1e-8
    ratio = np.max(np.abs(c.tau_requested) / limit)
    assert c.max_torque_ratio == pytest.approx(ratio, rel=1e-12)
    assert c.saturated == bool(ratio > 1)


def test_controller_reports_regular_configurations(dual_arm):
    q = np.full(dual_arm.dof, 0.3)
    t = dual_arm.terms(q)
    c = reldyn.Controller(dual_arm, singularity="clamp", kp=100.0)
    c.reset(q)
    c.step(q, position=t.p_rel, rotation=t.R_rel)
    assert c.regularised is False
    assert c.condition_number == t.condition_number
    assert (c.saturated, c.max_torque_ratio) == (False, 0.0)  # no torque_limit


# ---- sensor faults ------------------------------------------------------------------------------

def force_controller(d, q):
    """Force control along relative y (K_pF = 0.5, no integral: no state between steps)."""
    t = d.terms(q)
    c = reldyn.Controller(d, kp=100.0, kv=20.0, position_axes=[1, 0, 1], kp_force=0.5,
                          torque_limit=d.limits["effort"])
    c.reset(q)
    return c, dict(position=t.p_rel, rotation=t.R_rel, wrench=[0, 10.0, 0, 0, 0, 0])


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_ft_reading_holds_the_last_one(dual_arm, bad):
    q = np.full(dual_arm.dof, 0.3)
    dq = np.zeros(dual_arm.dof)
    c, target = force_controller(dual_arm, q)
    force, torque = np.array([1.0, -8.0, 2.0]), np.array([0.1, 0.2, -0.3])
    tau_good = c.step(q, dq, ft_force=force, ft_torque=torque, **target).copy()
    assert c.fault is None and c.faults == 0
    # The reading matters here, so holding it is visible in the torque.
    tau_zero = reldyn.Controller(dual_arm, **{k: c.config[k] for k in ("kp", "kv", "position_axes", "kp_force",
                                                                       "torque_limit")})
    tau_zero.reset(q)
    assert not np.allclose(tau_zero.step(q, dq, **target), tau_good)

    tau = c.step(q, dq, ft_force=[bad, -8.0, 2.0], ft_torque=torque, **target)
    assert np.all(np.isfinite(tau))
    assert np.array_equal(tau, tau_good)
    assert c.fault == "F/T reading not finite: holding the last finite reading"
    assert c.faults == 1
    assert np.array_equal(c.last_ft_force, force) and np.array_equal(c.last_ft_torque, torque)
    tau = c.step(q, dq, ft_force=force, ft_torque=[0.1, bad, -0.3], **target)
    assert np.array_equal(tau, tau_good) and c.faults == 2 and c.fault is not None
    c.step(q, dq, ft_force=force, ft_torque=torque, **target)
    assert c.fault is None and c.faults == 2  # counts since reset, the fault is per step
    c.reset(q)
    assert c.fault is None and c.faults == 0


def test_non_finite_ft_before_any_reading_uses_zero(dual_arm):
    q = np.full(dual_arm.dof, 0.3)
    c, target = force_controller(dual_arm, q)
    tau_zero = c.step(q, ft_force=np.zeros(3), **target).copy()
    c.reset(q)
    tau = c.step(q, ft_force=[math.nan] * 3, ft_torque=[math.nan] * 3, **target)
    assert np.array_equal(tau, tau_zero) and c.faults == 1


def test_non_finite_joint_state_holds_gravity(dual_arm):
    q = np.full(dual_arm.dof, 0.3)
    c, target = force_controller(dual_arm, q)
    c.step(q, ft_force=[0, -8.0, 0], **target)
    bad_q = q.copy()
    bad_q[4] = math.nan
    tau = c.step(bad_q, ft_force=[0, -8.0, 0], **target)
    assert c.fault == "joint state not finite: holding gravity torques" and c.faults == 1
    # Gravity of the last finite state, from the DualArm's own terms.
    g = gravity(dual_arm.terms(q))
    limit = dual_arm.limits["effort"]
    assert np.allclose(tau, np.clip(g, -limit, limit), rtol=0, atol=1e-9)
    dq = np.zeros(dual_arm.dof)
    dq[0] = math.inf
    assert np.allclose(c.step(q, dq, **target), tau, rtol=0, atol=1e-9) and c.faults == 2
    c.step(q, **target)  # recovers on the next finite reading
    assert c.fault is None and not np.allclose(c.tau, tau)


def test_measurement_sizes_are_still_checked(dual_arm):
    q = np.full(dual_arm.dof, 0.3)
    c = reldyn.Controller(dual_arm)
    c.reset(q)
    with pytest.raises(reldyn.Error, match="ft_force has 2 values, expected 3"):
        c.step(q, ft_force=[math.nan, 1.0])
    with pytest.raises(reldyn.Error, match="^q has 13 values, expected 14"):
        c.step(q[:-1])
    with pytest.raises(reldyn.Error, match="position entry 1 'nan' is not finite"):
        c.step(q, position=[math.nan, 0, 0])  # a target is not a measurement
    with pytest.raises(reldyn.Error, match="^q entry 1 'nan' is not finite"):
        c.reset(np.r_[math.nan, q[1:]])


def test_controller_payload_is_a_load_on_arm_a(dual_arm):
    """payload_mass/com/inertia: at rest with no gains the step outputs h + g, so the payload adds
    exactly −J_Aᵀ [m g_A; (R_A c) × m g_A] to A's torques and nothing to B's; bad values raise."""
    q = np.array([0.3, 0.6, -0.2, -1.1, 0.4, 0.8, -0.3, -0.4, 0.7, 0.1, -1.2, -0.3, 0.9, 0.2])
    dq = np.zeros(14)
    com = np.array([0.01, -0.02, 0.28])
    bare = reldyn.Controller(dual_arm)
    loaded = reldyn.Controller(dual_arm, payload_mass=0.3, payload_com=com,
                               payload_inertia=np.diag([0.00625, 0.00625, 4.5e-5]))
    assert loaded.config["payload_mass"] == 0.3
    for c in (bare, loaded):
        c.reset(q)
    t0 = bare.step(q, dq)
    t1 = loaded.step(q, dq)
    arm = dual_arm.terms(q).to_dict()["arms"]["A"]
    weight = 0.3 * np.asarray(dual_arm.gravity_A)
    wrench = np.concatenate([weight, np.cross(np.asarray(arm["R"]) @ com, weight)])
    expected = -np.asarray(arm["J"]).T @ wrench
    assert np.allclose(t1[:7] - t0[:7], expected, atol=1e-10)
    assert np.array_equal(t1[7:], t0[7:])
    assert np.linalg.norm(expected) > 0.1
    with pytest.raises(reldyn.Error, match="controller: 'payload_mass' must be >= 0"):
        reldyn.Controller(dual_arm, payload_mass=-1.0)
    with pytest.raises(reldyn.Error, match="payload_com"):
        reldyn.Controller(dual_arm, payload_com=[1.0, 2.0])
