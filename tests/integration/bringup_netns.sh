#!/usr/bin/env bash
# [P1] the safe bring-up of docs/bringup.md on the simulated rig, with the commands the document gives:
#   0. the target survey from images of the simulated cameras (bb_T_ee into the configuration);
#   1. the dry run of the quick schedule: a 40 mm envelope refuses poses (exit 1), 60 mm accepts them all (exit 0);
#   2. a first run with confirm_each: the daemon waits in WAITING_CONFIRM (no pose requested, however long), and
#      `stewart-command continue` moves the platform one pose at a time — POSES of them;
#   3. the watchdog: the simulated rig is frozen (SIGSTOP: no leg reading, no stereo pair) while the daemon drives
#      it; the schedule status must say ABORTED with the watchdog's reason within cameras_silent_ms (+ 0.5 s).
# Usage: bringup_netns.sh SOURCE_DIR BUILD_DIR [POSES]   (runs itself inside scripts/netns-run)
set -euo pipefail
src="$1"; bin="$2/bin"; poses="${3:-2}"
if [[ "${STEWART_IN_NETNS:-}" != 1 ]]; then exec "$src/scripts/netns-run" "$0" "$@"; fi
w="$(mktemp -d /tmp/stewart-bringup-XXXX)"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -CONT "$p" 2>/dev/null || true; kill -INT "$p" 2>/dev/null || true; done; wait || true; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; for f in "$w"/*.log; do echo "--- $f" >&2; tail -20 "$f" >&2; done; exit 1; }
cd "$w"

# The rig's configuration, copied and edited as docs/bringup.md says.
cp -r "$src/config" config
sed -i 's|^  schedule: schedules/reference.yaml|  schedule: schedules/quick.yaml|; s|^  max_distance_mm: 80 |  max_distance_mm: 40 |' config/rig.yaml
"$bin/stewart-sim" --config config/rig.yaml --write-truth truth.yaml --seed 3 > sim-truth.log 2>&1

# 0. Survey: 1 s with the platform out of view ({bb}, {ee}), 1 s at home ({aa}); every 4th pair.
"$bin/stewart-sim" --config config/rig.yaml --truth truth.yaml --seed 3 --log survey.lcm --duration-s 2 --survey-s 1 \
  --quiet > survey.log 2>&1
"$src/.venv/bin/python" "$src/scripts/log-images" survey.lcm survey --every 4 > pairs.txt 2>> survey.log
# shellcheck disable=SC2046
"$bin/stewart" survey --stereo config/cameras/reference_stereo.yaml --layout config/targets/reference_layout.yaml \
  --out-layout config/surveyed_layout.yaml --out-bb-t-ee config/bb_T_ee.yaml $(cat pairs.txt) >> survey.log 2>&1 \
  || fail "stewart survey"
sed -i 's|^    # bb_T_ee: bb_T_ee.yaml |    bb_T_ee: bb_T_ee.yaml   |' config/rig.yaml
grep -q "^    bb_T_ee: bb_T_ee.yaml" config/rig.yaml || fail "rig.yaml: the bb_T_ee line was not found"
echo "survey: $(grep -c . pairs.txt) pairs, bb_T_ee $(grep '^t_mm' config/bb_T_ee.yaml)"

# 1. Dry run.
set +e
"$bin/stewart-calibd" --config config/rig.yaml --dry-run > dry-run-40.txt 2> dry-run.log; rc=$?
set -e
[[ $rc -eq 1 ]] || fail "dry run with a 40 mm envelope: exit $rc, expected 1 (poses refused)"
grep -q "refused by the safety envelope: distance from home" dry-run-40.txt || fail "dry run: no refusal listed"
tail -1 dry-run-40.txt
sed -i 's|^  max_distance_mm: 40 |  max_distance_mm: 60 |' config/rig.yaml
"$bin/stewart-calibd" --config config/rig.yaml --dry-run > dry-run-60.txt 2>> dry-run.log || fail "dry run with 60 mm refused poses"
tail -1 dry-run-60.txt

# 2. First run, one move at a time.
"$bin/stewart-sim" --config config/rig.yaml --truth truth.yaml --seed 3 --quiet > sim.log 2>&1 & pids+=($!)
sim=$!
"$bin/stewart-calibd" --config config/rig.yaml --confirm-each --start --session session > calibd.log 2>&1 & pids+=($!)
cmd() { "$bin/stewart-command" --config config/rig.yaml "$@"; }
cmd status --until WAITING_CONFIRM --wait 20 > wait-0.txt || fail "no WAITING_CONFIRM after the start"
cat wait-0.txt
sleep 2  # nothing moves without CONTINUE
cmd status --until WAITING_CONFIRM --wait 3 | grep -q "(pose 1 of" || fail "the first pose did not wait for CONTINUE"
grep -q "schedule REQUEST" calibd.log && fail "a pose was requested before CONTINUE"
for i in $(seq 1 "$poses"); do
  cmd continue --wait 5 > "continue-$i.txt" || fail "CONTINUE $i: no status"
  cmd status --until WAITING_CONFIRM --wait 30 > "wait-$i.txt" || fail "pose $i: not captured within 30 s"
  echo "pose $i: $(cat "continue-$i.txt" | tail -1 | cut -c1-100) -> $(cut -c1-120 "wait-$i.txt")"
done
requested=$(grep -c "schedule REQUEST: pose" calibd.log || true)
[[ "$requested" -eq "$poses" ]] || fail "the daemon requested $requested poses, expected $poses (one per CONTINUE)"
captured=$(grep -c "pose [0-9]* captured" calibd.log || true)
[[ "$captured" -eq "$poses" ]] || fail "$captured of $poses confirmed poses captured"
! grep -q "skipped" calibd.log || fail "a pose was skipped: $(grep skipped calibd.log | head -1)"

# 3. Watchdog: the rig freezes while the daemon drives it.
cmd continue --wait 5 > /dev/null
cmd status --until MOVING,SETTLING,CAPTURING --wait 5 > /dev/null || fail "not driving after the last CONTINUE"
t0=$(date +%s.%N)
kill -STOP "$sim"
cmd status --until ABORTED --wait 10 > aborted.txt || fail "no ABORTED within 10 s of freezing the rig"
t1=$(date +%s.%N)
cat aborted.txt
grep -q "watchdog: no stereo pairs" aborted.txt || fail "ABORTED without the watchdog's reason"
limit_ms=$(sed -n 's/^    cameras_silent_ms: \([0-9]*\).*/\1/p' config/rig.yaml)
python3 -c "import sys; d=($t1-$t0)*1000; print(f'watchdog: ABORTED {d:.0f} ms after the rig froze (limit {$limit_ms} ms)'); sys.exit(0 if d <= $limit_ms + 500 else 1)" \
  || fail "the watchdog took longer than cameras_silent_ms + 0.5 s"
kill -CONT "$sim"
echo "bring-up check passed ($w)"
