#!/usr/bin/env python3
"""Soak of the live daemon ([R1] item 4), only inside scripts/netns-run:

  scripts/netns-run .venv/bin/python bench/soak_daemon.py --build build --minutes 30 [--json OUT.json]

stewart-sim (rendered 2 x 2048x1536 coded-target pairs at --hz, legs at 500 Hz) and stewart-calibd (coded-target
stage, measurement only) over udpm for --minutes; this process listens too. Every 5 s: the daemon's VmRSS and its
status (frames in / dropped, leg readings in / refused, latency p50/p99 of the whole path). At the end:

  RSS:    after a warm-up (two minutes; one for runs under five), the spread (max - min) and the drift (last minute's median - first's) in MiB;
          flat means both within +-5 MiB;
  legs:   readings the simulator published (its summary) vs the daemon's leg_messages_in, and the daemon's
          refusals: 0 lost means the daemon received every reading and refused none;
  latency: the status' p99 of the `total` stage, median over the first and over the last fifth of the run.

Exit 0 when RSS is flat, no leg reading was lost and the daemon ran to the end; 1 otherwise (the figures say why).
Bounded in time (the simulator stops itself after --minutes) and in traffic (loopback of a private namespace only).
"""
import argparse
import json
import os
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests", "integration"))
from children import fail, spawn, stop  # noqa: E402

URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
LEGS_URL = "udpm://239.255.76.67:7668?ttl=0"  # the documented rig setup: leg readings on their own port


