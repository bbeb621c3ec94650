#!/usr/bin/env bash
# Careless and hostile input: every case is refused with its file (and line and field), the
# documented exit code, no abort, no hang, nothing written outside the output folder, nothing
# overwritten through a planted symlink.
# Usage: hostile_input_test.sh WAYFIND WORKDIR FIXTURES
set -uo pipefail
wf=$1
work=$2
fx=$3
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
# expect CODE PATTERN CMD...: exit CODE (never a signal), stderr matching PATTERN, in 60 s.
expect() {
  local code=$1 pattern=$2
  shift 2
  timeout 60 "$@" > "$work/out.txt" 2> "$work/err.txt"
  local got=$?
  [ "$got" = 124 ] && fail "hung: $*"
  [ "$got" -ge 128 ] && fail "died of signal $((got - 128)): $* ($(head -c 300 "$work/err.txt"))"
  [ "$got" = "$code" ] || fail "exit $got, not $code: $* ($(head -c 300 "$work/err.txt"))"
  grep -qE -- "$pattern" "$work/err.txt" || fail "message without '$pattern': $* ($(head -c 300 "$work/err.txt"))"
}
scenario() { # NAME BODY: a scenario on the bundled corridor
  printf 'scene: corridor\n%s\n' "$2" > "$work/$1.yaml"
}

# Paths that escape their folder.
scenario escape $'name: ../../escaped\nwalker: {start: start, goal: goal}'
expect 1 "escape.yaml:[0-9]+: field 'scenario.name'" "$wf" dataset "$work/escape.yaml" --frames 2 --out "$work/ds"
[ -e "$work/../escaped" ] && fail "wrote outside --out"
scenario abs $'name: /tmp/wayfind_escaped\nwalker: {start: start, goal: goal}'
expect 1 "field 'scenario.name'" "$wf" dataset "$work/abs.yaml" --frames 2 --out "$work/ds"
printf 'elements:\n  - type: mesh\n    file: /etc/passwd\n' > "$work/mesh_abs.yaml"
expect 1 "mesh_abs.yaml:3: field 'elements\[0\].file': mesh file: '/etc/passwd' is absolute" "$wf" scenes check "$work/mesh_abs.yaml"
printf 'elements:\n  - type: mesh\n    file: ../../../etc/passwd\n' > "$work/mesh_up.yaml"
expect 1 "leads outside" "$wf" scenes check "$work/mesh_up.yaml"
long=$(printf 'a%.0s' $(seq 1 300))
printf 'elements:\n  - type: mesh\n    file: %s.obj\n' "$long" > "$work/mesh_long.yaml"
expect 1 "mesh_long.yaml:3: field 'elements\[0\].file'" "$wf" scenes check "$work/mesh_long.yaml"
mkdir -p "$work/loop" && ln -sf loop2 "$work/loop/loop1" && ln -sf loop1 "$work/loop/loop2"
printf 'elements:\n  - type: mesh\n    file: loop1/m.obj\n' > "$work/loop/mesh_loop.yaml"
expect 1 "mesh_loop.yaml:3: field 'elements\[0\].file'" "$wf" scenes check "$work/loop/mesh_loop.yaml"

