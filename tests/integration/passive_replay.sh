#!/usr/bin/env bash
# Passive mode end to end ([D2]): stewart-sim --log visits a schedule on its own (the controller moves
# without the daemon's requests), then stewart-calibd --replay with calibration.mode: passive detects the
# dwells, matches them to the schedule, identifies once every pose has a sample and judges the result on
# the validation poses. Passes when the replay ends in DONE with accepted parameters (exit 0).
# The log (~3 GB at 10 pairs/s for ~57 s) lives in a temporary directory removed at the end.
set -euo pipefail
src="$1"; bin="$2"
tmp="$(mktemp -d /tmp/stewart-passive-XXXX)"
trap 'rm -rf "$tmp"' EXIT
cfg="$src/config"
"$bin/stewart" schedule generate --poses 10 --validation 3 --position-range 40 40 25 --orientation-range-deg 8 8 8 \
  --out "$tmp/schedule.yaml" >/dev/null
# The simulator's copy starts at home: its first seconds are the survey (platform out of view, bb_T_ee measured).
sed 's|^calibration_poses:|calibration_poses:\n  - [0, 0, 520, 0, 0, 0]|' "$tmp/schedule.yaml" > "$tmp/schedule-sim.yaml"
sed -e "s|^platform: |platform: $cfg/|; s|^stereo_calibration: |stereo_calibration: $cfg/|; s|^target_layout: |target_layout: $cfg/|" \
    -e "s|^  schedule: .*|  schedule: $tmp/schedule.yaml|; s|^  mode: active |  mode: passive |" \
    "$cfg/rig.yaml" > "$tmp/rig.yaml"
grep -q "^  mode: passive " "$tmp/rig.yaml"
"$bin/stewart-sim" --config "$tmp/rig.yaml" --write-truth "$tmp/truth.yaml" --seed 2 >/dev/null
"$bin/stewart-sim" --config "$tmp/rig.yaml" --truth "$tmp/truth.yaml" --log "$tmp/run.lcm" --schedule "$tmp/schedule-sim.yaml" \
  --dwell-s 3 --images-hz 10 --survey-s 2.5 2>&1 | tail -1
"$bin/stewart-calibd" --config "$tmp/rig.yaml" --replay "$tmp/run.lcm" --out "$tmp/out" --start --no-progress \
  2>/dev/null | tee "$tmp/summary.txt" | tail -1
grep -q "OK — .*state DONE.*(accepted)" "$tmp/summary.txt"
python3 - "$tmp/out/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"passive: {r['n_poses']} calibration + {r['n_validation']} validation dwells; held-out mean error "
      f"{r['before_mean_mm']:.4f} -> {r['after_mean_mm']:.4f} mm, {r['before_mean_deg']:.4f} -> {r['after_mean_deg']:.4f} deg")
sys.exit(0 if r["mode"] == "passive" and r["n_poses"] == 10 and r["n_validation"] == 3 and r["after_mean_mm"] < 0.05 else 1)
PY
