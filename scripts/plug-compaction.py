#!/usr/bin/env python3
"""How far a CMP-PIC run's compacted plug is from the uniform state of the jump conditions.

    scripts/plug-compaction.py MEMBER_DIR [MEMBER_DIR ...]

The jump conditions behind `check_kinematics_plug` and `check_momentum_plug` (Eqs 14-15)
relate two uniform states: the bed at rest and a plug moving as one body. This script
measures, for each member folder (written by `shockbed run`, alone or in an ensemble):

- at the last profile snapshot with a front, over the stretch [x_US + 5 d, tail] (d the
  mean parcel diameter): the mean u_p of its first and last quarters, their relative
  difference, the difference of their mean phi (last minus first; below 0 where the older,
  upstream part of the plug is denser), and the compaction rate -phi du_p/dx from a
  least-squares line through u_p (1/s; 0 for a plug moving as one body, which no longer
  compacts); and the kinematics check (u/V_CF against 1 - phi0/phi, phi0 of the bed's
  interior) at that snapshot with the middle half's means (the code's plug) and with
  straight lines through the middle half's u_p and phi carried on to the tail, where the
  jump acts;
- over the steady window's records that have a plug (`history.csv`): the slope dphi_plug/dt
  of the plug's solid fraction (1/s), and the share of the steady kinematics that a plug
  compacting at that rate accounts for, L dphi_plug/dt / (phi_plug V_CF (1 - phi0/phi_plug)),
  with L the mean of x_tail - x_US (an order of magnitude, from a two-state picture).

It prints one line per member and, for two or more, the mean and standard error of each.
docs/validation.md ("Why the quick column's checks miss") quotes its output. Standard
library only.
"""

import json
import math
import sys
from pathlib import Path

from member_files import bed_interior, mean_and_stderr, rows_of, slope


def member(folder):
    summary = json.loads((folder / "summary.json").read_text())
    history = rows_of(folder / "history.csv")
    profiles = rows_of(folder / "profiles.csv")
    diameter = summary["w_cf"] / summary["w_cf_over_d_parcel"]

    def record_at(t):
        return min(history, key=lambda r: abs(r["t"] - t))

    times = sorted({row["t"] for row in profiles}, reverse=True)
    t = next(t for t in times if math.isfinite(record_at(t)["x_cf_tail"]))
    record = record_at(t)
    low, high = record["x_us"] + 5.0 * diameter, record["x_cf_tail"]
    stretch = [row for row in profiles if row["t"] == t and low <= row["x"] <= high]
    xs = [row["x"] for row in stretch]
    u = [row["u_p"] for row in stretch]
    phi = [row["phi"] for row in stretch]
    quarter = 0.25 * (high - low)

    def mean_where(values, keep):
        kept = [v for x, v in zip(xs, values) if keep(x)]
        return sum(kept) / len(kept)

    first = mean_where(u, lambda x: x < low + quarter)
    last = mean_where(u, lambda x: x > high - quarter)
    rate = -sum(phi) / len(phi) * slope(xs, u)
    # the kinematics with the middle half's means (the code's plug, at this snapshot) and
    # with its straight lines through u_p and phi carried on to the tail
    middle = [i for i, x in enumerate(xs) if low + quarter <= x <= high - quarter]
    mid_x = [xs[i] for i in middle]
    x_mid = sum(mid_x) / len(mid_x)

    def at_tail(values):
        kept = [values[i] for i in middle]
        return sum(kept) / len(kept) + slope(mid_x, kept) * (high - x_mid), sum(kept) / len(kept)

    (u_tail, u_middle), (phi_tail, phi_middle) = at_tail(u), at_tail(phi)
    phi0, v_cf = bed_interior(folder, summary), summary["V_CF"]
    # history.csv has had the plug's columns since format version 6
    window = [
        r
        for r in history
        if r["t"] >= summary["t_steady"] and math.isfinite(r.get("phi_plug", math.nan))
    ]
    if len(window) > 1:
        phi_rate = slope([r["t"] for r in window], [r["phi_plug"] for r in window])
        length = sum(r["x_cf_tail"] - r["x_us"] for r in window) / len(window)
        phi_plug = sum(r["phi_plug"] for r in window) / len(window)
        steady = 1.0 - summary["phi0_measured"] / phi_plug
        share = length * phi_rate / (phi_plug * summary["V_CF"]) / steady
    else:
        phi_rate = share = math.nan
    return {
        "t (ms)": 1e3 * t,
        "plug length (m)": high - low,
        "u_p first quarter (m/s)": first,
        "u_p last quarter (m/s)": last,
        "u_p drop": last / first - 1.0,
        "phi, last quarter - first": mean_where(phi, lambda x: x > high - quarter)
        - mean_where(phi, lambda x: x < low + quarter),
        "-phi du_p/dx (1/s)": rate,
        "dphi_plug/dt (1/s)": phi_rate,
        "accumulation share": share,
        "kinematics, middle half": (u_middle / v_cf) / (1.0 - phi0 / phi_middle) - 1.0,
        "kinematics, at the tail": (u_tail / v_cf) / (1.0 - phi0 / phi_tail) - 1.0,
    }


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    rows = []
    for name in sys.argv[1:]:
        row = member(Path(name))
        rows.append(row)
        print(name + ": " + ", ".join(f"{k} {v:.4g}" for k, v in row.items()))
    if len(rows) > 1:
        print(f"mean ± standard error over {len(rows)} members:")
        for key in rows[0]:
            mean, stderr = mean_and_stderr([r[key] for r in rows])
            print(f"  {key}: {mean:.4g} ± {stderr:.2g}")


if __name__ == "__main__":
    main()
