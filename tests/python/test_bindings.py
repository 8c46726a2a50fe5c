"""The Python module `reldyn`: agrees with `reldyn terms` (the CLI's JSON) to 1e-12, has the
documented shapes, raises reldyn.Error with the CLI's messages, and the different-arms setup
(LWR 4+ and UR5, 7 + 6 joints) closes the loop x_R'' = u. Run by ctest with PYTHONPATH at
build/python and RELDYN_CLI at the built binary."""
import inspect
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import reldyn

ROOT = Path(__file__).resolve().parents[2]
CLI = os.environ.get("RELDYN_CLI", str(ROOT / "build" / "bin" / "reldyn"))
LWR = "models/dual_lwr4.yaml"
UR5 = "models/lwr4_ur5.yaml"
RNG = np.random.default_rng(11)


@pytest.fixture(autouse=True)
def in_repository(monkeypatch):
    monkeypatch.chdir(ROOT)  # setup paths as in the CLI's examples


def cli(*args):
    return subprocess.run([CLI, *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=60)


def csv(v):
    return ",".join(repr(float(x)) for x in v)


def cli_terms(setup, q, dq, u, backend="kdl"):
    r = cli("terms", setup, "--q", csv(q), "--dq", csv(dq), "--u", csv(u), "--backend", backend)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def cli_error(*args):
    r = cli(*args)
    assert r.returncode == 2, r.stderr
    prefix = "reldyn: error: "
    assert r.stderr.startswith(prefix), r.stderr
    return r.stderr[len(prefix):].strip()


def random_state(d):
    lim = np.minimum(d.limits["upper"], np.radians(150))
    return RNG.uniform(-0.8 * lim, 0.8 * lim), RNG.uniform(-1, 1, d.dof), RNG.uniform(-1, 1, 6)


def assert_close(actual, expected, what):
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, what
    err = np.linalg.norm(actual - expected) / max(np.linalg.norm(expected), 1.0)
    assert err <= 1e-12, (what, err)


# ---- agreement with the CLI ---------------------------------------------------------------------

@pytest.mark.parametrize("setup,backend", [(LWR, "kdl"), (LWR, "mujoco"), (LWR, "fast"), (UR5, "kdl")])
def test_terms_agree_with_the_cli(setup, backend):
    d = reldyn.DualArm(setup, backend=backend)
    for _ in range(3):
        q, dq, u = random_state(d)
        expected = cli_terms(setup, q, dq, u, backend)
        actual = d.terms(q, dq, u).to_dict()
        assert actual.keys() == expected.keys()
        for key in expected.keys() - {"arms"}:
            assert_close(actual[key], expected[key], key)
        for name in ("A", "B"):
            arm, ref = actual["arms"][name], expected["arms"][name]
            assert arm.keys() == ref.keys()
            for key in ("urdf", "base_link", "tip_link"):
                assert arm[key] == ref[key], (name, key)
            for key in ("p", "R"):
                assert_close(arm["base_in_world"][key], ref["base_in_world"][key], (name, key))
            for key in ref.keys() - {"urdf", "base_link", "tip_link", "base_in_world"}:
                assert_close(arm[key], ref[key], (name, key))


def test_attributes_are_the_dict_entries():
    d = reldyn.DualArm(LWR)
    q, dq, u = random_state(d)
    t = d.terms(q, dq, u)
    as_dict = t.to_dict()
    for key in ("p_rel", "R_rel", "J_R", "J_R_identity_wrench", "Jdot_qdot_R", "Lambda_R", "Lambda_R_paper", "tau"):
        assert np.array_equal(getattr(t, key), as_dict[key]), key
    for key in ("p", "R", "J", "Jdot_qdot", "M", "h", "g", "gravity_base"):
        assert np.array_equal(getattr(t.B, key), as_dict["arms"]["B"][key]), key


def test_torque_is_eq_6():
    d = reldyn.DualArm(LWR)
    q, dq, u = random_state(d)
    t = d.terms(q, dq, u)
    assert np.array_equal(d.torque(q, dq, u), t.tau)
    assert np.array_equal(d.torque(q), d.terms(q).tau)  # dq = u = 0 by default
    # tau0 goes through the null space: the same relative acceleration.
    tau0 = RNG.uniform(-5, 5, d.dof)
    with_tau0 = d.torque(q, dq, u, tau0)
    assert np.allclose(with_tau0 - t.tau, t.null_space @ tau0, atol=1e-9)
    assert np.allclose(t.J_R @ block_inverse(t) @ (with_tau0 - t.tau), 0.0, atol=1e-9)
    # The paper's inertia and J'_R are selectable, and differ.
    assert not np.allclose(d.torque(q, dq, u, inertia="paper"), t.tau)
    assert not np.allclose(d.torque(q, dq, u, jacobian="identity_wrench"), t.tau)


# ---- shapes and properties ----------------------------------------------------------------------

@pytest.mark.parametrize("setup,n_A,n_B", [(LWR, 7, 7), (UR5, 7, 6)])
def test_shapes(setup, n_A, n_B):
    d = reldyn.DualArm(setup)
    n = n_A + n_B
    assert (d.dof, d.dof_A, d.dof_B) == (n, n_A, n_B)
    assert len(d.joint_names) == n
    assert all(d.limits[k].shape == (n,) for k in ("lower", "upper", "velocity", "effort"))
    assert d.mounting.R.shape == (3, 3) and d.mounting.p.shape == (3,)
    assert d.gravity_A.shape == d.gravity_B.shape == d.gravity_world.shape == (3,)
    t = d.terms(np.full(n, 0.2))
    shapes = {"p_rel": (3,), "R_rel": (3, 3), "J_R": (6, n), "J_R_identity_wrench": (6, n), "Jdot_qdot_R": (6,),
              "Jdot_qdot_R_identity_wrench": (6,), "Lambda_R": (6, 6), "Lambda_R_paper": (6, 6),
              "Jbar_R": (n, 6), "null_space": (n, n), "tau": (n,)}
    for key, shape in shapes.items():
        assert getattr(t, key).shape == shape, key
        assert getattr(t, key).dtype == np.float64, key
    for arm, k in ((t.A, n_A), (t.B, n_B)):
        for key, shape in {"p": (3,), "R": (3, 3), "J": (6, k), "Jdot_qdot": (6,), "M": (k, k), "h": (k,),
                           "g": (k,), "gravity_base": (3,)}.items():
            assert getattr(arm, key).shape == shape, key
    assert d.torque(np.full(n, 0.2)).shape == (n,)


def test_mounting_and_gravity_match_the_setup():
    d = reldyn.DualArm(LWR)
    # models/README.md: 1p4 and A's base gravity.
    assert np.allclose(d.mounting.p, [-0.09526279, 0.055, -0.19052559], atol=1e-8)
    assert np.allclose(d.gravity_A, [7.3575, -4.24785461, -4.905], atol=1e-8)
    t = d.terms(np.full(14, 0.2))
    assert np.array_equal(t.A.gravity_base, d.gravity_A)


# ---- errors: reldyn.Error with the CLI's message ------------------------------------------------

Q = np.full(14, 0.1)


def bad_setup(tmp_path, tip):
    models = ROOT / "models"
    text = ("arms:\n"
            f"  A: {{urdf: {models}/lwr4_gripper.urdf, base_link: lwr_base, tip_link: {tip}, "
            "base_in_world: {position: [0, 0.11, 1], rpy: [0, 0, 0]}}\n"
            f"  B: {{urdf: {models}/lwr4_sponge.urdf, base_link: lwr_base, tip_link: sponge_tcp, "
            "base_in_world: {position: [0, -0.11, 1], rpy: [0, 0, 0]}}\n")
    path = tmp_path / "setup.yaml"
    path.write_text(text)
    return path


def test_error_is_a_value_error():
    assert issubclass(reldyn.Error, ValueError)


@pytest.mark.parametrize("call,cli_args,argument", [
    (lambda d: d.terms(Q[:2]), ["--q", "0.1,0.1"], "q"),
    (lambda d: d.terms(Q, np.zeros(15)), ["--q", csv(Q), "--dq", csv(np.zeros(15))], "dq"),
    (lambda d: d.terms(Q, u=[1, 2, 3]), ["--q", csv(Q), "--u", "1,2,3"], "u"),
    (lambda d: d.terms(np.r_[Q[:3], math.nan, Q[4:]]), ["--q", csv(Q[:3]) + ",nan," + csv(Q[4:])], "q"),
    (lambda d: d.terms(Q, np.r_[-math.inf, Q[1:]]), ["--q", csv(Q), "--dq", "-inf," + csv(Q[1:])], "dq"),
    (lambda d: d.torque(Q, u=[0, 0, math.inf, 0, 0, 0]), ["--q", csv(Q), "--u", "0,0,inf,0,0,0"], "u"),
])
def test_bad_vectors(call, cli_args, argument):
    """The CLI's message, naming the Python argument where the CLI names its option."""
    d = reldyn.DualArm(LWR)
    with pytest.raises(reldyn.Error) as e:
        call(d)
    message = cli_error("terms", LWR, *cli_args)
    assert message.startswith(f"--{argument} "), message
    assert str(e.value) == message[2:]
    assert "--" not in str(e.value)


def test_python_errors_name_python_arguments():
    d = reldyn.DualArm(LWR)
    z3 = np.zeros(3)
    for call, text in [(lambda: d.terms(z3, z3), "q has 3 values, expected 14"),
                       (lambda: d.terms(Q, z3), "dq has 3 values, expected 14"),
                       (lambda: d.torque(Q, z3), "dq has 3 values, expected 14"),
                       (lambda: d.torque(Q, tau0=z3), "tau0 has 3 values, expected 14"),
                       (lambda: reldyn.Controller(d).reset(z3), "q has 3 values, expected 14"),
                       (lambda: reldyn.Controller(d).step(Q, z3), "dq has 3 values, expected 14"),
                       (lambda: reldyn.run_scenario("scenarios/chain_cleaning.yaml", duration=-1.0),
                        "duration must be > 0")]:
        with pytest.raises(reldyn.Error) as e:
            call()
        assert str(e.value).startswith(text), str(e.value)


def test_missing_setup_file():
    with pytest.raises(reldyn.Error) as e:
        reldyn.DualArm("no/such/setup.yaml")
    assert str(e.value) == cli_error("terms", "no/such/setup.yaml", "--q", csv(Q))


def test_unknown_link(tmp_path):
    path = bad_setup(tmp_path, "no_such_link")
    with pytest.raises(reldyn.Error) as e:
        reldyn.DualArm(str(path))
    assert "no_such_link" in str(e.value)
    assert str(e.value) == cli_error("terms", path, "--q", csv(Q))


def test_other_bad_arguments():
    with pytest.raises(reldyn.Error, match="'backend' must be one of kdl, mujoco or fast, got 'ode'"):
        reldyn.DualArm(LWR, backend="ode")
    d = reldyn.DualArm(LWR)
    with pytest.raises(reldyn.Error, match="'inertia' must be one of exact or paper, got 'magic'"):
        d.torque(Q, inertia="magic")
    with pytest.raises(reldyn.Error, match="^tau0 has 3 values, expected 14"):
        d.torque(Q, tau0=[1, 2, 3])
    with pytest.raises(TypeError):
        d.terms("not a vector")


def test_singular_relative_jacobian_like_the_cli():
    """Both arms stretched out along their inclined bases: J_R loses rank, no exact Λ_R. Python and
    `reldyn terms` both report it (singular, nulls), and agree on the clamped Λ_R."""
    d = reldyn.DualArm(LWR)
    q = np.zeros(14)
    t = d.terms(q)
    out = json.loads(cli("terms", LWR, "--q", csv(q)).stdout)
    assert t.singular and out["singular"]
    assert t.Lambda_R is None and out["Lambda_R"] is None and out["tau"] is None and out["Jbar_R"] is None
    assert_close(t.J_R, out["J_R"], "J_R")
    clamped = d.terms(q, singularity="clamp")
    r = cli("terms", LWR, "--q", csv(q), "--singularity", "clamp")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert clamped.singular and out["singular"] and clamped.regularised and out["regularised"]
    for key in ("Lambda_R", "Jbar_R", "tau"):
        assert_close(getattr(clamped, key), out[key], key)


# ---- different arms: LWR 4+ (7) and UR5 (6) -----------------------------------------------------

def dh_forward_kinematics(q):
    """UR5 flange in its base from the published DH parameters (models/generate_ur5.py)."""
    d = [0.089159, 0, 0, 0.10915, 0.09465, 0.0823]
    a = [0, -0.425, -0.39225, 0, 0, 0]
    alpha = [math.pi / 2, 0, 0, math.pi / 2, -math.pi / 2, 0]
    T = np.eye(4)
    for k in range(6):
        ct, st, ca, sa = math.cos(q[k]), math.sin(q[k]), math.cos(alpha[k]), math.sin(alpha[k])
        T = T @ np.array([[ct, -st * ca, st * sa, a[k] * ct], [st, ct * ca, -ct * sa, a[k] * st],
                          [0, sa, ca, d[k]], [0, 0, 0, 1]])
    return T


def block_inverse(t):
    n_A = t.A.M.shape[0]
    n = n_A + t.B.M.shape[0]
    inv = np.zeros((n, n))
    inv[:n_A, :n_A], inv[n_A:, n_A:] = np.linalg.inv(t.A.M), np.linalg.inv(t.B.M)
    return inv


def test_ur5_matches_its_dh_parameters():
    d = reldyn.DualArm(UR5)
    for _ in range(5):
        q = RNG.uniform(-math.pi, math.pi, 13)
        t = d.terms(q)
        T = dh_forward_kinematics(q[7:])
        assert np.allclose(t.B.R, T[:3, :3], atol=1e-12)
        assert np.allclose(t.B.p, T[:3, 3], atol=1e-12)


@pytest.mark.parametrize("backend", ["kdl", "mujoco", "fast"])
def test_different_arms_close_the_loop(backend):
    """tau from the KDL arms; the plant's forward dynamics from another backend's arms."""
    controller, plant = reldyn.DualArm(UR5), reldyn.DualArm(UR5, backend=backend)
    for _ in range(5):
        q, dq, u = random_state(controller)
        tau = controller.torque(q, dq, u)
        t = plant.terms(q, dq)
        bias = np.concatenate([t.A.h + t.A.g, t.B.h + t.B.g])
        ddq = block_inverse(t) @ (tau - bias)
        ddx = t.J_R @ ddq + t.Jdot_qdot_R
        assert np.allclose(ddx, u, atol=1e-8), np.abs(ddx - u).max()


# ---- the controller -----------------------------------------------------------------------------

def test_controller_step_and_configure():
    d = reldyn.DualArm(LWR)
    q = RNG.uniform(-1, 1, 14)
    t = d.terms(q)
    c = reldyn.Controller(d)  # every gain zero: gravity compensation only
    c.reset(q)
    gravity = np.concatenate([t.A.g, t.B.g])
    assert np.allclose(c.step(q, np.zeros(14), position=t.p_rel, rotation=t.R_rel), gravity, atol=1e-9)
    assert c.tau.shape == (14,) and c.error.shape == (6,)
    c.configure(kp=100.0, kv=20.0, posture_kp=np.full(14, 5.0), torque_limit=d.limits["effort"])
    assert np.array_equal(c.config["kp"], np.full(6, 100.0))
    c.reset(q)
    target = t.p_rel + [0.01, 0, 0]
    tau = c.step(q, np.zeros(14), position=target, rotation=t.R_rel)
    assert np.allclose(c.error, [-0.01, 0, 0, 0, 0, 0], atol=1e-12)
    # f*_P = -K_p e, through Λ_R (unified composition, q̇ = 0): τ = J_Rᵀ Λ_R f*_P + g.
    expected = t.J_R.T @ t.Lambda_R @ (-100.0 * c.error) + gravity
    assert np.allclose(tau, expected, atol=1e-8)
    with pytest.raises(reldyn.Error, match="unknown setting 'gain'"):
        c.configure(gain=1.0)
    with pytest.raises(reldyn.Error, match="'kp' must be a number or 6 values"):
        c.configure(kp=[1, 2])


# ---- documentation ------------------------------------------------------------------------------

def test_every_public_name_has_a_docstring():
    assert reldyn.__doc__ and "DualArm" in reldyn.__doc__
    for name in dir(reldyn):
        if name.startswith("_"):
            continue
        obj = getattr(reldyn, name)
        assert obj.__doc__, name
        if inspect.isclass(obj):
            for member, value in vars(obj).items():
                if not member.startswith("_"):
                    assert value.__doc__, f"{name}.{member}"


# ---- a simulation scenario ----------------------------------------------------------------------

def test_run_scenario_matches_the_cli(tmp_path):
    scenario = "scenarios/chain_cleaning.yaml"
    run = reldyn.scenario_runs(scenario)[0]
    metrics, log = reldyn.run_scenario(scenario, duration=0.2)  # the first run
    r = cli("sim", scenario, "--out", tmp_path, "--run", run, "--duration", 0.2, "--no-render", "--no-plots")
    assert r.returncode == 0, r.stderr
    expected = json.loads((tmp_path / "metrics.json").read_text())["runs"][0]
    assert metrics.keys() == expected.keys()
    for key in expected.keys() - {"realtime_factor"}:  # wall-clock dependent
        assert metrics[key] == pytest.approx(expected[key], rel=1e-9, abs=1e-12, nan_ok=True), key
    columns = (tmp_path / f"log_{run}.csv").read_text().splitlines()[0].split(",")
    table = np.loadtxt(tmp_path / f"log_{run}.csv", delimiter=",", skiprows=1, ndmin=2)
    assert list(log) == columns
    for i, name in enumerate(columns):
        assert log[name].shape == (table.shape[0],), name
        # the CSV has 6 significant digits, the Python log full precision
        assert np.allclose(log[name], table[:, i], rtol=1e-5, atol=1e-9, equal_nan=True), name
    with pytest.raises(reldyn.Error, match="no run 'no_such_run' in"):
        reldyn.run_scenario(scenario, run="no_such_run")


def model_setup_copy(tmp_path, armature_factor):
    """models/dual_lwr4.yaml elsewhere (its URDFs by absolute path), every armature × factor."""
    import yaml
    setup = yaml.safe_load((ROOT / "models" / "dual_lwr4.yaml").read_text())
    for arm in setup["arms"].values():
        arm["urdf"] = str(ROOT / "models" / arm["urdf"])
        arm["drive"]["armature"] = [armature_factor * b for b in arm["drive"]["armature"]]
    path = tmp_path / f"model_{armature_factor}.yaml"
    path.write_text(yaml.safe_dump(setup))
    return str(path)


def test_model_setup_changes_the_controller_not_the_plant(tmp_path):
    """--model-setup: the controller's model from FILE, the plant the scenario's. A configuration
    that models the rotors (default, 0.5 × the apparent armature) commands other torques with
    FILE's 3 × armature; one that models none (default_1khz, link-only) runs bit for bit as
    without FILE — it would not if FILE's armature reached the plant."""
    scenario, scaled = "scenarios/chain_cleaning.yaml", model_setup_copy(tmp_path, 3.0)
    for run, models_rotors in (("default_125hz_none", True), ("default_1khz_1000hz_none", False)):
        m0, nominal = reldyn.run_scenario(scenario, run=run, duration=0.1)
        m1, other = reldyn.run_scenario(scenario, run=run, duration=0.1, model_setup=scaled)
        assert m1["model_setup"] == scaled and m0["model_setup"].endswith("models/dual_lwr4.yaml")
        difference = max(np.abs(other[f"tau_A{j}"] - nominal[f"tau_A{j}"]).max() for j in range(1, 8))
        if models_rotors:
            assert difference > 0.1, difference  # N·m: the model's rotor inertia is 3 × larger
        else:
            assert difference == 0.0
            assert np.array_equal(other["q_A2"], nominal["q_A2"])


def test_model_setup_of_other_arms_is_an_error():
    with pytest.raises(reldyn.Error, match=r"--model-setup .*lwr4_ur5.yaml: arm B has 6 joints .* has 7 .*the same arms"):
        reldyn.run_scenario("scenarios/chain_cleaning.yaml", duration=0.1, model_setup="models/lwr4_ur5.yaml")


def test_scenario_configurations_are_controller_settings():
    """One vocabulary: every key of every scenario's configurations is a Controller setting with
    the value the scenario gives it (joint-space ones per joint)."""
    import yaml
    d = reldyn.DualArm(LWR)
    for path in sorted((ROOT / "scenarios").glob("*.yaml")):
        doc = yaml.safe_load(path.read_text())
        for name, conf in (doc.get("configurations") or {}).items():
            # what the controller knows of the drives is resolved from the setup by the scenario;
            # `expected` is the scenario's judgement of the runs, not the controller's; what the run
            # does with the momentum observer's estimate is the run's (ExternalForceEstimate)
            conf = {k: v for k, v in conf.items() if k not in ("model_drive_inertia", "model_drive_inertia_floor", "model_friction", "expected",
                                                               "disturbance_compensation", "yield_damping")}
            c = reldyn.Controller(d, **conf)  # the distance rows' capsules from d's setup
            flat = {k: v for k, v in conf.items() if k != "constraints"}
            for family, value in (conf.get("constraints") or {}).items():  # the nested form
                items = value.items() if isinstance(value, dict) else [("", value)]
                if isinstance(value, dict):
                    flat[reldyn.constraint_setting_key(family)] = True
                # a list of pairs is read as the setting's text "LINK LINK, LINK LINK"
                items = [(f, ", ".join(" ".join(p) for p in v) if f == "pairs" and isinstance(v, list) else v)
                         for f, v in items]
                flat.update({reldyn.constraint_setting_key(family, f): v for f, v in items})
            conf = flat
            for key, value in conf.items():
                want = np.broadcast_to(value, np.shape(c.config[key])) if np.ndim(c.config[key]) else value
                assert np.all(c.config[key] == want), (path.name, name, key)
    assert "composition" not in reldyn.Controller(d).config and "force_law" in reldyn.Controller(d).config


def test_import_without_numpy_says_so():
    """A Python without numpy: `import reldyn` names numpy and Debian's package, in one line."""
    r = subprocess.run([sys.executable, "-c", "import sys; sys.modules['numpy'] = None; import reldyn"],
                       capture_output=True, text=True, timeout=60, env=dict(os.environ), cwd=ROOT)
    assert r.returncode == 1
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError: reldyn needs numpy"), r.stderr
    assert "python3-numpy" in last and sys.executable in last


@pytest.mark.parametrize("key,value", [("kp", math.nan), ("kv", [1, 2, math.inf, 4, 5, 6]), ("min_eigenvalue", -1.0)])
def test_bad_controller_setting_names_its_key_once(key, value):
    d = reldyn.DualArm(LWR)
    with pytest.raises(reldyn.Error) as e:
        reldyn.Controller(d, **{key: value})
    assert str(e.value).startswith(f"controller: '{key}' must be"), str(e.value)
    assert str(e.value).count(key) == 1, str(e.value)
