#!/usr/bin/env bash
# `--camera` on dataset: a RealSense replaces the scenario's Kinect, and a camera.yaml with a
# barrel lens is rendered through it, recorded in the dataset's camera.yaml and undistorted by
# the stack (the floor stays whole); read as a pinhole, the same frames lose the floor's edges.
set -euo pipefail
wf=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
"$wf" dataset walk_corridor --camera realsense --frames 3 --out "$work/rs" > /dev/null 2>&1
cam=$work/rs/walk_corridor/camera.yaml
grep -q "^model: realsense$" "$cam" && grep -q "^noise: realsense$" "$cam" &&
  grep -q "^fx: 385$" "$cam" || { echo "--camera realsense not applied:" >&2; cat "$cam" >&2; exit 1; }
printf 'width: 640\nheight: 480\nfx: 576\nfy: 576\ncx: 319.5\ncy: 239.5\nk1: -0.28\nk2: 0.09\np1: 0.0012\np2: -0.0008\n' > "$work/lens.yaml"
"$wf" dataset walk_corridor --camera "$work/lens.yaml" --frames 45 --out "$work/lens" > /dev/null 2>&1
grep -q "^k1: -0.28$" "$work/lens/walk_corridor/camera.yaml" || { echo "k1 not recorded" >&2; exit 1; }
field() { echo "$1" | awk -v row="$2" -v key="$3" '$1 == row { for (i = 2; i < NF; ++i) if ($i == key) print $(i + 1) }'; }
awk_ge() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a >= b) }'; }
with=$("$wf" eval "$work/lens" --no-color-floor)
echo "$with"
awk_ge "$(field "$with" floor recall)" 0.95 || { echo "floor recall under 95% through the lens" >&2; exit 1; }
awk_ge "$(field "$with" floor precision)" 0.98 || { echo "floor precision under 98% through the lens" >&2; exit 1; }
sed -i '/^k1\|^k2\|^p1\|^p2/d' "$work/lens/walk_corridor/camera.yaml"
without=$("$wf" eval "$work/lens" --no-color-floor)
echo "$without"
awk_ge 0.8 "$(field "$without" floor recall)" || { echo "the lens made no difference" >&2; exit 1; }
set +e
"$wf" dataset walk_corridor --camera nosuch --frames 3 --out "$work/bad" 2> "$work/err.txt"
code=$?
set -e
[ "$code" = 2 ] && grep -q "unknown camera 'nosuch'" "$work/err.txt" ||
  { echo "bad --camera: exit $code" >&2; cat "$work/err.txt" >&2; exit 1; }
echo OK
