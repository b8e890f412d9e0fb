#!/usr/bin/env bash
# Runs every cmocka test binary given and every tests/it_*.sh script, keeps
# each one's output in $MM_BUILD/test-logs/, prints failures in full, and ends
# with one summary line "N passed, N failed, N skipped". A script that exits 77
# was skipped (it says why). Exit status 1 if anything failed.
#   tests/run.sh BIN...                the binaries, then every tests/it_*.sh (make test)
#   tests/run.sh --only BIN|SCRIPT...  just those (a quick rerun of one test)
set -u
BUILD=${MM_BUILD:-build}
LOGS=$BUILD/test-logs
mkdir -p "$LOGS"
export LCM_DEFAULT_URL=memq://   # safety net: never multicast from a test
export MM_BUILD=$BUILD MM_DATA=${MM_DATA:-$(cd "$(dirname "$0")/../.." && pwd)/shared/data}
export CMOCKA_MESSAGE_OUTPUT=stdout
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
TIMEOUT=${MM_TEST_TIMEOUT:-600}
pass=0 fail=0 skip=0 failed_names=()

run_one() { # name, command...
  local name=$1; shift
  local log=$LOGS/$name.log
  local t0=$SECONDS
  timeout -k 5 "$TIMEOUT" "$@" >"$log" 2>&1
  local rc=$?
  local p f
  p=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' "$log" | tail -1)
  f=$(sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' "$log" | tail -1)
  if [ $rc -eq 77 ]; then
    skip=$((skip + 1))
    echo "skip $name: $(grep -m1 -i 'skip' "$log")"
    return
  fi
  if [ -z "$p" ] && [ -z "$f" ]; then   # not cmocka: a script is one test
    if [ $rc -eq 0 ]; then p=1; f=0; else p=0; f=1; fi
  fi
  p=${p:-0}; f=${f:-0}
  if [ $rc -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi  # crashed or timed out
  pass=$((pass + p)); fail=$((fail + f))
  if [ "$f" -ne 0 ]; then
    failed_names+=("$name")
    echo "---- FAIL $name (rc=$rc, $((SECONDS - t0))s) ----"; tail -n 60 "$log"; echo "----"
  else
    echo "ok   $name ($p, $((SECONDS - t0))s)"
  fi
}

only=0
if [ "${1:-}" = "--only" ]; then only=1; shift; fi
for t in "$@"; do
  case $t in
    *.sh) [ -f "$t" ] && run_one "$(basename "$t" .sh)" bash "$t" ;;
    *) [ -x "$t" ] && run_one "$(basename "$t")" "$t" ;;
  esac
done
if [ "$only" -eq 0 ]; then
  for s in "$(dirname "$0")"/it_*.sh; do
    [ -f "$s" ] && run_one "$(basename "$s" .sh)" bash "$s"
  done
fi

echo "[$BUILD] ${failed_names[*]:+failed: ${failed_names[*]}}"
echo "tests: $pass passed, $fail failed, $skip skipped"
[ "$fail" -eq 0 ]
