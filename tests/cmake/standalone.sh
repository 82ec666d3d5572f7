#!/bin/sh
# usage: standalone.sh SOURCE_DIR FRESH_BUILD_DIR LCM_PREFIX [TARGET...]
# Configures SOURCE_DIR into an empty FRESH_BUILD_DIR with only -DCMAKE_PREFIX_PATH=LCM_PREFIX, builds
# TARGETs (default: everything) and checks what a stand-alone build must give.
set -u
src=$1 dir=$2 prefix=$3
shift 3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$dir"
cmake -S "$src" -B "$dir" -DCMAKE_PREFIX_PATH="$prefix" >"$dir.configure.log" 2>&1 \
  || { cat "$dir.configure.log"; fail "cmake -S $src -B $dir -DCMAKE_PREFIX_PATH=$prefix"; }
# lcm came from the wheel's lcmConfig.cmake under the prefix given, not from a hint of the Makefile
lcm_dir=$(sed -n 's/^lcm_DIR:PATH=//p' "$dir/CMakeCache.txt")
[ "$(cd "$lcm_dir" && pwd -P)" = "$(cd "$prefix/lib/lcm/cmake" && pwd -P)" ] \
  || fail "lcm_DIR is '$lcm_dir', expected $prefix/lib/lcm/cmake"
if [ $# -eq 0 ]; then
  cmake --build "$dir" -j 2 >"$dir.build.log" 2>&1 || { tail -50 "$dir.build.log"; fail "cmake --build $dir"; }
else
  for t in "$@"; do
    cmake --build "$dir" --target "$t" -j 2 >>"$dir.build.log" 2>&1 || { tail -50 "$dir.build.log"; fail "cmake --build $dir --target $t"; }
  done
fi
# lcm-gen ran from CMake into the build tree (lcm_wrap_types), one C source per type of lcmtypes/
for f in "$src"/lcmtypes/*.lcm; do
  t=$(basename "$f" .lcm)
  [ -s "$dir/lcmgen/c/damperctl_msgs_$t.c" ] || fail "lcm-gen output $dir/lcmgen/c/damperctl_msgs_$t.c missing"
done
# the firmware program runs and lists the generated designs
fw=$dir/firmware/damperctl-fw
"$fw" --list >"$dir.list.txt" 2>&1 || { cat "$dir.list.txt"; fail "$fw --list"; }
grep -Eq "nx=[0-9]+ ny=[0-9]+ nu=[0-9]+" "$dir.list.txt" || fail "$fw --list printed no design"
# warnings: errors for the firmware by default, not for the host side unless DAMPERCTL_WERROR
grep -q -- "-Werror" "$dir/firmware/CMakeFiles/damperctl_fw_core.dir/flags.make" \
  || fail "firmware core built without -Werror"
if grep -q -- "-Werror" "$dir/sim/CMakeFiles/damperctl_sim.dir/flags.make"; then
  fail "sim built with -Werror although DAMPERCTL_WERROR is OFF"
fi
echo "standalone CMake build in $dir: OK"
