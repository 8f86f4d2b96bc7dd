#!/usr/bin/env bash
# bench/bench_identify_sizes.sh — peak RSS and time of `stewart identify` on synthetic datasets of
# 10^4, 10^5 and 10^6 rows ([R1] item 5). Not a ctest (minutes and gigabytes at 10^6 rows).
#   bench/bench_identify_sizes.sh [STEWART_BINARY] [SIZES…]
# Datasets come from build/bin/make_dataset (seeded synthetic rig, Halton poses) and are cached in
# ${BENCH_DIR:-/tmp/stewart-bench-identify}. Each run gets --max-rows 2000000 so that the refusal
# does not stop the measurement; the figures are GNU time's maximum RSS, elapsed and user+sys time.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/bin/stewart}"
shift || true
sizes=("$@")
((${#sizes[@]})) || sizes=(10000 100000 1000000)
dir="${BENCH_DIR:-/tmp/stewart-bench-identify}"
mkdir -p "$dir"
max_rows=()
"$bin" identify --help | grep -q -- --max-rows && max_rows=(--max-rows 2000000)
echo "load: $(uptime)"
printf '%10s %12s %10s %10s %6s\n' rows "peak RSS MiB" "wall s" "cpu s" exit
for n in "${sizes[@]}"; do
  csv="$dir/data-$n.csv"
  [[ -s "$csv" ]] || "$root/build/bin/make_dataset" "$n" "$csv" 30 7 >/dev/null
  set +e
  /usr/bin/time -f '%M %e %U %S' -o "$dir/time-$n.txt" \
    "$bin" identify "${max_rows[@]}" --data "$csv" --out "$dir/id-$n.yaml" --report "$dir/report-$n.json" \
    >"$dir/out-$n.txt" 2>&1
  rc=$?
  set -e
  read -r kb wall user sys <"$dir/time-$n.txt"
  printf '%10s %12.0f %10.1f %10.1f %6s\n' "$n" "$(echo "$kb / 1024" | bc -l)" "$wall" \
    "$(echo "$user + $sys" | bc -l)" "$rc"
done
