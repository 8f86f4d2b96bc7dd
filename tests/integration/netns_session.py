#!/usr/bin/env python3
"""Multi-process test of stewart-calibd over udpm, run only inside scripts/netns-run
(acceptance 2 and 5 of issue [D1]).

  scripts/netns-run .venv/bin/python tests/integration/netns_session.py --mode session|bad-inputs --build build

session:     lcm-logger + stewart-calibd-testrig (detections on) + checker + stewart-synth-rig; SIGINT stop;
             then check_log.py decodes every event of the log with the generated Python types.
bad-inputs:  stewart-calibd-testrig + checker + stewart-synth-rig --bad-inputs (every bad input of the issue,
             a camera pause and a flood); the daemon must survive, count every reason, recover, and
             stop on SIGTERM within 1 s with exit code 0.
stewart-calibd-testrig is stewart-calibd with the stand-in rig's dots stage (tests/fixtures/dots_rig), the
stage stewart-synth-rig renders for; its configuration build/tests/fixtures/dots_rig/rig.yaml.
Also checks stewart-calibd itself: `--help` (exit 0), a configuration error (exit 2 naming file:line:key),
an unusable LCM URL (exit 3) and `--role detect` with `--replay` (exit 2 with the reason).
"""
import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

from children import fail, spawn  # tests/integration/children.py

URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"


