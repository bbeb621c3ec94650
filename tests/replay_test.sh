#!/usr/bin/env bash
# A dataset written by `wayfind dataset` replays through `wayfind replay` with feedback.
set -euo pipefail
wf=$1
work=$2
rm -rf "$work"
"$wf" dataset walk_stairs_down --frames 90 --out "$work" > /dev/null 2>&1
out=$("$wf" replay "$work/walk_stairs_down" --camera-height 1.3)
echo "$out"
echo "$out" | grep -q "replayed 90 frames" || { echo "not all frames replayed" >&2; exit 1; }
echo "$out" | grep -q "Stairs going down" || { echo "no stairs warning on replay" >&2; exit 1; }
if "$wf" replay "$work/no_such_sequence" 2> "$work/err.txt"; then
  echo "a missing folder was accepted" >&2
  exit 1
fi
grep -q "not a folder" "$work/err.txt"
rm -rf "$work"
echo "replay ok"
