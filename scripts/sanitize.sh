#!/usr/bin/env bash
# Builds the sanitizer folder (clang, AddressSanitizer + UndefinedBehaviorSanitizer, the fuzz
# targets), runs the test suite there without the slow statistical tests (label "slow"), then
# fuzzes each target for SEIL_FUZZ_SECONDS (30) from its seed corpus. .ci/run calls it after the
# normal tests; any sanitizer report or fuzz finding fails it.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/sanitizer_env.sh
sanitize_configure
cmake --build "$SANITIZE_BUILD" -j"$SANITIZE_JOBS"
# The group-layer equivariance sweep (104 convolutions in libtorch) is left out for time, as are
# the programs tests/CMakeLists.txt does not build here; its other layer tests run.
ctest --test-dir "$SANITIZE_BUILD" -LE slow -E '^Groups/LayerEquivariance' --output-on-failure -j"$SANITIZE_JOBS"
for target in demo_file checkpoint train_config grid serve_message; do
  scripts/fuzz.sh "$target" "${SEIL_FUZZ_SECONDS:-30}"
done
