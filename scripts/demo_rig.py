#!/usr/bin/env python3
"""The end-to-end demo on the simulated rig ([E1]); run only inside scripts/netns-run (scripts/demo does).

  scripts/netns-run .venv/bin/python scripts/demo_rig.py --out DIR [--quick] [--seed S] [--log-images]

Phases:
  1. truth      stewart-sim --write-truth: the real geometry (nominal + delta zeta, Table 4-like errors)
  2. calibrate  lcm-logger + stewart-calibd --role detect (images in, stewart.stereo_detections_t out: the camera
                host's role) + stewart-calibd (input.mode detections, calibration.start: true) + stewart-sim: the
                schedule (72 + 30 poses, or the quick one), identification, the parameters published; progress from
                the schedule status
  3. repeat     Table 2: 15 visits of the pose t = [62, 57, -6] mm, (-14, 12, 1) deg from home, each measured
                as the mean of 10 pairs once the legs hold
  4. stop       SIGINT to everything (lcm-logger last, after an end-of-run event: the log ends on a whole event),
                exit codes checked
Writes DIR/: rig.yaml (the configuration used: it reproduces the run, `stewart-calibd --config DIR/rig.yaml --replay
DIR/run.lcm --out OUT` gives the live parameters), truth.yaml, geometry.yaml (the identified geometry), session/
(the daemon's journal, report.json, geometry.yaml, samples.csv), run.lcm (every channel but the images unless
--log-images: legs, detections, commands, poses, status), repeatability.json, phases.json, and the processes' logs.
"""
import argparse
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time

# bb_T_ee (Eq. 15) averaged from this many survey pairs (rig.yaml: 20). Measured: seeds 2 and 4 of the quick demo,
# replayed with a 400-frame bb_T_ee instead of the daemon's 20-frame one: after/oracle 0.62 -> 0.90 and 0.48 -> 0.84,
# true accuracy 4.2 -> 2.4 and 2.8 -> 2.4 um (session 10, docs/STATUS.md).
BB_T_EE_FRAMES = 200
URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"  # = lcm_url of config/rig.yaml
REPEAT_POSE = ([62.0, 57.0, 514.0], [-14.0, 12.0, 1.0])  # z: home 520 - 6 mm (paper §5)
IMAGE_CHANNELS = "STEWART_STEREO|STEWART_CAM_LEFT|STEWART_CAM_RIGHT"
END_CHANNEL = "STEWART_DEMO_STATUS"  # the demo's last event in run.lcm (Procs.stop_all)
# The prior of the identification (calibration.prior_mm, [K2] item 4): the manufacturing tolerance of the simulated
# platform. stewart-sim --write-truth draws every one of the 42 parameters uniform in +-a, with a scaled so that the
# mean pose error before calibration is sim.truth_mean_position_mm (2.5 mm): the largest |delta zeta| of a draw
# (just under a) is 0.65-1.66 mm over seeds 1-10 (1.66 for seed 1), so the draw's standard deviation a / sqrt(3) is
# 0.38-0.96 mm. The prior's sigma is the largest of these, rounded up.
PRIOR_MM = 1.0
# --realistic ([E2] item 3): effects outside the paper's 42-parameter model, at a lab hexapod's magnitudes (the
# sources are in scripts/demo_report.py REALISTIC_SOURCES, which the report prints). Identified with paper+scale.
REALISTIC = {"actuator_scale_ppm": 1000, "backlash_mm": 0.003, "base_target_sigma_mm": 0.02,
             "platform_target_sigma_mm": 0.02, "bb_offset": "0.010,-0.008,0.006,0.001,-0.001,0.0005",
             "aa_offset": "-0.008,0.006,0.010,-0.0005,0.001,0.001", "model": "paper+scale"}


def fail(msg):
    print(f"demo: FAILED: {msg}", file=sys.stderr, flush=True)
    sys.exit(1)