def rss_mib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--minutes", type=float, default=30)
    ap.add_argument("--hz", type=float, default=20)
    ap.add_argument("--json", help="write the figures here")
    ap.add_argument("--legs-on-image-url", action="store_true",
                    help="leg readings on the images' URL (udpm then drops a few next to 6 MB pairs: see daemon/README)")
    a = ap.parse_args()
    if os.environ.get("STEWART_IN_NETNS") != "1":
        fail("run me inside scripts/netns-run (udpm multicast must stay on a private loopback)")
    build, src = os.path.abspath(a.build), os.path.abspath(a.source)
    sys.path.insert(0, os.path.join(build, "lcmtypes", "python"))
    import lcm  # noqa: E402
    from stewart import daemon_status_t  # noqa: E402

    tmp = tempfile.mkdtemp(prefix="stewart-soak-")
    cfgdir = os.path.join(src, "config")
    rig = open(os.path.join(cfgdir, "rig.yaml")).read()
    rig = re.sub(r"^(platform|stereo_calibration|target_layout): (\S+)",
                 lambda m: f"{m.group(1)}: {os.path.join(cfgdir, m.group(2))}", rig, flags=re.M)
    rig = re.sub(r"^(  schedule: )(\S+)", lambda m: m.group(1) + os.path.join(cfgdir, m.group(2)), rig, flags=re.M)
    if not a.legs_on_image_url:
        rig = rig.replace('# lcm_url_legs: "udpm://239.255.76.67:7668?ttl=0"', f'lcm_url_legs: "{LEGS_URL}"')
        if LEGS_URL not in rig:
            fail("config/rig.yaml no longer has the commented lcm_url_legs line this soak switches on")
    cfg = os.path.join(tmp, "rig.yaml")
    open(cfg, "w").write(rig)
    truth = os.path.join(tmp, "truth.yaml")
    subprocess.run([os.path.join(build, "bin", "stewart-sim"), "--config", cfg, "--write-truth", truth, "--seed", "5"],
                   check=True, capture_output=True)

    lc = lcm.LCM(URL)
    lc_legs = lc if a.legs_on_image_url else lcm.LCM(LEGS_URL)
    seen = {"legs": 0}
    statuses = []
    lock = threading.Lock()

    def on_legs(ch, data):
        seen["legs"] += 1

    def on_status(ch, data):
        with lock:
            statuses.append((time.monotonic(), daemon_status_t.decode(data)))

    lc_legs.subscribe("STEWART_LEGS", on_legs)
    lc.subscribe("STEWART_DAEMON_STATUS", on_status)
    stop_rx = threading.Event()

    def rx():
        while not stop_rx.is_set():
            lc.handle_timeout(20)
            if lc_legs is not lc:
                lc_legs.handle_timeout(1)

    th = threading.Thread(target=rx)
    th.start()
    daemon = spawn([os.path.join(build, "bin", "stewart-calibd"), "--config", cfg, "--log-level", "warn"],
                   stdout=open(os.path.join(tmp, "daemon.log"), "w"), stderr=subprocess.STDOUT)
    time.sleep(1.0)
    seconds = a.minutes * 60
    sim = spawn([os.path.join(build, "bin", "stewart-sim"), "--config", cfg, "--truth", truth, "--seed", "5",
                 "--images-hz", str(a.hz), "--duration-s", str(seconds), "--survey-s", "3", "--quiet"],
                stdout=open(os.path.join(tmp, "sim.log"), "w"), stderr=subprocess.STDOUT)
    t0 = time.monotonic()
    samples = []  # (t, rss)
    next_report = t0 + 60
    while sim.poll() is None:
        if daemon.poll() is not None:
            fail(f"stewart-calibd exited with {daemon.returncode} during the soak; see {tmp}/daemon.log")
        samples.append((time.monotonic() - t0, rss_mib(daemon.pid)))
        if time.monotonic() >= next_report:
            next_report += 60
            with lock:
                st = statuses[-1][1] if statuses else None
            if st:
                print(f"  {samples[-1][0] / 60:5.1f} min: RSS {samples[-1][1]:.1f} MiB, pairs {st.frames_in} "
                      f"(dropped {st.frames_dropped}), legs {st.leg_messages_in}", flush=True)
        time.sleep(5)
    time.sleep(1.5)  # the last legs and one more status
    with lock:
        st = statuses[-1][1]
        p99 = [(t - t0, dict(zip(s.stage, s.latency_p99_us)).get("total", 0.0),
                dict(zip(s.stage, s.stage_samples)).get("total", 0)) for t, s in statuses]
    rc_daemon = stop(daemon, signal.SIGINT)
    stop_rx.set()
    th.join()

    warmup = 120 if a.minutes >= 5 else 60
    warm = [r for t, r in samples if t >= warmup] or [r for _, r in samples]
    first = [r for t, r in samples if warmup <= t < warmup + 60] or warm[:12]
    last = [r for t, r in samples if t >= samples[-1][0] - 60] or warm[-12:]
    spread = max(warm) - min(warm)
    drift = statistics.median(last) - statistics.median(first)
    busy = [(t, v) for t, v, n in p99 if n > 0]
    fifth = max(1, len(busy) // 5)
    p99_first = statistics.median(v for _, v in busy[:fifth]) / 1000 if busy else float("nan")
    p99_last = statistics.median(v for _, v in busy[-fifth:]) / 1000 if busy else float("nan")
    # What the simulator published (its summary line), against what the daemon received.
    m = re.search(r"(\d+) leg readings", open(os.path.join(tmp, "sim.log")).read())
    published = int(m.group(1)) if m else seen["legs"]
    lost = published - st.leg_messages_in
    res = {
        "minutes": a.minutes, "hz": a.hz, "pairs_in": st.frames_in, "pairs_dropped": st.frames_dropped,
        "frames_measured": st.frames_measured, "legs_published": published, "legs_seen_here": seen["legs"],
        "legs_in_daemon": st.leg_messages_in,
        "legs_refused": st.leg_messages_rejected, "legs_lost": lost,
        "rss_mib_after_warmup": {"min": min(warm), "max": max(warm), "spread": spread, "drift": drift},
        "latency_total_p99_ms": {"first_fifth_median": p99_first, "last_fifth_median": p99_last},
        "daemon_exit": rc_daemon,
    }
    print(json.dumps(res, indent=2))
    if a.json:
        with open(a.json + ".tmp", "w") as f:
            json.dump(res, f, indent=2)
        os.replace(a.json + ".tmp", a.json)
    problems = []
    if abs(drift) > 5 or spread > 10:
        problems.append(f"RSS not flat: spread {spread:.2f} MiB, drift {drift:+.2f} MiB")
    if st.frames_measured < 0.9 * st.frames_in:
        problems.append(f"only {st.frames_measured} of {st.frames_in} pairs measured")
    if lost > 0 or st.leg_messages_rejected > 0:
        problems.append(f"leg readings lost {lost}, refused {st.leg_messages_rejected}")
    if rc_daemon != 0:
        problems.append(f"daemon exit {rc_daemon}")
    if problems:
        fail("; ".join(problems) + f" (files in {tmp})")
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
