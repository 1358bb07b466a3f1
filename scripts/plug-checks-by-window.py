#!/usr/bin/env python3
"""The plug's jump checks of an ensemble, averaged over windows that start later than the
run's own steady window.

    scripts/plug-checks-by-window.py ENSEMBLE_DIR T0_MS [T0_MS ...]

`check_kinematics_plug` and `check_momentum_plug` (docs/physics.md §3.5) average over the
steady window, which starts where the fitted centre moves at a constant speed. On a
column whose plug is still compacting that window holds the young plug of the first
records. This script recomputes both checks from each member's `history.csv` with the
window starting at T0 instead (or at the run's own start, if later), by the code's rule
otherwise: the records with a fitted front whose head lies within 0.75 of the column
(`STEADY_FRACTION` in src/drivers/cmp_pic/mod.rs),
V_CF a least-squares line through x_CF, u_plug and phi_plug the means over the records
that have a plug, P_upstream the mean over the window;

    kinematics: (u_plug / V_CF) / (1 - phi0 / phi_plug) - 1
    momentum:   u_plug V_CF / ((P_upstream - P0) / (rho_p phi0_eff)) - 1

For T0 at the run's own start it gives the code's values to within about 0.1 %
(history.csv holds rounded numbers). It prints each member at the first T0, then the mean
and standard error of both checks at every T0. docs/validation.md quotes its output.
Standard library only (Python 3.11 or later, for tomllib).
"""

import json
import math
import sys
import tomllib
from pathlib import Path

from member_files import mean_and_stderr, rows_of, slope


def checks(folder, t0):
    """The two plug checks of the member in `folder` over the window from `t0` (s)."""
    summary = json.loads((folder / "summary.json").read_text())
    case = tomllib.loads((folder / "case.toml").read_text())
    column = case["column"]
    head_limit = column["upstream"] + 0.75 * column["length"]
    # t_steady is null where the front never settled; the run then used its last half
    if summary.get("t_steady") is None:
        return math.nan, math.nan
    start = max(t0, summary["t_steady"])
    window = [
        r
        for r in rows_of(folder / "history.csv")
        if r["t"] >= start
        and math.isfinite(r["x_cf"])
        and math.isfinite(r["w_cf"])
        and r["x_cf_head"] <= head_limit
    ]
    plug = [r for r in window if math.isfinite(r["u_plug"])]
    if len(window) < 3 or not plug:
        return math.nan, math.nan
    v_cf = slope([r["t"] for r in window], [r["x_cf"] for r in window])
    u_plug = sum(r["u_plug"] for r in plug) / len(plug)
    phi_plug = sum(r["phi_plug"] for r in plug) / len(plug)
    p_upstream = sum(r["P_upstream"] for r in window) / len(window)
    drive = (p_upstream - case["gas"]["P0"]) / (column["rho_p"] * summary["phi0_eff"])
    kinematics = (u_plug / v_cf) / (1.0 - summary["phi0_measured"] / phi_plug) - 1.0
    return kinematics, u_plug * v_cf / drive - 1.0


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    ensemble = Path(argv[1])
    starts = [float(a) * 1e-3 for a in argv[2:]]
    members = sorted(p.parent for p in ensemble.glob("seed-*/summary.json"))
    for k, t0 in enumerate(starts):
        values = [checks(m, t0) for m in members]
        if k == 0:
            for m, (kin, mom) in zip(members, values):
                print(f"{m.name}: kinematics {100 * kin:+.2f} %, momentum {100 * mom:+.2f} %")
        finite = [v for v in values if math.isfinite(v[0]) and math.isfinite(v[1])]
        if not finite:
            print(f"from {1e3 * t0:.1f} ms: no member has a window there")
            continue
        kin = mean_and_stderr([v[0] for v in finite])
        mom = mean_and_stderr([v[1] for v in finite])
        print(
            f"from {1e3 * t0:.1f} ms (n={len(finite)}): kinematics {100 * kin[0]:+.2f} ± "
            f"{100 * kin[1]:.2f} %, momentum {100 * mom[0]:+.2f} ± {100 * mom[1]:.2f} %"
        )


if __name__ == "__main__":
    main(sys.argv)
