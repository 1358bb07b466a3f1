#!/usr/bin/env python3
"""Reference timing for docs/performance.md: the Appendix A explicit scheme for
C-1.56-0.5 (500 intervals x 120,000 steps), written the straightforward vectorised-numpy
way: every coefficient (erf profiles, Eq 13, harmonic means) re-evaluated on the whole grid
each step (the profiles once per step, carried to the next), as a user of the paper would write it. Same scheme and sign as shockbed's solver.

    python3 -m venv /tmp/np && /tmp/np/bin/pip install numpy scipy
    /tmp/np/bin/python bench/numpy_infiltration.py [--steps N]

Prints the wall time, the time per step and theta at the front tail at the end.
"""
import argparse
import time

import numpy as np
from scipy.special import erf

P0, PR, MU, DP, RHO_P = 1.0e5, 6.03e5, 1.81e-5, 100e-6, 2500.0
PHI0, PHIC, L, DX, DT = 0.5, 0.676, 0.5, 1e-3, 1e-7
W_ERF = 1.53e-3 / 0.5815

u_comp = np.sqrt((PR - P0) / RHO_P * (PHIC - PHI0) / (PHI0 * PHIC))
v_cf = np.sqrt((PR - P0) / RHO_P * PHIC / (PHI0 * (PHIC - PHI0)))
e0, ec = 1.0 - PHI0, 1.0 - PHIC
x = np.arange(0, round(L / DX) + 1) * DX


def profiles(t):
    s = erf(4.0 * (x - (v_cf - u_comp) * t) / W_ERF)
    eps = (e0 - ec) / 2 * s + (e0 + ec) / 2
    up = -u_comp / 2 * s + u_comp / 2
    return eps, up


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=120_000)
    steps = ap.parse_args().steps
    p = np.full_like(x, P0)
    p[0] = PR
    start = time.perf_counter()
    eps, up = profiles(0.0)
    for j in range(steps):
        t = j * DT
        eps_new, up_new = profiles(t + DT)
        k = eps**3 / (150 * (1 - eps) ** 2) * DP**2
        kf = 2 * k[:-1] * k[1:] / (k[:-1] + k[1:])
        ef = 2 * eps[:-1] * eps[1:] / (eps[:-1] + eps[1:])
        uf = 0.5 * (up[:-1] + up[1:])
        pf = 0.5 * (p[:-1] + p[1:])
        flux = DT / DX * (kf * pf * (p[1:] - p[:-1]) / (MU * DX) - ef * pf * (uf - u_comp))
        p[1:-1] = (eps[1:-1] * p[1:-1] + flux[1:] - flux[:-1]) / eps_new[1:-1]
        eps, up = eps_new, up_new
    wall = time.perf_counter() - start
    t = steps * DT
    tail = (v_cf - u_comp) * t - 0.2908 * W_ERF
    theta = (np.interp(tail, x, p) - P0) / (PR - P0)
    print(f"steps {steps}  wall {wall:.3f} s  per step {wall / steps * 1e6:.2f} us  theta_tail {theta:.5f}")


if __name__ == "__main__":
    main()
