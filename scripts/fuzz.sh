#!/usr/bin/env bash
# scripts/fuzz.sh TARGET SECONDS: builds the libFuzzer target TARGET (demo_file, checkpoint,
# train_config, grid) in the sanitizer build folder if needed and fuzzes it for SECONDS from
# its committed seed corpus, fuzz/corpus/TARGET/. New inputs go to a scratch corpus in the
# build folder (kept between runs, so that runs add up); crashing inputs to its findings/.
# SECONDS 0 replays the corpus without mutating it. Exits non-zero if the run found anything.
# SEIL_FUZZ_KEEP_GOING=1 goes on after a finding until SECONDS are spent (for a long run over a
# known defect of a library; scripts/fuzz_triage.sh then groups the findings by their stacks).
set -euo pipefail
cd "$(dirname "$0")/.."
TARGETS="demo_file checkpoint train_config grid serve_message"
if [ $# -ne 2 ] || ! [[ " $TARGETS " == *" $1 "* ]] || ! [[ $2 =~ ^[0-9]+$ ]]; then
  echo "usage: scripts/fuzz.sh TARGET SECONDS (TARGET: ${TARGETS// /, })" >&2
  exit 2
fi
target=$1
seconds=$2
. scripts/sanitizer_env.sh
sanitize_configure
cmake --build "$SANITIZE_BUILD" -j"$SANITIZE_JOBS" --target "${target}_fuzz" >/dev/null

scratch="$SANITIZE_BUILD/fuzz/$target"
mkdir -p "$scratch/corpus" "$scratch/findings"
cp -n fuzz/corpus/"$target"/* "$scratch/corpus/"
before=$(ls "$scratch/findings" | wc -l)
# -timeout: an input taking 10 s is a hang; -rss_limit_mb: 2 GB in use is a runaway allocation.
# -malloc_limit_mb: one request alone is not (HDF5 reserves a damaged length's gigabytes, finds
# the file too short and frees them; what is used still counts against the RSS limit).
# A long run is a series of runs of at most SEIL_FUZZ_CHUNK seconds (60), each a fresh process
# on the scratch corpus so far: fed thousands of damaged files, HDF5 keeps memory it frees only at
# exit, and one process of the demo_file target reaches the 2 GB limit after about 100 s.
chunk=${SEIL_FUZZ_CHUNK:-60}
start=$SECONDS
execs=0
status=0
left=$seconds
while :; do
  length=(-max_total_time="$((left < chunk ? left : chunk))")
  [ "$seconds" -ne 0 ] || length=(-runs=0)
  set +e
  "$SANITIZE_BUILD/fuzz/${target}_fuzz" "${length[@]}" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=65536 \
    -print_final_stats=1 -artifact_prefix="$scratch/findings/" "$scratch/corpus" >"$scratch/log" 2>&1
  status=$?
  set -e
  execs=$((execs + $(sed -n 's/^stat::number_of_executed_units: *//p' "$scratch/log" | tail -1 | grep . || echo 0)))
  left=$((seconds - (SECONDS - start)))
  [ "$status" -eq 0 ] || [ "${SEIL_FUZZ_KEEP_GOING:-0}" = 1 ] || break
  [ "$seconds" -ne 0 ] && [ "$left" -gt 0 ] || break
done
elapsed=$((SECONDS - start))
rate=$((execs / (elapsed > 0 ? elapsed : 1)))
found=$(($(ls "$scratch/findings" | wc -l) - before))
echo "fuzz $target: ${execs} executions in ${elapsed} s (${rate}/s), corpus $(ls "$scratch/corpus" | wc -l) inputs, $found new finding(s)"
if [ "$status" -ne 0 ] || [ "$found" -ne 0 ]; then
  grep -E "ERROR: |SUMMARY: |fuzz: |runtime error" "$scratch/log" | head -20 || true
  echo "fuzz $target: FAILED (exit $status); the log is $scratch/log, the inputs are in $scratch/findings/" \
    "(scripts/fuzz_triage.sh $target groups them)"
  exit 1
fi
