#!/usr/bin/env bash
# CI: build the libFuzzer targets (clang, ASan, UBSan) and run each over its seed corpus for a
# fixed number of inputs with a fixed seed. A crash, a sanitizer report or a timeout fails.
# Longer runs: tests/fuzz/README.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${FUZZ_BUILD:-build-fuzz}
cmake -S . -B "$build" -DRBCFLOW_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j2
work=$(mktemp -d)
# Inputs per target: a restored and stepped checkpoint state runs at about 25 per second, the
# parsers at hundreds to thousands.
declare -A runs=([scene]=400 [study]=5000 [checkpoint]=3000 [checkpoint_state]=200 [series_index]=5000)
for target in scene study checkpoint checkpoint_state series_index; do
  mkdir -p "$work/$target"
  ASAN_OPTIONS=detect_leaks=0 "$build/tests/fuzz/fuzz_$target" -runs="${runs[$target]}" -seed=1 \
    -timeout=30 -rss_limit_mb=4096 -artifact_prefix="$work/$target/" "$work/$target" \
    "tests/fuzz/corpus/$target" 2>&1 | tail -n 2
done
rm -rf "$work"
