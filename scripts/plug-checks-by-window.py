#!/usr/bin/env python3
"""The plug's jump checks of an ensemble over the plug window of the code, or over windows
that start at given times.

    scripts/plug-checks-by-window.py ENSEMBLE_DIR WINDOW [WINDOW ...]

WINDOW is `plug`, the code's plug window (docs/physics.md §3.5: from the first record
from which 1 - phi0/phi_plug holds a level within 1 %), `plug:TOL` the same rule with
another tolerance (`plug:0.005` for 0.5 %), or a start T0 in ms. The script
recomputes `check_kinematics_plug` and `check_momentum_plug` from each member's
`history.csv`, by the code's rule otherwise: the records with a fitted front whose head
lies within 0.75 of the column (`STEADY_FRACTION` in src/drivers/cmp_pic/mod.rs), V_CF a
least-squares line through x_CF over the window, u_plug and phi_plug the means over the
records that have a plug, P_upstream the mean over the window;

    kinematics: (u_plug / V_CF) / (1 - phi0 / phi_plug) - 1, phi0 of the bed's interior
    momentum:   u_plug V_CF / ((P_upstream - P0) / (rho_p phi0_eff)) - 1

A start T0 takes the records from T0, or from the run's steady start if later. For
`plug` it gives the code's values to within about 0.1 % (history.csv holds rounded
numbers), also for runs made before the code had the plug window (before it, the plug's
checks used the steady window, which the T0 of the run's own start reproduces). It
prints each member at the first WINDOW, then the mean and standard error of both checks
at every WINDOW. docs/validation.md quotes its output. Standard library only (Python
3.11 or later, for tomllib).
"""

import json
import math
import sys
import tomllib
from pathlib import Path

from member_files import bed_interior, mean_and_stderr, rows_of, slope


# docs/physics.md §3.5: the plug window's level tolerance, and a window's least records
PLUG_LEVEL_TOLERANCE = 0.01
LEAST_RECORDS = 9


def holds_level(values, tolerance):
    """The code's level test: the means of the first and last thirds of `values` within
    `tolerance` of the mean of all, or within twice their difference's standard error."""
    third = len(values) // 3
    mean, _ = mean_and_stderr(values)
    first, first_se = mean_and_stderr(values[:third])
    last, last_se = mean_and_stderr(values[len(values) - third :])
    scatter = 2.0 * math.hypot(first_se, last_se) if third > 1 else 0.0
    return abs(first - last) <= max(tolerance * abs(mean), scatter)


def plug_window(valid, phi0, tolerance):
    """The code's plug window of the `valid` records with the level `tolerance`, and
    whether the plug settled."""
    n = len(valid)
    last_start = n - max(-(-n // 4), LEAST_RECORDS)
    for i in range(last_start + 1):
        q = [1.0 - phi0 / r["phi_plug"] for r in valid[i:] if math.isfinite(r["phi_plug"])]
        if len(q) >= LEAST_RECORDS and holds_level(q, tolerance):
            return valid[i:], True
    return valid[n // 2 :], False


def checks(folder, window):
    """The two plug checks of the member in `folder` over `window` (a plug window's level
    tolerance as a string, or a start in s), the window's start (s) and, for a plug
    window, whether the plug settled."""
    summary = json.loads((folder / "summary.json").read_text())
    case = tomllib.loads((folder / "case.toml").read_text())
    column = case["column"]
    head_limit = column["upstream"] + 0.75 * column["length"]
    phi0 = bed_interior(folder, summary)
    valid = [
        r
        for r in rows_of(folder / "history.csv")
        if math.isfinite(r["x_cf"]) and math.isfinite(r["w_cf"]) and r["x_cf_head"] <= head_limit
    ]
    nothing = math.nan, math.nan, math.nan, None
    if len(valid) < LEAST_RECORDS:
        return nothing
    if isinstance(window, str):
        records, settled = plug_window(valid, phi0, float(window))
    else:
        # t_steady is null where the front never settled; the run then used its last half
        if summary.get("t_steady") is None:
            return nothing
        start = max(window, summary["t_steady"])
        records, settled = [r for r in valid if r["t"] >= start], None
    plug = [r for r in records if math.isfinite(r["u_plug"])]
    if len(records) < 3 or not plug:
        return nothing
    v_cf = slope([r["t"] for r in records], [r["x_cf"] for r in records])
    u_plug = sum(r["u_plug"] for r in plug) / len(plug)
    phi_plug = sum(r["phi_plug"] for r in plug) / len(plug)
    p_upstream = sum(r["P_upstream"] for r in records) / len(records)
    drive = (p_upstream - case["gas"]["P0"]) / (column["rho_p"] * summary["phi0_eff"])
    kinematics = (u_plug / v_cf) / (1.0 - phi0 / phi_plug) - 1.0
    return kinematics, u_plug * v_cf / drive - 1.0, records[0]["t"], settled


def window_of(argument):
    """A WINDOW argument as a plug window's tolerance (a string) or a start (s)."""
    if argument == "plug":
        return str(PLUG_LEVEL_TOLERANCE)
    if argument.startswith("plug:"):
        return argument.removeprefix("plug:")
    return float(argument) * 1e-3


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    ensemble = Path(argv[1])
    windows = [window_of(a) for a in argv[2:]]
    members = sorted(p.parent for p in ensemble.glob("seed-*/summary.json"))
    for k, window in enumerate(windows):
        if isinstance(window, str):
            name = f"the plug window ({100 * float(window):g} %)"
        else:
            name = f"from {1e3 * window:.1f} ms"
        values = [checks(m, window) for m in members]
        if k == 0:
            for m, (kin, mom, start, settled) in zip(members, values):
                flag = "" if settled is None else f", plug_settled {str(settled).lower()}"
                print(
                    f"{m.name}: window from {1e3 * start:.2f} ms{flag}: "
                    f"kinematics {100 * kin:+.2f} %, momentum {100 * mom:+.2f} %"
                )
        finite = [v for v in values if math.isfinite(v[0]) and math.isfinite(v[1])]
        if not finite:
            print(f"{name}: no member has a window there")
            continue
        kin = mean_and_stderr([v[0] for v in finite])
        mom = mean_and_stderr([v[1] for v in finite])
        settled = sum(1 for v in finite if v[3])
        count = f", {settled} settled" if isinstance(window, str) else ""
        print(
            f"{name} (n={len(finite)}{count}): kinematics {100 * kin[0]:+.2f} ± "
            f"{100 * kin[1]:.2f} %, momentum {100 * mom[0]:+.2f} ± {100 * mom[1]:.2f} %"
        )


if __name__ == "__main__":
    main(sys.argv)
