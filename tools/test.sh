#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite (ctest: unit, convergence, mpi,
# regression, program). With --sanitize: an AddressSanitizer + UBSan build running the unit tests and the
# whole-program checks of small scenes (labels unit and program; tests/README.md, Labels) that fit.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
if [ "${1:-}" = "--sanitize" ]; then
  bash tools/build.sh --sanitize >/dev/null
  # the slow unwinder walks through MPI libraries built without frame pointers, so the
  # suppressions see which library an allocation came from
  export ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0 LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # every unit test and the small whole-program checks, less three whose many processes (each
  # start of an MPI program takes 15-25 s in this build) would take .ci/run past its 30 minutes:
  # energy_bad_input (620 s), relax_restart (over 25 min) and string_restart (over 8 min),
  # measured 2026-12-21 (tests/README.md, CI's time)
  cd build-asan && ctest -j "$(nproc)" -L '^(unit|program)$' -E '^(energy_bad_input|relax_restart|string_restart)$' --output-on-failure
else
  bash tools/build.sh >/dev/null
  cd build && ctest -j "$(nproc)" --output-on-failure
fi
