#!/usr/bin/env bash
# bench/bench_replay.sh — replay throughput of stewart-calibd ([D2] acceptance 5): a log of 2 x 2048x1536
# GRAY pairs at 20 Hz from stewart-sim --log (a 10 + 3 pose schedule, 2 s dwell, ~30 s of log, ~4 GB in
# /tmp), replayed with `stewart-calibd --replay` (lazy: only the pairs the schedule needs are measured)
# and with --measure-all. Prints seconds of log per second of replay (x real time). Needs the build.
#   bench/bench_replay.sh [--keep]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$root/build/bin"
tmp="$(mktemp -d /tmp/stewart-bench-replay-XXXX)"
keep=0; [[ "${1:-}" == --keep ]] && keep=1
trap '[[ $keep == 1 ]] || rm -rf "$tmp"' EXIT
cfgdir="$root/config"
sed -e "s|^platform: |platform: $cfgdir/|; s|^stereo_calibration: |stereo_calibration: $cfgdir/|; s|^target_layout: |target_layout: $cfgdir/|" \
    -e "s|^  schedule: .*|  schedule: $tmp/schedule.yaml|" "$cfgdir/rig.yaml" > "$tmp/rig.yaml"
"$bin/stewart" schedule generate --poses 10 --validation 3 --position-range 40 40 25 --orientation-range-deg 8 8 8 \
  --out "$tmp/schedule.yaml" >/dev/null
"$bin/stewart-sim" --config "$tmp/rig.yaml" --write-truth "$tmp/truth.yaml" --seed 1 >/dev/null
echo "writing the log (stewart-sim --log, 20 pairs/s) ..."
"$bin/stewart-sim" --config "$tmp/rig.yaml" --truth "$tmp/truth.yaml" --log "$tmp/run.lcm" --schedule "$tmp/schedule.yaml" \
  --dwell-s 2 --images-hz 20 --survey-s 2 2>&1 | tail -1
echo "log: $(du -h "$tmp/run.lcm" | cut -f1); load average: $(cut -d' ' -f1-3 /proc/loadavg)"
for mode in lazy all; do
  extra=(); [[ $mode == all ]] && extra=(--measure-all)
  rm -rf "$tmp/out-$mode"
  "$bin/stewart-calibd" --config "$tmp/rig.yaml" --replay "$tmp/run.lcm" --out "$tmp/out-$mode" --start --no-progress \
    "${extra[@]}" 2>/dev/null | grep -o 'OK.*real time)\|FAILED.*real time)' | sed "s/^/$mode: /"
done
python3 - "$tmp" <<'PY'
import json, sys
a, b = (json.load(open(f"{sys.argv[1]}/out-{m}/report.json")) for m in ("lazy", "all"))
same = a["identified_params"] == b["identified_params"]
print(f"lazy and --measure-all: {'identical' if same else 'DIFFERENT'} parameters; held-out mean error "
      f"{a['before_mean_mm']:.4f} -> {a['after_mean_mm']:.4f} mm ({'accepted' if a['accepted'] else 'not accepted'})")
PY
