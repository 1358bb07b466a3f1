#!/usr/bin/env python3
"""The kinematics and momentum checks with the plug's state instead of u_comp and phi_comp.

    scripts/plug-checks.py RUN_DIR [RUN_DIR ...]

`summary.json` measures u_comp and phi_comp in a window of 10 mean parcel diameters just
behind the fitted front's tail (docs/physics.md §3.5). This script measures them in the
plug instead: the mean u_p and phi over the middle half of [x_US, tail] in the last three
snapshots of `profiles.csv` (x_US and the tail from the nearest record of `history.csv`).
The plug needs a column long enough to hold one behind the front's rear (the full-size
cases; on the quick ones the middle half still holds the upstream surface's ramp). With
V_CF, phi0 and the expected momentum rate of `summary.json` it prints both checks in
the run's own geometry, per member and as mean +- standard error when there are several:
    kinematics: (u/V_CF) / (1 - phi0/phi) - 1,
    momentum:   u V_CF / [(P_upstream - P0) / (rho_p phi0,eff)] - 1.
Standard library only.
"""

import csv
import json
import statistics
import sys
from pathlib import Path

SNAPSHOTS = 3


def plug(run: Path) -> tuple[float, float]:
    """Mean u_p and phi over the middle half of [x_US, tail], averaged over the snapshots."""
    profiles = list(csv.DictReader(open(run / "profiles.csv")))
    history = list(csv.DictReader(open(run / "history.csv")))
    times = sorted({float(r["t"]) for r in profiles})[-SNAPSHOTS:]
    velocity, fraction = [], []
    for t in times:
        record = min(history, key=lambda r: abs(float(r["t"]) - t))
        surface, tail = float(record["x_us"]), float(record["x_cf_tail"])
        quarter = (tail - surface) / 4
        rows = [
            r
            for r in profiles
            if float(r["t"]) == t and surface + quarter <= float(r["x"]) <= tail - quarter
        ]
        velocity.append(statistics.mean(float(r["u_p"]) for r in rows))
        fraction.append(statistics.mean(float(r["phi"]) for r in rows))
    return statistics.mean(velocity), statistics.mean(fraction)


def main() -> None:
    rows = []
    print("| run | u plug (m/s) | phi plug | kinematics | momentum | u_comp, phi_comp, checks of summary.json |")
    print("|---|---|---|---|---|---|")
    for name in sys.argv[1:]:
        run = Path(name)
        s = json.load(open(run / "summary.json"))
        u, phi = plug(run)
        kinematics = (u / s["V_CF"]) / (1 - s["phi0_measured"] / phi) - 1
        momentum = u * s["V_CF"] / s["check_momentum"]["expected"] - 1
        rows.append((u, phi, kinematics, momentum))
        print(
            f"| {name} | {u:.3f} | {phi:.4f} | {kinematics:+.1%} | {momentum:+.1%} | "
            f"{s['u_comp']:.3f}, {s['phi_comp_measured']:.4f}, "
            f"{s['check_kinematics']['rel_error']:+.1%}, {s['check_momentum']['rel_error']:+.1%} |"
        )
    if len(rows) > 1:
        cells = []
        for k in range(4):
            values = [r[k] for r in rows]
            mean = statistics.mean(values)
            error = statistics.stdev(values) / len(values) ** 0.5
            if k < 2:
                cells.append(f"{mean:.4g} +- {error:.2g}")
            else:
                cells.append(f"{mean:+.1%} +- {error:.1%}")
        print(f"| mean +- standard error | {' | '.join(cells)} | |")


if __name__ == "__main__":
    main()
