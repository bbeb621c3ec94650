#!/usr/bin/env bash
# `wayfind eval` on a short rendered walk towards five steps down: its figures, its JSON, its
# pictures, and a clear error for a folder that holds no dataset.
set -euo pipefail
wf=$1
work=$2
rm -rf "$work"
"$wf" dataset walk_stairs_down --frames 90 --out "$work/ds" > /dev/null 2>&1
out=$("$wf" eval "$work/ds" --no-color-floor --json "$work/eval.json" --images "$work/img" \
  --images-every 30)
echo "$out"
field() { echo "$out" | awk -v row="$1" -v key="$2" '$1 == row { for (i = 2; i < NF; ++i) if ($i == key) print $(i + 1) }'; }
awk_ge() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a >= b) }'; }
awk_ge "$(field floor precision)" 0.98 || { echo "floor precision below 98%" >&2; exit 1; }
awk_ge "$(field floor recall)" 0.9 || { echo "floor recall below 90%" >&2; exit 1; }
# Under the measured Kinect v1 noise (far-range holes, correlated noise) the stair is found
# in 22-23 of these 27 frames, the far ones (3.5-4 m) missed; 0.85 before that noise.
awk_ge "$(field stairs detected)" 0.8 || { echo "stairs found in under 80% of frames" >&2; exit 1; }
[ "$(field stairs direction)" = "1.000," ] || { echo "a stair direction was wrong" >&2; exit 1; }
echo "$out" | grep -q "^frames 90 " || { echo "not 90 frames" >&2; exit 1; }
# The levelling against the true up: the attitude sensor's mounting offset is learnt off the
# floor (0.1 deg median on the six bundled walks).
lev=$(echo "$out" | awk '$1 == "levelling" { print $7 }')
awk_ge 1.0 "$lev" || { echo "levelling off the true up by a median $lev deg" >&2; exit 1; }
for key in '"confusion"' '"floor"' '"precision"' '"stairs"' '"step_count_exact_rate"' \
  '"stage_times"' '"median_ms"' '"levelling"' '"error_deg_p95"'; do
  grep -q "$key" "$work/eval.json" || { echo "JSON without $key" >&2; exit 1; }
done
# The drivability grid against the truth: the floor before the stair is driven on, the stair
# (obstacles to a wheelchair) is not.
gfield() { echo "$out" | awk -v key="$1" -v what="$2" '$1 == "grid" { for (i = 2; i < NF; ++i) if ($i == key) { for (j = i; j < NF; ++j) if ($j == what) { print $(j + 1); exit } } }' | tr -d ','; }
awk_ge "$(gfield floor P)" 0.9 || { echo "grid floor precision below 90%" >&2; exit 1; }
awk_ge "$(gfield floor R)" 0.7 || { echo "grid floor recall below 70%" >&2; exit 1; }
awk_ge "$(gfield obstacle R)" 0.9 || { echo "grid obstacle recall below 90%" >&2; exit 1; }
grep -q '"drivability_grid"' "$work/eval.json" || { echo "JSON without the grid" >&2; exit 1; }
[ "$(ls "$work/img" | wc -l)" = 3 ] || { echo "expected 3 label pictures" >&2; exit 1; }
set +e
"$wf" eval "$work/img" 2> "$work/err.txt"
code=$?
set -e
[ "$code" != 0 ] && grep -q "no dataset sequence" "$work/err.txt" ||
  { echo "a folder without a dataset was not a clear error (exit $code)" >&2; exit 1; }
# One of its frames through `wayfind detect`: the camera.yaml gives the depth scale (5000).
seq="$work/ds/walk_stairs_down"
first=$(awk '!/^#/ { print $2; exit }' "$seq/depth.txt")
det=$("$wf" detect "$seq/$first" --intrinsics "$seq/camera.yaml" --rpy 0,20,0   --camera-height 1.3 --planes)
echo "$det"
echo "$det" | grep -q "^floor found" || { echo "detect found no floor" >&2; exit 1; }
echo "$det" | grep -Eq "^plane [0-9]+ floor: tilt 0\.[0-9]+ deg" ||
  { echo "detect listed no level floor plane" >&2; exit 1; }
rm -rf "$work"
echo "eval ok"
