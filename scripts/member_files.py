"""What the analysis scripts share: a run folder's CSV files as numbers, and the mean and
standard error of an ensemble's values. Standard library only."""

import csv
import math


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
