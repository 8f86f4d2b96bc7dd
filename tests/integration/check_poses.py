#!/usr/bin/env python3
"""The checker of the multi-process test: listens to the truth of stewart-synth-rig and the
daemon's measured poses and status, compares them, writes a JSON summary.

usage: check_poses.py --url URL --seconds S --out FILE [--max-pos-mm 0.1] [--max-ang-deg 0.03]
"""
import argparse
import json
import math
import sys
import time

import lcm
from stewart import daemon_status_t, measured_pose_t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", required=True)
    ap.add_argument("--seconds", type=float, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--truth", default="STEWART_SIM_TRUTH")
    ap.add_argument("--pose", default="STEWART_MEASURED_POSE")
    ap.add_argument("--status", default="STEWART_DAEMON_STATUS")
    ap.add_argument("--max-pos-mm", type=float, default=0.1)
    ap.add_argument("--max-ang-deg", type=float, default=0.03)
    a = ap.parse_args()
    lc = lcm.LCM(a.url)
    truth, poses, status = {}, [], []
    lc.subscribe(a.truth, lambda ch, d: truth.__setitem__(measured_pose_t.decode(d).utime, measured_pose_t.decode(d)))
    lc.subscribe(a.pose, lambda ch, d: poses.append(measured_pose_t.decode(d)))
    lc.subscribe(a.status, lambda ch, d: status.append(daemon_status_t.decode(d)))
    end = time.time() + a.seconds
    while time.time() < end:
        lc.handle_timeout(50)
    pos_err, ang_err, leg_err, unmatched, not_ok = [], [], [], 0, []
    for p in poses:
        t = truth.get(p.utime)
        if t is None:
            unmatched += 1
            continue
        if p.status != measured_pose_t.STATUS_OK:
            not_ok.append(f"seq {p.seq}: status {p.status}: {p.reason}")
            continue
        pos_err.append(max(abs(x - y) for x, y in zip(p.t_mm, t.t_mm)))
        ang_err.append(math.degrees(max(abs(x - y) for x, y in zip(p.angles_rad, t.angles_rad))))
        if p.legs_status == measured_pose_t.LEGS_INTERPOLATED:
            leg_err.append(max(abs(x - y) for x, y in zip(p.q_mm, t.q_mm)))
    last = status[-1] if status else None
    summary = {
        "truth_poses": len(truth), "measured_poses": len(poses), "matched_ok": len(pos_err),
        "unmatched": unmatched, "not_ok": not_ok[:10],
        "max_pos_err_mm": max(pos_err) if pos_err else None,
        "mean_pos_err_mm": sum(pos_err) / len(pos_err) if pos_err else None,
        "max_ang_err_deg": max(ang_err) if ang_err else None,
        "max_leg_err_mm": max(leg_err) if leg_err else None,
        "status_messages": len(status),
        "last_status": None if last is None else {
            "state": last.state, "message": last.message, "frames_in": last.frames_in,
            "frames_dropped": last.frames_dropped, "frames_measured": last.frames_measured,
            "frames_invalid": last.frames_invalid, "decode_errors": last.decode_errors,
            "leg_messages_in": last.leg_messages_in, "leg_messages_rejected": last.leg_messages_rejected,
            "reasons": dict(zip(last.reason, last.reason_count)),
            "latency_p50_us": dict(zip(last.stage, last.latency_p50_us)),
            "latency_p99_us": dict(zip(last.stage, last.latency_p99_us))},
        "camera_states": [s.cameras for s in status],
    }
    with open(a.out, "w") as f:
        json.dump(summary, f, indent=1)
    ok = (pos_err and not not_ok and max(pos_err) <= a.max_pos_mm and max(ang_err) <= a.max_ang_deg)
    print(json.dumps({k: summary[k] for k in ("truth_poses", "measured_poses", "matched_ok", "max_pos_err_mm",
                                               "max_ang_err_deg", "max_leg_err_mm")}))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
