#!/usr/bin/env bash
# wayfind record and live with OpenNI2's Dummy device: record a session, replay it, run live
# from it with a JY-901 byte stream, and name every missing device.
set -euo pipefail
wf=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
out=$("$wf" record --camera Dummy --frames 10 --out "$work/session")
echo "$out" | grep -q "recorded 10 frames" || { echo "record: $out" >&2; exit 1; }
test -f "$work/session/associations.txt" || { echo "no associations.txt" >&2; exit 1; }
test "$(ls "$work/session/depth" | wc -l)" -eq 10 || { echo "not 10 depth images" >&2; exit 1; }
out=$("$wf" replay "$work/session")
echo "$out" | grep -q "replayed 10 frames" || { echo "replay: $out" >&2; exit 1; }
# Live from the recorded folder, as a wheelchair: the Dummy's ball is no floor, so it stops.
out=$("$wf" live --camera "$work/session" --user wheelchair)
echo "$out" | grep -q "wheelchair: STOP" || { echo "live: $out" >&2; exit 1; }
echo "$out" | grep -q "10 frames" || { echo "live frames: $out" >&2; exit 1; }
# No such sound device: said once, and the session goes on.
out=$("$wf" live --camera "$work/session" --audio wayfind_no_such_device)
[ "$(echo "$out" | grep -c "no sound: ALSA device 'wayfind_no_such_device'")" = 1 ] ||
  { echo "live --audio: $out" >&2; exit 1; }
echo "$out" | grep -q "10 frames" || { echo "live --audio frames: $out" >&2; exit 1; }
# An .oni recording of the Dummy, played back at its pace by wayfind's own reader.
out=$("$wf" live --camera Dummy --frames 10 --record-oni "$work/dummy.oni")
test -f "$work/dummy.oni" || { echo "no .oni written: $out" >&2; exit 1; }
out=$("$wf" live --camera "$work/dummy.oni" --user wheelchair)
echo "$out" | grep -q "our reader" || { echo "live .oni: $out" >&2; exit 1; }
# The recorder keeps 10-12 of the frames read; they play 33 ms apart (within 10%).
n=$(echo "$out" | sed -nE 's/^([0-9]+) frames in ([0-9.]+) s.*/\1/p')
secs=$(echo "$out" | sed -nE 's/^([0-9]+) frames in ([0-9.]+) s.*/\2/p')
awk -v n="$n" -v s="$secs" 'BEGIN { exit !(n >= 9 && n <= 12 && s >= 0.9 * 0.0333 * (n - 1)) }' ||
  { echo "live .oni pace: $out" >&2; exit 1; }
echo "$out" | grep -q "wheelchair: STOP" || { echo "live .oni: $out" >&2; exit 1; }
# Missing devices: a clear message and exit code 3 each.
set +e
"$wf" live --camera Dummy --imu /dev/ttyNOPE0 > /dev/null 2> "$work/err1.txt"; c1=$?
"$wf" live --camera "$work/none.oni" > /dev/null 2> "$work/err2.txt"; c2=$?
set -e
test $c1 -eq 3 && grep -q "cannot open attitude sensor /dev/ttyNOPE0" "$work/err1.txt" ||
  { echo "missing IMU: code $c1: $(cat "$work/err1.txt")" >&2; exit 1; }
test $c2 -eq 3 && grep -q "no such recording" "$work/err2.txt" ||
  { echo "missing .oni: code $c2: $(cat "$work/err2.txt")" >&2; exit 1; }
echo "live ok"