# Accepted nonsense.
printf 'elements:\n  - type: box\n    size: [1e300, 1, 1]\n' > "$work/huge.yaml"
expect 1 "huge.yaml:3: field 'elements\[0\].size': magnitude above" "$wf" scenes check "$work/huge.yaml"
printf 'elements:\n  - type: box\n    size: [1, 1, 1]\n    size: [2, 2, 2]\n' > "$work/dup.yaml"
expect 1 "dup.yaml:4: field 'elements\[0\].size': given twice" "$wf" scenes check "$work/dup.yaml"
printf 'name: "bad\\e[31mred"\nelements:\n  - type: box\n    size: [1, 1, 1]\n' > "$work/esc.yaml"
expect 1 'esc.yaml:1: field .scene.name.: not UTF-8 text, or has control characters' "$wf" scenes check "$work/esc.yaml"
grep -q $'\e' "$work/err.txt" && fail "a terminal escape reached the message"
printf 'name: "\xff\xfe"\nelements:\n  - type: box\n    size: [1, 1, 1]\n' > "$work/utf.yaml"
expect 1 "utf.yaml:1: field 'scene.name'" "$wf" scenes check "$work/utf.yaml"
scenario nanwp $'walker:\n  start: start\n  goal: {position: [.nan, 0, 0]}'
expect 1 "nanwp.yaml:[0-9]+: field '.*position': must be finite" "$wf" run "$work/nanwp.yaml" --out "$work/r"
scenario rate $'walker: {start: start, goal: goal}\nphysics_rate_hz: 1e9'
expect 1 "rate.yaml:[0-9]+: field 'scenario.physics_rate_hz'" "$wf" dataset "$work/rate.yaml" --frames 2 --out "$work/ds"
# 30 levels of aliases doubling each time: 2^30 boxes if expanded.
{
  echo 'a0: &a0 {type: box, size: [0.1, 0.1, 0.1]}'
  for i in $(seq 1 30); do echo "a$i: &a$i [*a$((i - 1)), *a$((i - 1))]"; done
  echo 'elements: *a30'
} > "$work/bomb.yaml"
expect 1 "bomb.yaml:[0-9]+: the file expands to more than" "$wf" scenes check "$work/bomb.yaml"
{
  echo 'elements:'
  for i in $(seq 1 70000); do echo '  - {type: bump, size: [0.1, 0.1, 0.02]}'; done
} > "$work/many.yaml"
expect 1 "many.yaml:[0-9]+: field 'scene.elements'" "$wf" scenes check "$work/many.yaml"
expect 2 "more than 6 values" "$wf" render corridor --pose 0,0,1.3,0,20,0,5 --out "$work/p"
expect 2 "frames" "$wf" dataset walk_corridor --frames 0 --out "$work/ds"
expect 2 "frames" "$wf" dataset walk_corridor --frames -5 --out "$work/ds"
expect 2 "duration" "$wf" live --camera "$work" --duration nan
expect 2 "frames" "$wf" live --camera "$work" --frames -5

# A dataset to break.
"$wf" dataset walk_corridor --frames 20 --out "$work/good" > /dev/null 2>&1 || fail "dataset"
seq_dir=$work/good/walk_corridor
# Resume: a changed scenario is refused; more frames extend the run to what one run gives.
sed 's/^duration:.*/duration: 9/' "$seq_dir/scenario.yaml" > "$work/walk_corridor.yaml"
grep -q '^scene:' "$work/walk_corridor.yaml" || fail "no scene line"
sed -i 's|^scene: .*|scene: corridor|' "$work/walk_corridor.yaml"
expect 3 "another scenario, scene, camera or program version" "$wf" dataset "$work/walk_corridor.yaml" --frames 20 --out "$work/good"
"$wf" dataset walk_corridor --frames 30 --out "$work/good" > /dev/null 2>&1 || fail "extending"
"$wf" dataset walk_corridor --frames 30 --out "$work/once" > /dev/null 2>&1 || fail "30 frames"
diff -r "$work/good" "$work/once" > /dev/null || fail "20 then 30 frames differs from 30 at once"
expect 3 "would shrink it" "$wf" dataset walk_corridor --frames 10 --out "$work/good"
# Writes never follow a planted symlink.
echo precious > "$work/victim"
"$wf" dataset walk_corridor --frames 3 --out "$work/planted" > /dev/null 2>&1 || fail "dataset"
rm -rf "$work/planted/walk_corridor"
mkdir -p "$work/planted/walk_corridor/depth" "$work/planted/walk_corridor/imu0"
for f in .fingerprint.tmp depth.txt.tmp truth.json.tmp camera.yaml.tmp imu0/data.csv.tmp; do
  ln -s "$work/victim" "$work/planted/walk_corridor/$f"
