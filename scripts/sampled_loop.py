#!/usr/bin/python3
"""The sampled-loop analysis behind docs/drive-train.md and docs/paper-reexamined.md.

One task axis of the operational-space law is a double integrator x'' = m u (m: the plant's true
inertia over the controller's model of it along that axis — the gain multiplier) under the PD law
u = -K_p x - K_v x' computed every T from measurements d cycles old and held (zero-order hold).
The script finds, by the spectral radius of the exact discrete-time closed loop, the largest
multiplier m_max for which the loop is stable, and prints it for the gains and delays given.

    /usr/bin/python3 scripts/sampled_loop.py --rate 125 --kp 800 --kv 45 --delays 1 2
    /usr/bin/python3 scripts/sampled_loop.py --rate 125 --kp 100 --kv 20 --delays 1 2 --multiplier 17 67

Debian's python3 + numpy only.
"""
import argparse

import numpy as np


def closed_loop(m, kp, kv, T, d):
    """The discrete closed loop's state matrix: [x, x'] and the last d commands."""
    A = np.array([[1.0, T], [0.0, 1.0]])
    B = m * np.array([0.5 * T * T, T])
    n = 2 + d
    M = np.zeros((n, n))
    gain = -np.array([kp, kv])
    if d == 0:
        M[:2, :2] = A + np.outer(B, gain)
        return M
    M[:2, :2] = A
    M[:2, 2 + d - 1] = B          # the oldest command acts now
    M[2, :2] = gain               # today's command, from today's state (the delay is in the queue)
    for i in range(1, d):
        M[2 + i, 2 + i - 1] = 1.0  # the queue shifts
    return M


def stable(m, kp, kv, T, d):
    return max(abs(np.linalg.eigvals(closed_loop(m, kp, kv, T, d)))) < 1.0


def largest_multiplier(kp, kv, T, d, upper=1e4):
    """Bisection on the multiplier (the loop is stable on (0, m_max) for these PD loops)."""
    lo, hi = 1e-6, upper
    if not stable(lo, kp, kv, T, d):
        return 0.0
    if stable(hi, kp, kv, T, d):
        return hi
    for _ in range(100):
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if stable(mid, kp, kv, T, d) else (lo, mid)
    return lo


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rate", type=float, required=True, help="control rate (Hz)")
    p.add_argument("--kp", type=float, required=True, help="K_p (1/s²)")
    p.add_argument("--kv", type=float, required=True, help="K_v (1/s)")
    p.add_argument("--delays", type=int, nargs="+", default=[0, 1, 2], help="total delays in cycles")
    p.add_argument("--multiplier", type=float, nargs="*", default=[], help="multipliers to check")
    a = p.parse_args()
    T = 1.0 / a.rate
    for d in a.delays:
        line = "rate %g Hz, K_p %g, K_v %g, delay %d cycles: stable for gain multipliers up to %.3g" % (
            a.rate, a.kp, a.kv, d, largest_multiplier(a.kp, a.kv, T, d))
        for m in a.multiplier:
            line += "; m = %g %s" % (m, "stable" if stable(m, a.kp, a.kv, T, d) else "UNSTABLE")
        print(line)


if __name__ == "__main__":
    main()
