#!/usr/bin/env bash
# scripts/fuzz_triage.sh TARGET: replays every input in TARGET's findings folder (written by
# scripts/fuzz.sh) once and groups them by what they meet: the kind of finding (crash, timeout,
# oom, leak), the sanitizer's summary and the innermost functions of the stack. One line per
# group, with its count and one input to start from. A long run that goes on after a library's
# known defect finds it many times; this says whether it found anything else.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -ne 1 ]; then
  echo "usage: scripts/fuzz_triage.sh TARGET" >&2
  exit 2
fi
target=$1
. scripts/sanitizer_env.sh
binary="$SANITIZE_BUILD/fuzz/${target}_fuzz"
findings="$SANITIZE_BUILD/fuzz/$target/findings"
if [ ! -x "$binary" ] || [ ! -d "$findings" ]; then
  echo "fuzz_triage: no $binary or $findings: run scripts/fuzz.sh $target first" >&2
  exit 2
fi
# The frames that say where: the first five named functions, without the sanitizer's own.
stack_of() {
  grep -E '^ *#[0-9]+ ' | sed 's/(anonymous namespace):://g' | sed -n 's/.* in \([^ (]*\).*/\1/p' | grep -v -E '^(__asan|__sanitizer|__interceptor|__ubsan)' |
    head -5 | paste -sd '<' - || true
}
declare -A count example
shopt -s nullglob
for input in "$findings"/*; do
  kind=${input##*/}
  kind=${kind%%-*}
  replay=$(timeout 60 "$binary" -rss_limit_mb=2048 -malloc_limit_mb=65536 "$input" 2>&1 || true)
  summary=$(grep -m1 -o 'SUMMARY: [A-Za-z]*Sanitizer: [a-z-]*' <<<"$replay" | sed 's/SUMMARY: //' || true)
  [ -n "$summary" ] || summary=$(grep -m1 -o 'ERROR: libFuzzer: [a-z-]*' <<<"$replay" | sed 's/ERROR: //' || true)
  [ -n "$summary" ] || summary="does not reproduce"
  key="$kind | $summary | $(stack_of <<<"$replay")"
  count[$key]=$((${count[$key]:-0} + 1))
  [ -n "${example[$key]:-}" ] || example[$key]=$input
done
if [ ${#count[@]} -eq 0 ]; then
  echo "fuzz_triage $target: no findings in $findings"
  exit 0
fi
for key in "${!count[@]}"; do
  printf '%5d  %s  (e.g. %s)\n' "${count[$key]}" "$key" "${example[$key]}"
done | sort -k1,1nr