done
rm -f "$work/planted/walk_corridor/.fingerprint"
expect 3 "not a sequence of this program" "$wf" dataset walk_corridor --frames 3 --out "$work/planted"
[ "$(cat "$work/victim")" = precious ] || fail "a symlink was followed"
# Eval and replay on broken copies.
cp -r "$seq_dir" "$work/short"
head -n 8 "$seq_dir/groundtruth.txt" > "$work/short/groundtruth.txt"
expect 1 "groundtruth.txt: no pose within 1 ms of frame" "$wf" eval "$work/short" --no-color-floor
cp -r "$seq_dir" "$work/order"
awk 'NR == 5 { l = $0; next } NR == 6 { print; print l; next } { print }' "$seq_dir/associations.txt" > "$work/order/associations.txt"
expect 1 "associations.txt:6: time stamp .* is not after" "$wf" replay "$work/order"
cp -r "$seq_dir" "$work/labels"
first=$(ls "$work/labels/labels" | head -n 1)
cp "$fx/plain16.png" "$work/labels/labels/$first"
expect 1 "labels of 40x30 for a depth frame of 640x480" "$wf" eval "$work/labels" --no-color-floor
cp -r "$seq_dir" "$work/huge"
first=$(ls "$work/huge/depth" | head -n 1)
cp "$fx/huge_header.png" "$work/huge/depth/$first"
expect 1 "image size 30000x30000 out of range" "$wf" replay "$work/huge"
cp -r "$seq_dir" "$work/fifo"
first=$(ls "$work/fifo/depth" | head -n 1)
rm "$work/fifo/depth/$first" && mkfifo "$work/fifo/depth/$first"
expect 1 "not a regular file" "$wf" replay "$work/fifo"
cp -r "$seq_dir" "$work/att"
sed -i '3s/,[^,]*$/,nan/' "$work/att/imu0/attitude.csv"
expect 1 "attitude.csv:3: number must be finite" "$wf" replay "$work/att"
cp -r "$seq_dir" "$work/stamp"
sed -i '3s/^[0-9]*/99999999999999999999999/' "$work/stamp/imu0/data.csv"
expect 1 "data.csv:3: bad time stamp" "$wf" replay "$work/stamp"
# A flood of bytes on the attitude port never starves the loop or the stop request.
timeout 60 "$wf" live --camera "$seq_dir" --imu /dev/zero --frames 10 > "$work/out.txt" 2>&1
[ $? = 0 ] || fail "live with /dev/zero: $(tail -c 300 "$work/out.txt")"
"$wf" live --camera "$seq_dir" --imu /dev/urandom > /dev/null 2>&1 &
pid=$!
sleep 2
kill -INT "$pid"
for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
kill -0 "$pid" 2>/dev/null && { kill -9 "$pid"; fail "live ignored SIGINT with /dev/urandom"; }
# Stack parameters on the closed loop and the replay: a bad value, a misspelt key and an
# unknown method are named before anything runs.
printf 'planes:\n  method: ransac\n  ransac_probability: 1.5\n' > "$work/p_bad.yaml"
expect 1 "p_bad.yaml: planes: ransac_probability must be in" "$wf" run walk_corridor --params "$work/p_bad.yaml" --out "$work/run_p"
printf 'smoothness:\n  rough_sigmaa_m: 1\n' > "$work/p_key.yaml"
expect 1 "p_key.yaml:2: field 'smoothness.rough_sigmaa_m': unknown key" "$wf" sweep walk_corridor --params "$work/p_key.yaml"
expect 1 "unknown plane method 'cellz'" "$wf" run walk_corridor --method cellz --out "$work/run_m"
expect 2 "depth-format" "$wf" detect "$work/p_key.yaml" --depth-format mm
echo "hostile input ok"
