#!/usr/bin/env python3
"""Two different arms as one manipulator: a KUKA LWR 4+ (7 joints, arm A) and a Universal
Robots UR5 (6 joints, arm B, models/ur5.urdf from its published DH and mass parameters).
Nothing about the dual arm is modelled jointly: each arm keeps its own stand-alone model.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/different_arms.py
"""
import numpy as np

import reldyn

d = reldyn.DualArm("models/lwr4_ur5.yaml")
print(d, f"n_A = {d.dof_A}, n_B = {d.dof_B}")
print("mounting 1p4 =", d.mounting.p.round(4), " gravity in B's base =", d.gravity_B.round(4))

q = np.array([0.3, 0.5, -0.2, -1.2, 0.4, 0.8, 0.1,   # LWR
              0.2, -1.2, 1.5, -0.8, -1.4, 0.3])      # UR5
dq = np.full(13, 0.1)
u = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.2])       # relative acceleration [linear; angular] in {2}
t = d.terms(q, dq, u)
print("J_R", t.J_R.shape, " J_A", t.A.J.shape, " J_B", t.B.J.shape, " Lambda_R", t.Lambda_R.shape)
print("tau =", t.tau.round(3))

# Closed loop through the arms' own forward dynamics: x_R'' = J_R q'' + J_R' q' = u.
n_A = d.dof_A
ddq = np.concatenate([np.linalg.solve(t.A.M, t.tau[:n_A] - t.A.h - t.A.g),
                      np.linalg.solve(t.B.M, t.tau[n_A:] - t.B.h - t.B.g)])
print("x_R'' - u =", (t.J_R @ ddq + t.Jdot_qdot_R - u).round(12))
