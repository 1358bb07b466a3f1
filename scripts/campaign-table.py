#!/usr/bin/env python3
"""The Markdown table of docs/reproduction.md from a campaign's aggregates, and how many of
each row's members settled and compacted measurably.

Usage: scripts/campaign-table.py [--plug] CAMPAIGN_DIR

CAMPAIGN_DIR is a `shockbed sweep --model cmp-pic` folder (its table1.csv and
members.csv). Each cell is mean ± standard error over the members that have the value,
with (n = …) where fewer than all of them do, then the theory in brackets: Table 1's
inputs, the measured fractions ("meas"), the run's own geometry ("own"). The last column
counts the members whose front settled, whose plateau settled, and whose compaction is
resolved: the jump φ_comp − φ0 (both measured, the run's own geometry) more than twice the
standard deviation of φ_comp over the steady window. Where it is not, the bed did not
compact behind a front, and the front's speed, width and spikes measure something else.

With --plug, the second table: per row, φ_comp and φ_plug in the run's own geometry, the
plug's velocity and its jump checks, T_tail/T0, the plateau the gas's mass balance
implies (theta_plateau_gas_balance) and θ_plateau against it (the mean over the members
of each member's θ_plateau / θ_gas_balance − 1, with its standard error).
Standard library only.
"""

import csv
import math
import os
import sys

from member_files import mean_and_stderr, number, rows_of


def cell(row, key, members, digits, sign=False, scale=1.0):
    """mean ± standard error of `key` in a table1.csv row, times `scale`; '–' where no
    member has it."""
    n = int(number(row.get(key + "_n", "0")) or 0)
    if n == 0:
        return "–"
    mean = number(row[key + "_mean"]) * scale
    error = number(row[key + "_stderr"]) * scale
    text = f"{mean:+.{digits}f}" if sign else f"{mean:.{digits}f}"
    if n > 1 and not math.isnan(error):
        text += f" ± {error:.{digits}f}"
    if n < members:
        text += f" (n={n})"
    return text


def plain(row, key, digits):
    """A theory column of table1.csv (one value per row)."""
    value = number(row[key])
    return "–" if math.isnan(value) else f"{value:.{digits}f}"


def compaction_resolved(member):
    """Whether the member's compaction jump φ_comp − φ0 exceeds twice the standard deviation
    of φ_comp over its steady window (False where either is missing)."""
    jump = member["phi_comp_measured"] - member["phi0_measured"]
    return jump > 2.0 * member["phi_comp_measured_std"]


def settled_counts(directory):
    """Per row, 'k of n / k of n / k of n': the finished members (members.csv) whose front
    settled, whose plateau settled and whose compaction is resolved; an empty dict where
    the folder has no members.csv."""
    path = os.path.join(directory, "members.csv")
    if not os.path.isfile(path):
        return {}
    counts = {}
    for m in rows_of(path, keep=("row",)):
        steady, plateau, resolved, n = counts.get(m["row"], (0, 0, 0, 0))
        counts[m["row"]] = (
            steady + (m["steady_settled"] == 1),
            plateau + (m["plateau_settled"] == 1),
            resolved + compaction_resolved(m),
            n + 1,
        )
    return {
        row: f"{s} of {n} / {p} of {n} / {c} of {n}"
        for row, (s, p, c, n) in counts.items()
    }


def print_table(header, lines):
    """A Markdown table of the `header` cells and each of `lines`."""
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for cells in lines:
        print("| " + " | ".join(cells) + " |")


def signed(mean, error, digits):
    """mean ± error with a sign on the mean and Unicode minus signs."""
    text = f"{mean:+.{digits}f}"
    if not math.isnan(error):
        text += f" ± {error:.{digits}f}"
    return text.replace("-", "−")


