#!/bin/sh
# Command-line checks of the simulator executables that need no LCM.
# usage: cli_test.sh CASE EXECUTABLE FIXTURES_DIR
set -u
case_name=$1; exe=$2; fixtures=$3
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

case $case_name in
plant_error)
  "$exe" --plant "$fixtures/bad_missing_k.json" --road hump --speed-kmh 70 --duration 1 \
    --dump-road "$tmp/road.csv" 2>"$tmp/err"
  rc=$?
  cat "$tmp/err"
  [ $rc -eq 2 ] || fail "exit $rc, expected 2"
  grep -q '"K"' "$tmp/err" || fail "message does not name key K"
  grep -q 'bad_missing_k.json' "$tmp/err" || fail "message does not name the file"
  "$exe" --plant "$tmp/none.json" --road hump --speed-kmh 70 --duration 1 2>"$tmp/err2"
  rc=$?
  [ $rc -eq 2 ] || fail "missing file: exit $rc, expected 2"
  ;;
dump_road)
  # 0.5 s at 1 kHz x 4 sub-steps = 2000 rows plus a header, uniform in t, %.9e.
  "$exe" --plant "$fixtures/four_dof_pitch.json" --road iso --iso-class D --speed-kmh 72 \
    --duration 0.5 --substeps 4 --dump-road "$tmp/road.csv" || fail "exit $?"
  head -n 1 "$tmp/road.csv" | grep -qx 't,x_m,r0,rd0,r1,rd1' || fail "header: $(head -n 1 "$tmp/road.csv")"
  rows=$(($(wc -l <"$tmp/road.csv") - 1))
  [ "$rows" -eq 2000 ] || fail "$rows rows, expected 2000"
  sed -n 3p "$tmp/road.csv" | grep -Eq '^2\.500000000e-04,5\.000000000e-03,' || fail "row 2: $(sed -n 3p "$tmp/road.csv")"
  # Same seed, same road; another seed, another road.
  "$exe" --plant "$fixtures/four_dof_pitch.json" --road iso --iso-class D --speed-kmh 72 \
    --duration 0.5 --substeps 4 --dump-road "$tmp/road2.csv" || fail "exit $?"
  cmp -s "$tmp/road.csv" "$tmp/road2.csv" || fail "same seed gave a different road"
  "$exe" --plant "$fixtures/four_dof_pitch.json" --road iso --iso-class D --speed-kmh 72 \
    --duration 0.5 --substeps 4 --seed 2 --dump-road "$tmp/road3.csv" || fail "exit $?"
  cmp -s "$tmp/road.csv" "$tmp/road3.csv" && fail "another seed gave the same road"
  ;;
usage)
  "$exe" --help >"$tmp/help" || fail "--help exit $?"
  grep -q -- '--dump-road' "$tmp/help" || fail "--help does not list --dump-road"
  "$exe" --plant "$fixtures/two_dof_oscillator.json" --road bumpy --speed-kmh 70 --duration 1 2>"$tmp/err"
  rc=$?
  [ $rc -eq 2 ] || fail "unknown road: exit $rc"
  grep -q "bumpy" "$tmp/err" || fail "message does not name the value: $(cat "$tmp/err")"
  "$exe" --plant "$fixtures/two_dof_oscillator.json" --road hump --speed-kmh fast --duration 1 2>"$tmp/err"
  [ $? -eq 2 ] || fail "bad number accepted"
  grep -q -- "--speed-kmh" "$tmp/err" || fail "message does not name the option"
  "$exe" --plant "$fixtures/two_dof_oscillator.json" --road hump --speed-kmh 70 --duration 1 \
    --sensor-noise 0.1 0.2 0.3 --dump-road "$tmp/x.csv" 2>"$tmp/err"
  [ $? -eq 2 ] || fail "3 noise sigmas for 2 sensors accepted"
  ;;
inproc)
  "$exe" --plant "$fixtures/two_dof_oscillator.json" --road hump --speed-kmh 70 --duration 3 \
    --controller passive --summary-json "$tmp/s.json" --truth-csv "$tmp/truth.csv" || fail "exit $?"
  cat "$tmp/s.json"
  grep -q '"steps": 3000' "$tmp/s.json" || fail "steps"
  grep -q '"commands_missing": 0,' "$tmp/s.json" || fail "commands missing"
  [ $(($(wc -l <"$tmp/truth.csv") - 1)) -eq 3000 ] || fail "truth rows"
  "$exe" --plant "$fixtures/two_dof_oscillator.json" --road hump --speed-kmh 70 --duration 1 \
    --controller no_such_design 2>"$tmp/err"
  [ $? -eq 2 ] || fail "unknown controller accepted"
  grep -q no_such_design "$tmp/err" || fail "message does not name the controller"
  ;;
