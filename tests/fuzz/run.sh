#!/bin/bash
# Builds the fuzz harnesses with clang (ASan + UBSan + libFuzzer) in BUILD_DIR and runs each
# for SECONDS of fuzzing from the committed seeds (tests/fuzz/seeds/<reader>/), new inputs
# going to BUILD_DIR/corpus/<reader>/; exits non-zero at the first crash, leak, sanitizer
# report or hang (a crashing input is written to BUILD_DIR/crash-*).
#   usage: tests/fuzz/run.sh BUILD_DIR [SECONDS] [READER...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$1
seconds=${2:-10}
shift $(( $# > 1 ? 2 : 1 ))
readers=${*:-scene pattern garmentcode dxf aama svg obj_cache catalogue measurements}
cmake -S "$here" -B "$build" -DCMAKE_CXX_COMPILER="${CXX_FUZZ:-clang++}" -DCMAKE_BUILD_TYPE= > "$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
cmake --build "$build" -j"$(nproc)" > "$build.build.log" 2>&1 || { tail -50 "$build.build.log"; exit 1; }
# the harnesses write their inputs to a folder per process under the temporary folder:
# one inside the build folder, so that none is left behind in the system's
tmp=$(mkdir -p "$build/tmp" && cd "$build/tmp" && pwd)
for r in $readers; do
  mkdir -p "$build/corpus/$r"
  echo "fuzz_$r: ${seconds} s"
  (cd "$build" && TMPDIR="$tmp" ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "./fuzz_$r" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 "corpus/$r" "$here/seeds/$r" 2>&1 | grep -E "^(#[0-9]+ +DONE|stat::number_of_executed_units|==[0-9]+==ERROR|SUMMARY|.*runtime error|Test unit written)" || true)
  for kind in crash leak timeout oom; do
    if compgen -G "$build/$kind-*" > /dev/null; then
      echo "fuzz_$r found a defect: $(compgen -G "$build/$kind-*")"
      exit 1
    fi
  done
done
