#!/usr/bin/env python3
"""Restores a campaign's finished members from its members.csv, so that the campaign can
continue, and be collected, in a folder that lost them (another machine, a new sitting).

Usage: scripts/campaign-restore.py MEMBERS_CSV CAMPAIGN_DIR

CAMPAIGN_DIR is a `shockbed sweep --model cmp-pic` folder of the same plan (its
campaign.json lists each member's index and folder); MEMBERS_CSV is the members.csv that
`--collect` wrote for it, or for a folder of the same plan. For each of its rows, this
writes that member's `summary.json`: every number of the original, nested again at the
dots of its key (an empty cell as null), and `restored_from` naming the file. That is all
a campaign reads of a member: it counts as finished (never run again) and `--collect`
gives the same statistics, members.csv and table1.csv as from the original. A boolean comes
back as its 1 or 0, the summary's text fields do not come back, and neither do the
member's profiles and history (its row's band figures leave it out). A member folder that
already holds a summary.json is left as it is. Standard library only.
"""

import json
import math
import os
import sys

from member_files import rows_of


def nested(numbers):
    """The flat `a.b.c` keys as nested objects."""
    out = {}
    for key, value in numbers.items():
        *parents, leaf = key.split(".")
        node = out
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = value
    return out


def value(number):
    """A members.csv number as JSON: None (null) where the cell was empty (NaN)."""
    return None if math.isnan(number) else number


def main(members_csv, campaign_dir):
    with open(os.path.join(campaign_dir, "campaign.json")) as f:
        plan = {m["index"]: m for m in json.load(f)["members"]}
    written, kept = 0, 0
    for row in rows_of(members_csv, keep=("member", "row")):
        index = int(row.pop("member"))
        name = row.pop("row")
        member = plan.get(index)
        if member is None or member["row"] != name:
            sys.exit(
                f"{members_csv}: member {index} ({name}) is not member {index} of "
                f"{campaign_dir}/campaign.json (another plan?)"
            )
        folder = os.path.join(campaign_dir, member["folder"])
        path = os.path.join(folder, "summary.json")
        if os.path.exists(path):
            kept += 1
            continue
        summary = nested({k: value(v) for k, v in row.items()})
        summary["restored_from"] = os.path.abspath(members_csv)
        os.makedirs(folder, exist_ok=True)
        with open(path, "w") as out:
            json.dump(summary, out, indent=2)
            out.write("\n")
        written += 1
    print(f"{written} members restored, {kept} already finished, in {campaign_dir}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
