#!/usr/bin/env python3
"""The gas's mass balance across a CMP-PIC front, snapshot by snapshot.

    scripts/tail-gas-balance.py MEMBER_DIR [MEMBER_DIR ...]

Eq 23 (the plateau's closed form, and `theta_plateau_gas_balance` in summary.json) takes
the gas ahead of the front at rest at P0, T0 and the gas at the front's tail moving with
the grains. For a front that moves at a steady V_CF, the gas's mass flux through it is
then eps0 rho0 V = eps_t rho_t (V - u_t), so that
    theta = [eps0 V / (eps_t (V - u_t)) * T_t/T0 - 1] * P0 / (P_r - P0).
For every profile snapshot of each member folder (written by `shockbed run`) that has a
front and a plug in `history.csv`, this script prints theta at the fitted tail, and that
balance three ways:
- `phi_comp`: the grains' kinematics, V - u_t = V phi0/phi_comp, with phi_comp just behind
  the tail (as summary.json does);
- `phi_plug`: the same with the plug's phi_plug;
- `gas at tail`: the gas's own porosity and velocity at the tail, eps_t and u_f (no
  assumption that the gas moves with the grains);
and the slip u_f - u_p of the gas over the grains at the tail. In 3D the porosity is
1 - phi; in 2D the gas's is the Eq 21-mapped one (affine, from summary.json's phi0/phi0_3d
and phi_comp/phi_comp_3d). Then the mean and standard error over the members of each
snapshot time. docs/validation.md ("The 3D plateau, traced") quotes its output. Standard
library only.
"""

import json
import math
import sys
from collections import defaultdict
from pathlib import Path

from member_files import mean_and_stderr, rows_of

P0, T0 = 1.0e5, 298.0


def member(folder):
    summary = json.loads((folder / "summary.json").read_text())
    history = rows_of(folder / "history.csv")
    profiles = rows_of(folder / "profiles.csv")
    v, p_r, phi0 = summary["V_CF"], summary["p_r"], summary["phi0_measured"]
    if summary["dimension"] == 3:
        gas_fraction = lambda phi: phi  # noqa: E731
    else:
        x1, y1 = phi0, summary["phi0_3d"]
        x2, y2 = summary["phi_comp_measured"], summary["phi_comp_3d"]
        gas_fraction = lambda phi: y1 + (y2 - y1) / (x2 - x1) * (phi - x1)  # noqa: E731
    eps0 = 1.0 - gas_fraction(phi0)
    out = {}
    for t in sorted({row["t"] for row in profiles}):
        record = min(history, key=lambda r: abs(r["t"] - t))
        tail = record["x_cf_tail"]
        if not (math.isfinite(tail) and math.isfinite(record.get("phi_plug", math.nan))):
            continue
        snapshot = [row for row in profiles if row["t"] == t]
        below = max(i for i, row in enumerate(snapshot) if row["x"] <= tail)
        a, b = snapshot[below], snapshot[below + 1]
        f = (tail - a["x"]) / (b["x"] - a["x"])

        def at(key):
            return a[key] * (1.0 - f) + b[key] * f

        theta = (at("p") - P0) / (p_r - P0)

        def balance(eps_t, u_t):
            return (eps0 * v / (eps_t * (v - u_t)) * at("T") / T0 - 1.0) * P0 / (p_r - P0)

        def with_grains(phi):
            return balance(1.0 - gas_fraction(phi), v * (1.0 - phi0 / phi))

        out[round(1e3 * t, 2)] = {
            "theta at tail": theta,
            "Eq 23, phi_comp": with_grains(record["phi_comp"]),
            "Eq 23, phi_plug": with_grains(record["phi_plug"]),
            "Eq 23, gas at tail": balance(at("eps"), at("u_f")),
            "slip u_f - u_p (m/s)": at("u_f") - at("u_p"),
        }
    return out


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    by_time = defaultdict(list)
    for name in sys.argv[1:]:
        snapshots = member(Path(name))
        for t, values in snapshots.items():
            print(f"{name} t={t} ms: " + ", ".join(f"{k} {x:.4f}" for k, x in values.items()))
            # the members stop at slightly different times: their last snapshots go together
            by_time["last" if t == max(snapshots) else f"{t} ms"].append(values)
    print("mean ± standard error over the members with a front and a plug at each time:")
    for t, members in sorted(by_time.items()):
        cells = []
        for key in members[0]:
            mean, stderr = mean_and_stderr([m[key] for m in members])
            cells.append(f"{key} {mean:.4f} ± {stderr:.4f}")
        print(f"  {t} (n={len(members)}): " + ", ".join(cells))


if __name__ == "__main__":
    main()