def plug_table(directory, rows):
    """The second table (--plug)."""
    members = {}
    for m in rows_of(os.path.join(directory, "members.csv"), keep=("row",)):
        members.setdefault(m["row"], []).append(m)
    header = [
        "row", "φ_comp, φ_plug (own)", "u_plug m/s", "plug kinematics err",
        "plug momentum err", "T_tail/T0", "θ from the gas's balance", "θ against it",
    ]
    lines = []
    for r in rows:
        n = int(number(r["members"]))
        ratios = [
            m["theta_plateau"] / m["theta_plateau_gas_balance"] - 1.0
            for m in members.get(r["case"], [])
            if m["theta_plateau_gas_balance"] != 0.0
        ]
        finite = [v for v in ratios if not math.isnan(v)]
        ratio, error = mean_and_stderr(finite) if finite else (math.nan, math.nan)
        columns = [
            r["case"],
            f"{plain(r, 'phi_comp_measured_mean', 4)}, {plain(r, 'phi_plug_mean', 4)}",
            cell(r, "u_plug", n, 2),
            cell(r, "check_kinematics_plug.rel_error", n, 3, sign=True).replace("-", "−"),
            cell(r, "check_momentum_plug.rel_error", n, 3, sign=True).replace("-", "−"),
            cell(r, "T_tail_over_T0", n, 3),
            cell(r, "theta_plateau_gas_balance", n, 4),
            "–" if math.isnan(ratio) else signed(ratio, error, 3 if abs(ratio) < 0.1 else 2),
        ]
        lines.append(columns)
    print_table(header, lines)


def main():
    arguments = sys.argv[1:]
    plug = "--plug" in arguments
    arguments = [a for a in arguments if a != "--plug"]
    if len(arguments) != 1:
        sys.exit(__doc__)
    directory = arguments[0]
    with open(os.path.join(directory, "table1.csv")) as f:
        rows = list(csv.DictReader(f))
    if plug:
        plug_table(directory, rows)
        return
    settled = settled_counts(directory)
    header = [
        "row", "φ_comp 3D (T1)", "u_comp m/s (Eq14 T1 / meas / own)",
        "V_CF m/s (Eq15 T1 / meas / own)", "w_CF mm",
        "θ_plateau (Eq24 iso / non-iso T1; single-phase)", "P_up bar (P_r T1; P5)",
        "velocity spike", "T spike", "kinematics err", "momentum err",
        "steady / plateau settled / compaction resolved",
    ]
    lines = []
    for r in rows:
        n = int(number(r["members"]))
        columns = [
            r["case"],
            f"{cell(r, 'phi_comp_3d', n, 3)} ({plain(r, 'phi_comp_table1', 3)})",
            f"{cell(r, 'u_comp', n, 2)} ({plain(r, 'u_comp_eq14_table1', 1)} / "
            f"{cell(r, 'predictions_measured.u_comp_eq14', n, 1)} / "
            f"{cell(r, 'predictions_own_geometry.u_comp_eq14', n, 1)})",
            f"{cell(r, 'V_CF', n, 1)} ({plain(r, 'V_CF_eq15_table1', 1)} / "
            f"{cell(r, 'predictions_measured.V_CF_eq15', n, 1)} / "
            f"{cell(r, 'predictions_own_geometry.V_CF_eq15', n, 1)})",
            cell(r, "w_cf", n, 1, scale=1e3),
            f"{cell(r, 'theta_plateau', n, 4)} ({plain(r, 'theta_plateau_eq24_iso_table1', 3)} / "
            f"{plain(r, 'theta_plateau_eq24_noniso_table1', 3)}; "
            f"{plain(r, 'theta_plateau_single_phase', 3)})",
            f"{cell(r, 'P_upstream_steady', n, 2, scale=1e-5)} ({number(r['P_r_table1']) / 1e5:.2f}; "
            f"{number(r['P5_eq16']) / 1e5:.2f})",
            cell(r, "velocity_spike", n, 3),
            cell(r, "temperature_spike", n, 4),
            cell(r, "check_kinematics.rel_error", n, 3, sign=True),
            cell(r, "check_momentum.rel_error", n, 3, sign=True),
            settled.get(r["case"], "– / – / –"),
        ]
        lines.append(columns)
    print_table(header, lines)


if __name__ == "__main__":
    main()
