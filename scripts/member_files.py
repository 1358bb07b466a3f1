"""What the analysis scripts share: a run folder's CSV files as numbers, and the mean and
standard error of an ensemble's values, the bed's interior phi0. Standard library only
(Python 3.11 or later, for tomllib)."""

import csv
import math
import tomllib


def number(text):
    """The CSV cell as a float; NaN where it is empty or not a number."""
    try:
        return float(text)
    except ValueError:
        return math.nan


def rows_of(path, keep=()):
    """The CSV file's rows as dicts of floats, keyed by the header; the columns named in
    `keep` stay text."""
    with open(path) as f:
        return [
            {k: v if k in keep else number(v) for k, v in row.items()}
            for row in csv.DictReader(f)
        ]


def slope(xs, ys):
    """Least-squares slope of ys on xs."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx


def mean_and_stderr(values):
    """Mean and standard error of the mean (NaN error for a single value)."""
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return mean, math.nan
    spread = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    return mean, spread / math.sqrt(n)


def bed_interior(folder, summary):
    """The bed's interior phi0 of the run in `folder`, whose summary.json is `summary`:
    its `phi0_interior`, or for runs made before that key, the code's rule on the t = 0
    profile (the mean phi over the cells at least 5 mean diameters from both ends of the
    bed)."""
    if "phi0_interior" in summary:
        return summary["phi0_interior"]
    column = tomllib.loads((folder / "case.toml").read_text())["column"]
    clearance = 5.0 * summary["w_cf"] / summary["w_cf_over_d_parcel"]
    profiles = rows_of(folder / "profiles.csv")
    first = min(r["t"] for r in profiles)
    start, end = column["upstream"], column["upstream"] + column["length"]
    inside = [
        r["phi"]
        for r in profiles
        if r["t"] == first and start + clearance <= r["x"] <= end - clearance
    ]
    return sum(inside) / len(inside)