def stop(proc, sig, what, limit_s=1.0):
    t0 = time.monotonic()
    proc.send_signal(sig)
    try:
        rc = proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        proc.kill()
        fail(f"{what} did not stop within 5 s of {signal.Signals(sig).name}")
    dt = time.monotonic() - t0
    print(f"{what}: stopped {dt * 1000:.0f} ms after {signal.Signals(sig).name}, exit code {rc}")
    if dt > limit_s:
        fail(f"{what} took {dt:.2f} s to stop (limit {limit_s} s)")
    return rc, dt


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mode", choices=["session", "bad-inputs"], required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory (log, JSON)")
    a = ap.parse_args()
    if os.environ.get("STEWART_IN_NETNS") != "1":
        fail("run me inside scripts/netns-run (udpm multicast must stay on a private loopback)")
    build, src = os.path.abspath(a.build), os.path.abspath(a.source)
    venv_bin = os.path.join(src, ".venv", "bin")
    env = dict(os.environ, PYTHONPATH=os.path.join(build, "lcmtypes", "python"))
    py = os.path.join(venv_bin, "python")
    product_bin = os.path.join(build, "bin", "stewart-calibd")
    daemon_bin = os.path.join(build, "bin", "stewart-calibd-testrig")
    tmp = tempfile.mkdtemp(prefix=f"stewart-{a.mode}-")

    # stewart-calibd's configuration: config/rig.yaml with absolute paths.
    product = open(os.path.join(src, "config", "rig.yaml")).read()
    cfgdir = os.path.join(src, "config")
    product = re.sub(r"^(platform|stereo_calibration|target_layout): (\S+)",
                     lambda m: f"{m.group(1)}: {os.path.join(cfgdir, m.group(2))}", product, flags=re.M)
    product = re.sub(r"^(  schedule: )(\S+)", lambda m: m.group(1) + os.path.join(cfgdir, m.group(2)), product,
                     flags=re.M)
    product_cfg = os.path.join(tmp, "product.yaml")
    open(product_cfg, "w").write(product)
    # The session's: the dots rig's (absolute paths already), detections on, short silence timeout.
    rig = open(os.path.join(build, "tests", "fixtures", "dots_rig", "rig.yaml")).read()
    rig = rig.replace("publish_detections: false", "publish_detections: true")
    rig = rig.replace("camera_silent_ms: 1000", "camera_silent_ms: 500")
    cfg = os.path.join(tmp, "rig.yaml")
    open(cfg, "w").write(rig)

    # stewart-calibd: --help, a configuration error, an unusable LCM URL.
    h = subprocess.run([product_bin, "--help"], capture_output=True, text=True)
    if h.returncode != 0 or "--config" not in h.stdout:
        fail(f"--help: exit {h.returncode}")
    bad_cfg = os.path.join(tmp, "bad.yaml")
    open(bad_cfg, "w").write(product.replace("stereo_capacity: 4", "stereo_capacity: many"))
    b = subprocess.run([product_bin, "--config", bad_cfg], capture_output=True, text=True, timeout=10)
    if b.returncode != 2 or not re.search(r"bad\.yaml:\d+: queues\.stereo_capacity", b.stderr + b.stdout):
        fail(f"configuration error: exit {b.returncode}, output {b.stderr + b.stdout!r}")
    print("--help exit 0; configuration error exit 2:", (b.stderr + b.stdout).strip().splitlines()[-1][-110:])
    u = subprocess.run([product_bin, "--config", product_cfg, "--lcm-url", "nosuch://"], capture_output=True, text=True,
                       timeout=30)
    if u.returncode != 3 or "cannot open LCM" not in u.stderr + u.stdout:
        fail(f"unusable LCM URL: exit {u.returncode}, expected 3")
    print("unusable LCM URL exit 3")
    d = subprocess.run([product_bin, "--config", product_cfg, "--role", "detect", "--replay",
                        os.path.join(tmp, "none.lcm"), "--out", tmp], capture_output=True, text=True, timeout=30)
    if d.returncode != 2 or "--role detect only detects live images" not in d.stderr + d.stdout:
        fail(f"--role detect --replay: exit {d.returncode}, expected 2 with the reason; output {d.stderr + d.stdout!r}")
    print("--role detect with --replay exit 2")

    procs = []
    log = os.path.join(tmp, "session.lcm")
    if a.mode == "session":
        logger = spawn([os.path.join(venv_bin, "lcm-logger"), "-f", f"--lcm-url={URL}", log],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        procs.append(logger)
    dlog = open(os.path.join(tmp, "daemon.log"), "w")
    daemon = spawn([daemon_bin, "--config", cfg, "--lcm-url", URL], stdout=dlog, stderr=subprocess.STDOUT)
    duration = 3.0 if a.mode == "session" else 5.0
    extra = 5.0 if a.mode == "bad-inputs" else 0.0  # the bad inputs, the camera pause and the flood
    out = os.path.join(tmp, "checker.json")
    checker = spawn([py, os.path.join(src, "tests", "integration", "check_poses.py"), "--url", URL,
                                "--seconds", str(duration + extra + 2.5), "--out", out], env=env)
    time.sleep(1.0)
    pub_args = [os.path.join(build, "bin", "stewart-synth-rig"), "--config", cfg, "--lcm-url", URL,
                "--duration", str(duration), "--images-hz", "10" if a.mode == "session" else "20", "--seed", "7"]
    if a.mode == "bad-inputs":
        pub_args.append("--bad-inputs")
    pub = subprocess.run(pub_args, capture_output=True, text=True, timeout=120)
    print(pub.stderr.strip().splitlines()[-1] if pub.stderr else "", flush=True)
    if pub.returncode != 0:
        fail(f"stewart-synth-rig exit {pub.returncode}: {pub.stderr}")
    time.sleep(1.5)  # one more status tick
    if daemon.poll() is not None:
        fail(f"stewart-calibd-testrig exited early with {daemon.returncode}; see {dlog.name}")
    rc_checker = checker.wait(timeout=30)
    sig = signal.SIGINT if a.mode == "session" else signal.SIGTERM
    rc, dt = stop(daemon, sig, "stewart-calibd-testrig")
    if rc != 0:
        fail(f"stewart-calibd-testrig exit code {rc} after {sig}, expected 0")
    summary = json.load(open(out))
    print(json.dumps(summary["last_status"], indent=None)[:1500])
    if rc_checker != 0:
        fail(f"checker: poses do not match the truth: {json.dumps(summary)[:2000]}")

    if a.mode == "session":
        time.sleep(0.3)
        stop(logger, signal.SIGINT, "lcm-logger", limit_s=5)
        print(f"log: {os.path.getsize(log) / 1e6:.1f} MB")
        r = subprocess.run([py, os.path.join(src, "tests", "integration", "check_log.py"), log, "--require",
                            "STEWART_STEREO", "STEWART_LEGS", "STEWART_MEASURED_POSE", "STEWART_DAEMON_STATUS",
                            "STEWART_DETECTIONS", "STEWART_SIM_TRUTH"], env=env, capture_output=True, text=True)
        print(r.stdout, r.stderr)
        if r.returncode != 0:
            fail("the log does not decode completely")
        if not a.keep:
            os.remove(log)
    else:
        reasons = summary["last_status"]["reasons"]
        expected = ["image.bad_fingerprint", "image.truncated", "image.size_mismatch", "image.calibration_mismatch",
                    "image.unknown_pixel_format", "image.corrupt_compressed", "image.missing_left_right",
                    "legs.bad_fingerprint", "legs.truncated", "legs.non_finite", "legs.duplicate_seq",
                    "legs.out_of_order_seq"]
        missing = [r for r in expected if reasons.get(r, 0) < 1]
        if missing:
            fail(f"reasons not counted: {missing}")
        states = summary["camera_states"]
        # LINK_SILENT (2) during the pause, then LINK_OK (1) again (the end of the run is silent too).
        if 2 not in states or 1 not in states[states.index(2):]:
            fail(f"cameras never reported silent, or did not recover: {states}")
        print("every bad input counted:", {r: reasons[r] for r in expected},
              "frame.dropped_queue_full:", reasons.get("frame.dropped_queue_full"))
    print(f"PASS ({a.mode}); files in {tmp}" if a.keep else f"PASS ({a.mode})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
