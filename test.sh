#!/usr/bin/env bash
# animz tests: ./test.sh   (exit status non-zero if any build or test fails)
#   1. setup: the Debian packages and data (scripts/setup.sh), skipped when already there
#   2. Release build in build/ with -Werror, then ctest
#   3. AddressSanitizer + UndefinedBehaviorSanitizer build in build-asan/ (no viewer, no bench), then ctest
#   4. the runtime alone (-DANIMZ_RUNTIME_ONLY=ON) in build-runtime/: builds with no third-party library, and
#      tests/consumer builds and runs against its install
# ANIMZ_JOBS (default 2) sets build and ctest parallelism; ANIMZ_SKIP_ASAN=1 skips step 3 for a quick local run.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh

PASSED=0
FAILED=0
SKIPPED=0
FAILED_SUITES=()

# run_ctest DIR LABEL: runs DIR's tests and adds their counts (read from ctest's JUnit report) to the totals.
run_ctest() {
  local dir=$1 label=$2 report rc=0
  report="$PWD/$dir/animz-ctest.xml"
  rm -f "$report"
  ctest --test-dir "$dir" --output-on-failure -j"$ANIMZ_JOBS" --output-junit "$report" || rc=$?
  local tests=0 failures=0 skipped=0 line
  if [[ -f "$report" ]]; then
    # ctest spreads the <testsuite> attributes over several lines.
    line=$(head -c 4096 "$report" | tr '\n\t' '  ' | grep -m1 -o '<testsuite [^>]*>' || true)
    tests=$(sed -n 's/.* tests="\([0-9]*\)".*/\1/p' <<<"$line")
    failures=$(sed -n 's/.* failures="\([0-9]*\)".*/\1/p' <<<"$line")
    skipped=$(sed -n 's/.* skipped="\([0-9]*\)".*/\1/p' <<<"$line")
  fi
  tests=${tests:-0} failures=${failures:-0} skipped=${skipped:-0}
  if [[ $tests -eq 0 ]]; then
    animz_say "$label: ctest ran no test"
    rc=1
  fi
  PASSED=$((PASSED + tests - failures - skipped))
  FAILED=$((FAILED + failures))
  SKIPPED=$((SKIPPED + skipped))
  if [[ $rc -ne 0 ]]; then
    FAILED_SUITES+=("$label")
    [[ $failures -gt 0 ]] || FAILED=$((FAILED + 1))  # ctest failed without a counted failure
  fi
  return 0
}

printf '\n=== test.sh: setup ===\n'
animz_timed "setup" animz_setup

printf '\n=== test.sh: Release build (-Werror) ===\n'
animz_timed "build (Release, -Werror)" animz_build build -DCMAKE_BUILD_TYPE=Release -DANIMZ_WERROR=ON
printf '\n=== test.sh: Release tests ===\n'
animz_timed "ctest (Release)" run_ctest build "Release"

if [[ "${ANIMZ_SKIP_ASAN:-0}" != 1 ]]; then
  printf '\n=== test.sh: ASan + UBSan build ===\n'
  animz_timed "build (ASan+UBSan)" animz_build build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DANIMZ_SANITIZE=ON \
    -DANIMZ_WERROR=ON -DANIMZ_BUILD_VIEWER=OFF -DANIMZ_BUILD_BENCH=OFF
  printf '\n=== test.sh: ASan + UBSan tests ===\n'
  # Any report fails the test that caused it: UBSan stops at the first, ASan checks leaks at exit.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:strict_string_checks=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  animz_timed "ctest (ASan+UBSan)" run_ctest build-asan "ASan+UBSan"
else
  animz_say "ANIMZ_SKIP_ASAN=1: skipping the sanitizer build"
fi

printf '\n=== test.sh: runtime-only build, installed and consumed ===\n'
animz_timed "build (runtime only)" animz_build build-runtime -DCMAKE_BUILD_TYPE=Release -DANIMZ_WERROR=ON \
  -DANIMZ_RUNTIME_ONLY=ON
# Builds no tests of its own; what it must prove is that an engine can install and link it alone.
runtime_consumer() {
  if cmake -DBUILD_DIR=build-runtime -DWORK_DIR="$PWD/build-runtime/consumer" -DSOURCE_DIR="$PWD" \
    -DCXX_COMPILER="$(command -v c++)" -DEXPECT_COMPRESSION=OFF -P tests/consumer_test.cmake \
    >build-runtime/consumer.log 2>&1; then
    animz_say "runtime-only install_consumer: passed"
    PASSED=$((PASSED + 1))
  else
    cat build-runtime/consumer.log
    animz_say "runtime-only install_consumer: FAILED"
    FAILED=$((FAILED + 1))
    FAILED_SUITES+=("runtime-only consumer")
  fi
}
animz_timed "consumer (runtime only)" runtime_consumer

echo
animz_print_times
if [[ ${#FAILED_SUITES[@]} -gt 0 ]]; then
  animz_say "FAILED: ${FAILED_SUITES[*]}"
fi
# The last line is the plain summary CI reads.
echo "tests: $PASSED passed, $FAILED failed, $SKIPPED skipped"
[[ ${#FAILED_SUITES[@]} -eq 0 ]]