class Procs:
    """The demo's processes; stop_all() stops them newest first. `before_last` runs before the first-started one
    (lcm-logger) is stopped: lcm-logger 1.5 writes its buffer out only when an event arrives more than its
    flush interval (100 ms) after the last write-out, and on SIGINT drops what is still buffered (the log then
    ended mid-event), so the demo publishes one event after a quiet pause and lets it be written."""
    def __init__(self):
        self.items = []
        self.before_last = None

    def start(self, name, args, log_path, env=None):
        f = open(log_path, "w")
        p = subprocess.Popen(args, stdout=f, stderr=subprocess.STDOUT, env=env)
        self.items.append((name, p, f))
        return p

    def stop_all(self):
        codes = {}
        for i, (name, p, f) in reversed(list(enumerate(self.items))):
            if i == 0 and self.before_last and p.poll() is None:
                self.before_last()
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
            codes[name] = p.returncode
            f.close()
        self.items = []
        return codes


def realistic_sim_args(r):
    """stewart-sim's effect options of --realistic (the truth file carries scale and backlash)."""
    return ["--base-target-sigma-mm", str(r["base_target_sigma_mm"]), "--platform-target-sigma-mm",
            str(r["platform_target_sigma_mm"]), "--bb-offset", r["bb_offset"], "--aa-offset", r["aa_offset"]]


def survey_s(images_hz):
    """The survey stewart-sim shows without the platform: BB_T_EE_FRAMES pairs and 10 % + 1 s for pairs lost."""
    return math.ceil(1.1 * BB_T_EE_FRAMES / images_hz) + 1


