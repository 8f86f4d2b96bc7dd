#!/usr/bin/env bash
# packaging/stewart-calibd-service: which arguments stewart-calibd gets — a fresh start, or --resume of the newest
# unfinished session (a journal, no report.json) — with a stand-in stewart-calibd that prints its arguments.
#   tests/packaging/test_service_script.sh SOURCE_DIR
set -euo pipefail
src=$1
tmp=$(mktemp -d /tmp/stewart-service-script-XXXX)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/prefix/bin" "$tmp/prefix/libexec/stewart-calib" "$tmp/state"
cp "$src/packaging/stewart-calibd-service" "$tmp/prefix/libexec/stewart-calib/"
printf '#!/bin/sh\necho "$@"\n' > "$tmp/prefix/bin/stewart-calibd"
chmod +x "$tmp/prefix/bin/stewart-calibd"
run() { (cd "$tmp/state" && env "$@" "$tmp/prefix/libexec/stewart-calib/stewart-calibd-service" 2>/dev/null); }
bad=0
expect() {
  local want=$1; shift
  local got; got=$(run "$@")
  if [[ $got == "$want" ]]; then echo "ok   $want"; else echo "FAIL got '$got', expected '$want'"; bad=1; fi
}
expect "--config /etc/stewart-calib/rig.yaml" STEWART_CALIBD_ARGS=
mkdir -p "$tmp/state/sessions/cal-20261218T090000Z" "$tmp/state/sessions/cal-20261218T100000Z"
touch "$tmp/state/sessions/cal-20261218T090000Z/journal.jsonl"
expect "--config /etc/stewart-calib/rig.yaml" STEWART_CALIBD_ARGS=   # the newest has no journal yet
touch "$tmp/state/sessions/cal-20261218T100000Z/journal.jsonl"
expect "--config /etc/stewart-calib/rig.yaml --resume sessions/cal-20261218T100000Z --realtime-priority 20" \
       STEWART_CALIBD_ARGS="--realtime-priority 20"
expect "--config /etc/stewart-calib/rig.yaml" STEWART_RESUME=0
touch "$tmp/state/sessions/cal-20261218T100000Z/report.json"
expect "--config /my/rig.yaml" STEWART_CALIBD_CONFIG=/my/rig.yaml   # finished: a fresh start
exit $bad
