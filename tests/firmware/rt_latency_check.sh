#!/bin/sh
# damperctl-fw --mode realtime --latency-json: about 1 s at FW_RATE_HZ, then SIGTERM; the file must
# hold the wake-up latency quantiles and roughly 1000 periods (run inside scripts/netns-run).
set -u
fw=$1 out=$2
rm -f "$out"
"$fw" --controller passive --mode realtime --lcm-url "udpm://239.255.76.67:7713?ttl=0" --latency-json "$out" \
  --status-every 0 2>"$out.err" &
pid=$!
sleep 1.2
kill -TERM $pid
wait $pid
rc=$?
cat "$out.err"
[ $rc -eq 0 ] || { echo "damperctl-fw exited $rc"; exit 1; }
[ -f "$out" ] || { echo "no $out"; exit 1; }
cat "$out"
for key in '"wakeup_latency_us": {"p50": ' '"p99": ' '"p999": ' '"max": ' '"overruns": ' '"sched_fifo": '; do
  grep -q "$key" "$out" || { echo "missing $key"; exit 1; }
done
steps=$(sed 's/.*"steps": \([0-9]*\).*/\1/' "$out")
[ "$steps" -ge 500 ] && [ "$steps" -le 1500 ] || { echo "steps $steps not about 1000"; exit 1; }
grep -q "real time: " "$out.err" || { echo "no real-time set-up message on stderr"; exit 1; }
echo "ok: $steps periods"
