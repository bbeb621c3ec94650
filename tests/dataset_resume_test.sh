#!/usr/bin/env bash
# kill -9 in the middle of `wayfind dataset`, then a rerun, gives a dataset identical to an
# uninterrupted one; so does the same with --jobs 2, killed and resumed with one job.
# Usage: dataset_resume_test.sh WAYFIND WORKDIR
set -euo pipefail
wf=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
args=(dataset walk_stairs_down walk_corridor --frames 45)
"$wf" "${args[@]}" --out "$work/clean" > /dev/null 2>&1
"$wf" "${args[@]}" --jobs 2 --out "$work/jobs" > /dev/null 2>&1
if ! diff -r "$work/clean" "$work/jobs"; then
  echo "the dataset made with --jobs 2 differs from the one made with one job" >&2
  exit 1
fi
"$wf" "${args[@]}" --jobs 2 --out "$work/killed" > /dev/null 2>&1 &
pid=$!
# Wait until the first sequence is part-way, then kill without warning.
for _ in $(seq 1 600); do
  n=$(ls "$work/killed/walk_stairs_down/depth" 2>/dev/null | grep -c '\.png$' || true)
  [ "$n" -ge 12 ] && break
  sleep 0.02
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if [ -e "$work/killed/walk_stairs_down/.complete" ]; then
  echo "the run finished before it could be killed" >&2
  exit 1
fi
echo "killed after $(ls "$work/killed/walk_stairs_down/depth" | grep -c '\.png$') frames"
"$wf" "${args[@]}" --out "$work/killed" > /dev/null 2>&1
if ! diff -r "$work/clean" "$work/killed"; then
  echo "resumed dataset differs from the uninterrupted one" >&2
  exit 1
fi
leftover=$(find "$work/killed" -name '*.tmp*' | wc -l)
[ "$leftover" -eq 0 ] || { echo "temporary files left: $leftover" >&2; exit 1; }
echo "resumed dataset identical to the uninterrupted one"
rm -rf "$work"
