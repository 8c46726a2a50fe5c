#!/usr/bin/env python3
"""Loads a setup, computes the modular terms for one configuration and runs a few cycles of
the hybrid controller (position control of the whole relative pose) on the model itself.
Works for any setup, e.g. models/lwr4_ur5.yaml (7 + 6 joints).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/terms_and_torques.py [SETUP.yaml]
"""
import sys

import numpy as np

import reldyn

setup = sys.argv[1] if len(sys.argv) > 1 else "models/dual_lwr4.yaml"
d = reldyn.DualArm(setup)                       # two stand-alone KDL arms
q, dq = np.full(d.dof, 0.4), np.zeros(d.dof)
t = d.terms(q, dq)
print(f"{setup}: {d.dof_A} + {d.dof_B} joints, 2p3 = {t.p_rel}")
print("Lambda_R (exact):\n", t.Lambda_R.round(3))
print("tau for u = 0.1 m/s² along x:", d.torque(q, dq, [0.1, 0, 0, 0, 0, 0]).round(3))

# Hold the relative pose 2 cm further along {2}'s x, joint posture held in the null space.
controller = reldyn.Controller(d, kp=100.0, kv=20.0, posture_kp=5.0, posture_kd=1.0,
                               torque_limit=d.limits["effort"])
controller.reset(q)
goal = t.p_rel + [0.02, 0.0, 0.0]
dt = 1e-3
for cycle in range(1, 201):
    tau = controller.step(q, dq, position=goal, rotation=t.R_rel)
    # The model as the plant: q̈_i = M_i⁻¹ (τ_i − h_i − g_i), semi-implicit Euler.
    now = d.terms(q, dq)
    n_A = d.dof_A
    ddq = np.concatenate([np.linalg.solve(now.A.M, tau[:n_A] - now.A.h - now.A.g),
                          np.linalg.solve(now.B.M, tau[n_A:] - now.B.h - now.B.g)])
    dq += dt * ddq
    q += dt * dq
    if cycle % 50 == 0:
        print(f"cycle {cycle}: |position error| = {np.linalg.norm(controller.error[:3]):.5f} m")
