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
# The belt's lines (docs/belt.md) go to a file: the stairs ahead drive the front motor, and the
# session ends with every motor off.
"$wf" replay "$work/walk_stairs_down" --camera-height 1.3 --belt "$work/belt.txt" > /dev/null
grep -Eq '^BELT( [0-9]+){3} [1-9][0-9]*( [0-9]+){10}$' "$work/belt.txt" ||
  { echo "no belt line with the front motor on" >&2; exit 1; }
[ "$(tail -n 1 "$work/belt.txt")" = "BELT 0 0 0 0 0 0 0 0 0 0 0 0 0 0" ] ||
  { echo "the belt was not switched off at the end" >&2; exit 1; }
# The guide's sound to a WAV file: stereo at 22050 Hz, every sound at its recorded time (so two
# replays give the same bytes), at least the sequence's 3 s long, written under a temporary name.
"$wf" replay "$work/walk_stairs_down" --camera-height 1.3 --audio "$work/a.wav" > "$work/a.txt"
grep -q "audio: sound to $work/a.wav, 22050 Hz stereo" "$work/a.txt" ||
  { echo "replay --audio: $(cat "$work/a.txt")" >&2; exit 1; }
test -f "$work/a.wav" && test ! -e "$work/a.wav.part" || { echo "no a.wav" >&2; exit 1; }
[ "$(od -An -tu2 -j22 -N2 "$work/a.wav" | tr -d ' ')" = 2 ] || { echo "a.wav not stereo" >&2; exit 1; }
[ "$(od -An -tu4 -j24 -N4 "$work/a.wav" | tr -d ' ')" = 22050 ] || { echo "a.wav rate" >&2; exit 1; }
[ "$(stat -c %s "$work/a.wav")" -ge $((44 + 29 * 2205 * 4)) ] || { echo "a.wav short" >&2; exit 1; }
"$wf" replay "$work/walk_stairs_down" --camera-height 1.3 --audio "$work/b.wav" > /dev/null
cmp "$work/a.wav" "$work/b.wav" || { echo "two replays, two audio files" >&2; exit 1; }
set +e
"$wf" replay "$work/walk_stairs_down" --audio /nonexistent_dir/a.wav > /dev/null 2> "$work/err.txt"
code=$?
set -e
[ "$code" = 3 ] && grep -q "audio file /nonexistent_dir/a.wav: cannot write" "$work/err.txt" ||
  { echo "a bad audio path was not a clear error (exit $code)" >&2; exit 1; }
set +e
"$wf" replay "$work/walk_stairs_down" --belt /nonexistent_dir/belt 2> "$work/err.txt"
code=$?
set -e
[ "$code" = 3 ] && grep -q "cannot open belt /nonexistent_dir/belt" "$work/err.txt" ||
  { echo "a bad belt path was not a clear error (exit $code)" >&2; exit 1; }
if "$wf" replay "$work/no_such_sequence" 2> "$work/err.txt"; then
  echo "a missing folder was accepted" >&2
  exit 1
fi
grep -q "not a folder" "$work/err.txt"
rm -rf "$work"
echo "replay ok"
