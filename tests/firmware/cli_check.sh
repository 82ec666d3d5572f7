#!/bin/sh
# usage: cli_check.sh EXPECTED_RC REGEX COMMAND [ARGS...]
# Runs COMMAND; passes when its exit code is EXPECTED_RC and its stdout+stderr match REGEX.
expected_rc=$1; regex=$2; shift 2
out=$("$@" 2>&1); rc=$?
printf '%s\n' "$out"
if [ "$rc" -ne "$expected_rc" ]; then
  echo "cli_check: exit code $rc, expected $expected_rc" >&2; exit 1
fi
if ! printf '%s\n' "$out" | grep -Eq -e "$regex"; then
  echo "cli_check: output does not match /$regex/" >&2; exit 1
fi
