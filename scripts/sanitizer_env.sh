# Sourced by scripts/sanitize.sh and scripts/fuzz.sh: the one build folder they share and the
# sanitizers' runtime settings. Not a program of its own.
SANITIZE_BUILD=${SEIL_SANITIZE_BUILD:-build-sanitize}
SANITIZE_JOBS=${SEIL_JOBS:-$(nproc)}
SUPPRESSIONS="$(pwd)/scripts/sanitizer_suppressions"

# halt_on_error / abort_on_error: the first report fails the test (or is the fuzzer's finding).
# detect_leaks: on, with suppressions only for libraries seil does not build (lsan.supp says why).
# allocator_may_return_null: malloc answers an impossible request (HDF5 reading a damaged
# length asks for 200 GB) with NULL, as glibc's does and as HDF5 checks for, instead of
# aborting; operator new still reports it, so a runaway allocation of seil's is still found.
# suppressions: reads inside HDF5 that seil cannot change (asan.supp says which and why).
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:allocator_may_return_null=1:suppressions=$SUPPRESSIONS/asan.supp:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1:abort_on_error=1:print_stacktrace=1:suppressions=$SUPPRESSIONS/ubsan.supp:${UBSAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$SUPPRESSIONS/lsan.supp:print_suppressions=0:${LSAN_OPTIONS:-}"

# Configures the folder once (clang, the sanitizers, the fuzz targets, no benchmarks: they time
# nothing under instrumentation); later calls only build what changed.
sanitize_configure() {
  if [ ! -f "$SANITIZE_BUILD/CMakeCache.txt" ]; then
    CC=clang CXX=clang++ cmake -S . -B "$SANITIZE_BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
      -DSEIL_FUZZ=ON -DSEIL_BUILD_BENCH=OFF >/dev/null
  fi
}
