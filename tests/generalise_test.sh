#!/usr/bin/env bash
# The generalisation benchmark end to end on one sequence of each family (the CI sample):
# generation is byte-reproducible, every file loads, eval scores each family, the sweep
# walks every scenario, and an unknown family is refused with the list.
set -euo pipefail
wf=$1
root=$2
work=$3
rm -rf "$work"
"$wf" scenes generate all --count 2 --seed 1000 --out "$work/a" > /dev/null
"$wf" scenes generate stairs ramps dropoffs clutter junctions mixed --count 2 --seed 1000 \
  --out "$work/b" > /dev/null
diff -r "$work/a" "$work/b" > /dev/null || { echo "same family, seed, count: other bytes" >&2; exit 1; }
[ "$(ls "$work/a"/*.yaml | wc -l)" = 12 ] || { echo "expected 12 scenarios" >&2; exit 1; }
"$wf" scenes check "$work/a"/scenes/*.yaml > /dev/null
set +e
"$wf" scenes generate stair --out "$work/c" 2> "$work/err.txt"
code=$?
set -e
[ "$code" = 2 ] && grep -q "families: stairs, ramps" "$work/err.txt" ||
  { echo "an unknown family was not refused with the list" >&2; exit 1; }
COUNT=1 SEED=1000 RATE=5 JOBS=1 WAYFIND="$wf" bash "$root/ci/generalise" "$work/g" > "$work/g.txt"
cat "$work/g.txt"
for f in stairs ramps dropoffs clutter junctions mixed; do
  grep -q '"frames": [1-9]' "$work/g/eval_$f.json" || { echo "no frames scored for $f" >&2; exit 1; }
  grep -q '"false_ramp_rate"' "$work/g/eval_$f.json" || { echo "$f: no false ramp rate" >&2; exit 1; }
done
grep -q '"scenarios": 6' "$work/g/sweep.json" || { echo "the sweep did not walk 6 scenarios" >&2; exit 1; }
grep -q '"falls": 0,' "$work/g/sweep.json" || { echo "a walker fell" >&2; exit 1; }
echo "generalise ok"