def write_config(src, out, quick, prior_mm, model=None):
    text = open(os.path.join(src, "config", "rig.yaml")).read()
    cfgdir = os.path.join(src, "config")
    text = re.sub(r"^(platform|stereo_calibration|target_layout): (\S+)",
                  lambda m: f"{m.group(1)}: {os.path.join(cfgdir, m.group(2))}", text, flags=re.M)
    sched = "schedules/quick.yaml" if quick else "schedules/reference.yaml"
    text = re.sub(r"^(  schedule: )(\S+)", lambda m: m.group(1) + os.path.join(cfgdir, sched), text, flags=re.M)
    text, n = re.subn(r"^(  prior_mm: )\S+", lambda m: f"{m.group(1)}{prior_mm:g}", text, flags=re.M)
    if n != 1:
        fail("config/rig.yaml: no calibration.prior_mm line to set")
    # The pipeline split at the detections ([D4]): the detect role reads the images, the daemon its detections;
    # the schedule starts with the first pair (as --start), so that a replay of run.lcm with this file is the run.
    for key, old, new in (("mode", "images_t", "detections"), ("start", "false", "true")):
        text, n = re.subn(rf"^(  {key}: ){old}\b", lambda m: m.group(1) + new, text, flags=re.M)
        if n != 1:
            fail(f"config/rig.yaml: no '  {key}: {old}' line to set")
    # bb_T_ee (Eq. 15) from BB_T_EE_FRAMES pairs of the survey (stewart-sim --survey-s below) instead of rig.yaml's
    # 20: the noise part of its error, which every measured pose shares as an error of {B}, drops (bench_bb_t_ee).
    text, n = re.subn(r"^(    bb_T_ee_frames: )20\b", lambda m: f"{m.group(1)}{BB_T_EE_FRAMES}", text, flags=re.M)
    if n != 1:
        fail("config/rig.yaml: no '    bb_T_ee_frames: 20' line to set")
    if model:
        text, n = re.subn(r"^(  model: )\S+", lambda m: m.group(1) + model, text, flags=re.M)
        if n != 1:
            fail("config/rig.yaml: no calibration.model line to set")
    path = os.path.join(out, "rig.yaml")
    open(path, "w").write(text)
    return path, os.path.join(cfgdir, sched)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--quick", action="store_true", help="16 + 8 poses, 10 pairs/s, 5 repeats")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--log-images", action="store_true",
                    help="also log the stereo images (about 126 MB/s at 20 pairs/s)")
    ap.add_argument("--prior-mm", type=float, default=PRIOR_MM,
                    help=f"sigma of the identification's prior about nominal (default {PRIOR_MM:g}: the tolerance of "
                         "the simulated truth; 0: none)")
    ap.add_argument("--timeout-s", type=float, default=0, help="give up after this long (default 8 or 20 min)")
    ap.add_argument("--realistic", action="store_true",
                    help="effects outside the paper's model on (actuator scale 0.1 %%, backlash 3 um, target "
                         "installation 20 um, target frame offsets ~10 um); identified with calibration.model "
                         "paper+scale")
    a = ap.parse_args()
    realistic = REALISTIC if a.realistic else None
    if os.environ.get("STEWART_IN_NETNS") != "1":
        fail("run me inside scripts/netns-run (udpm multicast must stay on a private loopback)")
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    build = os.path.join(src, "build")
    venv_bin = os.path.join(src, ".venv", "bin")
    sys.path.insert(0, os.path.join(build, "lcmtypes", "python"))
    import lcm  # noqa: E402
    from stewart import (kinematic_params_t, leg_readings_t, measured_pose_t, pose_request_t,  # noqa: E402
                         schedule_status_t, daemon_status_t)

    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    if not a.prior_mm >= 0:
        fail("--prior-mm must be >= 0")
    cfg, sched = write_config(src, out, a.quick, a.prior_mm, realistic["model"] if realistic else None)
    images_hz = 10 if a.quick else 20
    repeats = 5 if a.quick else 15
    timeout = a.timeout_s or (8 * 60 if a.quick else 20 * 60)
    phases = {"quick": a.quick, "seed": a.seed, "prior_mm": a.prior_mm, "images_hz": images_hz, "schedule_file": sched,
              "realistic": realistic}
    t_begin = time.monotonic()

    # 1. truth
    truth = os.path.join(out, "truth.yaml")
    truth_effects = ["--actuator-scale-ppm", str(realistic["actuator_scale_ppm"]), "--backlash-mm",
                     str(realistic["backlash_mm"])] if realistic else []
    r = subprocess.run([os.path.join(build, "bin", "stewart-sim"), "--config", cfg, "--write-truth", truth,
                        "--seed", str(a.seed)] + truth_effects, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"stewart-sim --write-truth: {r.stderr.strip() or r.stdout.strip()}")
    print("== 1/4  truth:", (r.stdout.strip() or r.stderr.strip()).splitlines()[-1], flush=True)

    # 2. calibrate
    procs = Procs()
    lc = lcm.LCM(URL)
    state = {"status": None, "params": None, "daemon": None, "detect": None, "legs": None, "poses": [],
             "collect": False, "truth_params": None}

    def on_status(ch, data):
        state["status"] = schedule_status_t.decode(data)

    def on_params(ch, data):
        state["params"] = kinematic_params_t.decode(data)

    def on_daemon(ch, data):
        state["daemon"] = daemon_status_t.decode(data)

    def on_detect(ch, data):
        state["detect"] = daemon_status_t.decode(data)

    def on_legs(ch, data):
        state["legs"] = leg_readings_t.decode(data)

    def on_pose(ch, data):
        if state["collect"]:
            m = measured_pose_t.decode(data)
            if m.status == measured_pose_t.STATUS_OK:
                state["poses"].append(m)

    lc.subscribe("STEWART_SCHEDULE_STATUS", on_status)
    lc.subscribe("STEWART_KINEMATIC_PARAMS", on_params)
    lc.subscribe("STEWART_DAEMON_STATUS", on_daemon)
    lc.subscribe("STEWART_DETECT_STATUS", on_detect)
    lc.subscribe("STEWART_LEGS", on_legs)
    lc.subscribe("STEWART_MEASURED_POSE", on_pose)

    interrupted = {"sig": None}

    def pump(seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end and not interrupted["sig"]:
            try:
                lc.handle_timeout(max(1, int(1000 * min(0.1, end - time.monotonic()))))
            except OSError:  # select() interrupted by a signal (Ctrl-C): the caller checks the flag
                if interrupted["sig"]:
                    return

    def on_signal(sig, frame):
        interrupted["sig"] = sig

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)

    log = os.path.join(out, "run.lcm")
    logger_args = [os.path.join(venv_bin, "lcm-logger"), "-f", f"--lcm-url={URL}", "-q", "--disk-quota=10GB", log]
    if not a.log_images:
        logger_args[1:1] = ["-v", "-c", IMAGE_CHANNELS]  # every channel but the images
    procs.start("lcm-logger", logger_args, os.path.join(out, "lcm-logger.log"))

    def end_of_log():
        time.sleep(0.2)  # quiet: every other process has stopped
        m = daemon_status_t()
        m.utime = int(time.time() * 1e6)
        m.state = daemon_status_t.STATE_STOPPING
        m.message = "scripts/demo: end of run.lcm"
        lc.publish(END_CHANNEL, m.encode())
        time.sleep(0.3)  # lcm-logger writes it (and everything before it) out

    procs.before_last = end_of_log
    session = os.path.join(out, "session")
    detect = procs.start("stewart-calibd-detect", [os.path.join(build, "bin", "stewart-calibd"), "--config", cfg,
                                                          "--role", "detect"], os.path.join(out, "stewart-calibd-detect.log"))
    daemon = procs.start("stewart-calibd", [os.path.join(build, "bin", "stewart-calibd"), "--config", cfg,
                                            "--session", session], os.path.join(out, "stewart-calibd.log"))
    time.sleep(0.5)
    sim = procs.start("stewart-sim", [os.path.join(build, "bin", "stewart-sim"), "--config", cfg, "--truth", truth,
                                      "--seed", str(a.seed), "--images-hz", str(images_hz), "--survey-s",
                                      f"{survey_s(images_hz):g}"]
                      + (realistic_sim_args(realistic) if realistic else []),
                      os.path.join(out, "stewart-sim.log"))
    print(f"== 2/4  calibrate: {os.path.basename(sched)}, {images_hz} pairs/s; logs in {out}", flush=True)
    t_cal = time.monotonic()
    last_line = ""
    identified = None
    while True:
        pump(0.5)
        if interrupted["sig"]:
            procs.stop_all()
            fail("interrupted; partial results in " + out)
        for name, p in (("stewart-calibd", daemon), ("stewart-calibd-detect", detect), ("stewart-sim", sim)):
            if p.poll() is not None:
                procs.stop_all()
                fail(f"{name} exited with {p.returncode}; see {out}/{name}.log")
        s = state["status"]
        if s is not None:
            line = (f"pose {s.index + 1 if s.index >= 0 else '-'}/{s.total} {s.state_name:<11} captured "
                    f"{s.captured_calibration}+{s.captured_validation} skipped {s.skipped}")
            if line != last_line:
                print(f"  [{time.monotonic() - t_cal:6.1f} s] {line}", flush=True)
                last_line = line
            if s.state in (schedule_status_t.STATE_FAULT, schedule_status_t.STATE_ABORTED):
                procs.stop_all()
                fail(f"schedule ended in {s.state_name}: {s.message}")
        p = state["params"]
        if p is not None and p.source == kinematic_params_t.SOURCE_IDENTIFIED:
            identified = p
            break
        if time.monotonic() - t_begin > timeout:
            procs.stop_all()
            fail(f"no identified parameters after {timeout:.0f} s; see {out}/stewart-calibd.log")
    phases["calibration_wall_s"] = time.monotonic() - t_cal
    print(f"  parameters identified ({identified.calibration_id}, model {identified.model}"
          + (", k_i " + " ".join(f"{k:+.2e}" for k in identified.actuator_scale) if any(identified.actuator_scale) else "")
          + "): held-out mean error "
          f"{identified.before_mean_mm:.4f} -> {identified.after_mean_mm:.4f} mm, "
          f"{identified.before_mean_deg:.4f} -> {identified.after_mean_deg:.4f} deg", flush=True)

    # 3. Table 2: repeatability
    print(f"== 3/4  repeatability: {repeats} visits of t = [62, 57, -6] mm, (-14, 12, 1) deg", flush=True)
    t_rep = time.monotonic()

    def request(t_mm, angles_deg, index):
        m = pose_request_t()
        m.utime = int(time.time() * 1e6)
        m.calibration_id = "demo-repeatability"
        m.index = index
        m.total = repeats
        m.validation = False
        m.t_mm = list(t_mm)
        m.angles_rad = [math.radians(x) for x in angles_deg]
        m.q_expected_mm = [0.0] * 6
        m.leg_tolerance_mm = 1.0
        lc.publish("STEWART_POSE_REQUEST", m.encode())

    def wait_holding(limit_s=30):
        end = time.monotonic() + limit_s
        pump(0.3)
        held_since = None
        while time.monotonic() < end:
            pump(0.05)
            if interrupted["sig"]:
                procs.stop_all()
                fail("interrupted; partial results in " + out)
            g = state["legs"]
            if g is not None and g.controller_state == leg_readings_t.STATE_HOLDING:
                held_since = held_since or time.monotonic()
                if time.monotonic() - held_since > 0.5:
                    return True
            else:
                held_since = None
        return False

    home = ([0.0, 0.0, 520.0], [0.0, 0.0, 0.0])
    visits = []
    for k in range(repeats):
        request(*home, index=k)
        if not wait_holding():
            procs.stop_all()
            fail("the platform did not reach home")
        request(*REPEAT_POSE, index=k)
        if not wait_holding():
            procs.stop_all()
            fail("the platform did not reach the repeatability pose")
        state["poses"] = []
        state["collect"] = True
        end = time.monotonic() + 10
        while len(state["poses"]) < 10 and time.monotonic() < end:
            pump(0.05)
        state["collect"] = False
        got = state["poses"][:10]
        if len(got) < 3:
            procs.stop_all()
            fail(f"visit {k + 1}: only {len(got)} valid measured poses")
        mean = [sum(m.t_mm[i] for m in got) / len(got) for i in range(3)] + \
               [math.degrees(sum(m.angles_rad[i] for m in got) / len(got)) for i in range(3)]
        frame_sd = [math.sqrt(sum((m.t_mm[i] - mean[i]) ** 2 for m in got) / max(1, len(got) - 1)) for i in range(3)] + \
                   [math.sqrt(sum((math.degrees(m.angles_rad[i]) - mean[3 + i]) ** 2 for m in got) / max(1, len(got) - 1))
                    for i in range(3)]
        visits.append({"visit": k + 1, "frames": len(got), "mean": mean, "frame_sd": frame_sd})
        print(f"  visit {k + 1:2d}: x {mean[0]:9.4f} y {mean[1]:9.4f} z {mean[2]:9.4f} mm   "
              f"a {mean[3]:8.4f} b {mean[4]:8.4f} g {mean[5]:8.4f} deg", flush=True)
    phases["repeatability_wall_s"] = time.monotonic() - t_rep
    json.dump({"pose_t_mm": REPEAT_POSE[0], "pose_angles_deg": REPEAT_POSE[1], "visits": visits},
              open(os.path.join(out, "repeatability.json"), "w"), indent=2)

    # 4. stop
    d = state["daemon"]
    if d is not None:
        phases["daemon"] = {"frames_in": d.frames_in, "frames_dropped": d.frames_dropped,
                            "frames_measured": d.frames_measured, "frames_invalid": d.frames_invalid,
                            "decode_errors": d.decode_errors,
                            "reasons": {d.reason[i]: d.reason_count[i] for i in range(d.n_reasons) if d.reason_count[i]}}
    t = state["detect"]
    if t is not None:
        phases["detect"] = {"frames_in": t.frames_in, "frames_dropped": t.frames_dropped,
                            "frames_detected": t.frames_measured, "decode_errors": t.decode_errors}
    codes = procs.stop_all()
    if os.path.exists(os.path.join(session, "geometry.yaml")):
        shutil.copy(os.path.join(session, "geometry.yaml"), os.path.join(out, "geometry.yaml"))
    phases["exit_codes"] = codes
    phases["total_wall_s"] = time.monotonic() - t_begin
    phases["log_bytes"] = os.path.getsize(log) if os.path.exists(log) else 0
    phases["log_images"] = a.log_images
    json.dump(phases, open(os.path.join(out, "phases.json"), "w"), indent=2)
    print(f"== 4/4  stopped: exit codes {codes}; {phases['total_wall_s']:.0f} s in all", flush=True)
    bad = {k: v for k, v in codes.items() if v not in (0, None)}
    if bad:
        fail(f"non-zero exit codes: {bad}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
