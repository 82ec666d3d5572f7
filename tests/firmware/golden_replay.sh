#!/bin/sh
# Golden-log regression of the firmware core (issue 6; tests/golden/README.md).
#   golden_replay.sh all REPLAY GOLDEN_DIR      every golden log replays with exit 0 (stale: exit 3,
#                                               "make golden"; missing logs: fail)
#   golden_replay.sh perturbed REPLAY LOG SPEC  the replay with --perturb-gain SPEC must exit 1
set -u
mode=$1 replay=$2
if [ "$mode" = all ]; then
  dir=$3 n=0 bad=0
  for log in "$dir"/*.lcmlog; do
    [ -f "$log" ] || { echo "no golden logs in $dir: run 'make golden'"; exit 1; }
    n=$((n + 1))
    out=$("$replay" "$log" --quiet 2>&1); rc=$?
    case $rc in
      0) echo "PASS  $(basename "$log")" ;;
      3) echo "STALE $(basename "$log"): $out"; bad=$((bad + 1)) ;;
      *) echo "FAIL  $(basename "$log") (exit $rc):"; echo "$out"; bad=$((bad + 1)) ;;
    esac
  done
  echo "$n golden logs, $bad failed"
  [ "$bad" -eq 0 ] || { echo "stale logs: the designs changed since they were recorded; run 'make golden'"; exit 1; }
  exit 0
fi
log=$3 spec=$4
out=$("$replay" "$log" --perturb-gain "$spec" --max-print 3 2>&1); rc=$?
echo "$out"
if [ $rc -eq 1 ] && echo "$out" | grep -q "^FAIL"; then
  echo "as intended: the altered gain ($spec) makes the replay fail"
  exit 0
fi
echo "the replay with an altered gain ($spec) exited $rc, expected 1 (mismatch)"
exit 1
