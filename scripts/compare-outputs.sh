#!/usr/bin/env bash
# Runs the built-in cases the tests use (and the default run) with two shockbed binaries
# and compares what they write, file by file: CSV and VTK byte for byte, summary.json with
# its timing fields left out. Used to show that a refactor leaves every result as it was.
#
#   scripts/compare-outputs.sh OLD_BINARY NEW_BINARY [WORK_DIR]
#
# OLD_BINARY may also be a folder holding an earlier call's WORK_DIR/old outputs, which
# are then compared as they are.
#
# Exit code 0 when every file agrees, 1 otherwise (the differing files are listed).
set -euo pipefail
old=$1
new=$2
work=${3:-$(mktemp -d)}
cases=(
  infiltration/C-1.56-0.5 infiltration/C-1.56-0.45 infiltration/C-1.56-0.65
  infiltration/C-2.04-0.5
  validation/sod validation/toro-1 validation/toro-2 validation/toro-3 validation/toro-4
  validation/toro-5 validation/entropy-wave validation/planar-shock-2d
  validation/porosity-at-rest validation/porosity-step-shock
  validation/shock-reflection-1.56 validation/shock-reflection-2.04
  validation/dem-binary-collision dem/pack-C-1.56-0.5
  validation/cmp-pic-closed-box cmp-pic/C-1.56-0.5-quick
)
status=0
for c in "${cases[@]}"; do
  name=${c//\//_}
  if [ -d "$old" ]; then
    mkdir -p "$work/old" && rm -rf "$work/old/$name" && cp -r "$old/$name" "$work/old/$name"
  else
    "$old" run --case "$c" --out "$work/old/$name" --quiet >/dev/null
  fi
  "$new" run --case "$c" --out "$work/new/$name" --quiet >/dev/null
  while IFS= read -r f; do
    rel=${f#"$work/old/$name/"}
    case "$rel" in
      *.png | checkpoint.bin) continue ;;
      summary.json)
        python3 - "$f" "$work/new/$name/$rel" <<'PY' || { echo "differs: $c $rel"; status=1; }
import json, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items()
                if "seconds" not in k and not k.endswith("per_second")
                and k not in ("threads", "version")}
    return v
a, b = (strip(json.load(open(p))) for p in sys.argv[1:3])
sys.exit(0 if a == b else 1)
PY
        ;;
      *) cmp -s "$f" "$work/new/$name/$rel" || { echo "differs: $c $rel"; status=1; } ;;
    esac
  done < <(find "$work/old/$name" -type f)
  echo "compared $c"
done
exit $status