earthquake)
  # Default duration = scaled record (4 x 0.02 x 0.2 = 0.016 s) + 2 s: 2016 periods, 1 sub-step.
  rec="$fixtures/record_small.txt"
  "$exe" --plant "$fixtures/building_mr.json" --road earthquake --record "$rec" --record-dt 0.02 \
    --time-scale 0.2 --substeps 1 --dump-road "$tmp/eq.csv" || fail "exit $?"
  head -n 1 "$tmp/eq.csv" | grep -qx 't,x_m,ag' || fail "header: $(head -n 1 "$tmp/eq.csv")"
  rows=$(($(wc -l <"$tmp/eq.csv") - 1))
  [ "$rows" -eq 2016 ] || fail "$rows rows, expected 2016"
  sed -n 3p "$tmp/eq.csv" | grep -Eq '^1\.000000000e-03,0\.000000000e\+00,1\.250000000e-01$' \
    || fail "row 2: $(sed -n 3p "$tmp/eq.csv")"
  sed -n 6p "$tmp/eq.csv" | grep -Eq ',5\.000000000e-01$' || fail "row 5: $(sed -n 6p "$tmp/eq.csv")"
  # In g: 9.80665 times.
  "$exe" --plant "$fixtures/building_mr.json" --road earthquake --record "$rec" --record-dt 0.02 \
    --time-scale 0.2 --record-units g --duration 0.01 --substeps 1 --dump-road "$tmp/eqg.csv" || fail "exit $?"
  sed -n 6p "$tmp/eqg.csv" | grep -Eq ',4\.903325000e\+00$' || fail "g row 5: $(sed -n 6p "$tmp/eqg.csv")"
  # A bad record names the file and the line; a plant without Bg is refused.
  "$exe" --plant "$fixtures/building_mr.json" --road earthquake --record "$fixtures/record_bad.txt" \
    --record-dt 0.02 --time-scale 0.2 --dump-road "$tmp/x.csv" 2>"$tmp/err"
  rc=$?
  cat "$tmp/err"
  [ $rc -eq 2 ] || fail "bad record: exit $rc"
  grep -q 'record_bad.txt' "$tmp/err" && grep -q 'line 3' "$tmp/err" || fail "message: $(cat "$tmp/err")"
  "$exe" --plant "$fixtures/two_dof_oscillator.json" --road earthquake --record "$rec" --record-dt 0.02 \
    --time-scale 0.2 --dump-road "$tmp/x.csv" 2>"$tmp/err"
  [ $? -eq 2 ] || fail "vehicle plant under an earthquake accepted"
  grep -q 'Bg' "$tmp/err" || fail "message: $(cat "$tmp/err")"
  "$exe" --plant "$fixtures/building_mr.json" --road earthquake --record "$rec" --time-scale 0.2 \
    --dump-road "$tmp/x.csv" 2>"$tmp/err"
  [ $? -eq 2 ] || fail "missing --record-dt accepted"
  grep -q -- '--record-dt' "$tmp/err" || fail "message: $(cat "$tmp/err")"
  ;;
mr_char)
  "$exe" --plant "$fixtures/building_mr.json" --voltages 0,2.25 --cycles 2 --csv "$tmp/c.csv" \
    --summary-json "$tmp/c.json" >"$tmp/out" || fail "exit $?"
  cat "$tmp/out" "$tmp/c.json"
  head -n 1 "$tmp/c.csv" | grep -qx 'voltage,t,x,x_dot,force' || fail "header: $(head -n 1 "$tmp/c.csv")"
  rows=$(($(wc -l <"$tmp/c.csv") - 1))
  [ "$rows" -eq 802 ] || fail "$rows rows, expected 2 x 401 (the last cycle, both ends)"
  sed -n 2p "$tmp/c.csv" | grep -Eq '^0,0\.4,' || fail "first row: $(sed -n 2p "$tmp/c.csv")"
  [ "$(grep -c '^2\.25,' "$tmp/c.csv")" -eq 401 ] || fail "2.25 V rows"
  grep -q '"peak_force": \[' "$tmp/c.json" || fail "summary json"
  grep -q '^voltage 2.25 V: force' "$tmp/out" || fail "summary line"
  "$exe" --plant "$fixtures/building_mr.json" --voltages 1 --cycles 2 --all-cycles --csv "$tmp/a.csv" \
    >/dev/null || fail "--all-cycles exit $?"
  head -n 1 "$tmp/a.csv" | grep -qx 'voltage,t,x,x_dot,force,cycle' || fail "all-cycles header"
  [ $(($(wc -l <"$tmp/a.csv") - 1)) -eq 801 ] || fail "all-cycles rows"
  "$exe" --plant "$fixtures/two_dof_oscillator.json" 2>"$tmp/err"
  [ $? -eq 2 ] || fail "ideal_force actuator accepted"
  grep -q 'not mr_damper' "$tmp/err" || fail "message: $(cat "$tmp/err")"
  "$exe" --plant "$fixtures/building_mr.json" --actuator 3 2>"$tmp/err"
  [ $? -eq 2 ] || fail "actuator 3 accepted"
  "$exe" --plant "$fixtures/building_mr.json" --frequency 3 --sample 1e-3 2>"$tmp/err"
  [ $? -eq 2 ] || fail "a cycle of 333.3 samples accepted"
  "$exe" --help | grep -q -- '--voltages' || fail "--help"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
