#!/usr/bin/env bash
# CI: the fast part of the test suite built with AddressSanitizer and UndefinedBehaviorSanitizer
# (-DRBCFLOW_SANITIZE=ON; every UBSan report is fatal). Left out: the long coarse physics runs,
# the sweeps and the report (minutes each under ASan; their code paths are covered by the
# shorter CLI, output and checkpoint tests) and the window (not built here). Leak checking is
# off: Mesa's and VTK's one-time allocations would drown any report. Also left out: four tests
# whose expected values come from the membrane rest shape, which moves with the compiler's
# rounding (under ASan's code generation by up to 3.5 % in Cells.AtResolution..., and in the 4th
# digit of the SceneCheck distances): they check values, not memory, and pass in the main build.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${SANITIZE_BUILD:-build-asan}
cmake -S . -B "$build" -DRBCFLOW_SANITIZE=ON -DRBCFLOW_GUI=OFF -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2
ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir "$build" -j2 \
  --output-on-failure --timeout 600 \
  -E 'Coarse|HardCases|Sweep\.|Report\.|Cells\.Healthy|Stenosis\.Flux|Shear\.Coarse|Cells\.AtResolution|SceneCheck\.CellCloserThanDx|SceneCheck\.IntersectingCells|SceneCheck\.CellsCloserThanDx'
