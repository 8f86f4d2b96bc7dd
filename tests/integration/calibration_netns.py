#!/usr/bin/env python3
"""Multi-process test of the calibration loop ([D2] acceptance 2, 3, 4), only inside scripts/netns-run.

  scripts/netns-run .venv/bin/python tests/integration/calibration_netns.py --build build [--keep]

1. live:      lcm-logger (every channel) + stewart-calibd --start + stewart-sim (10 pairs/s) run a 10 + 3 pose
              schedule; the identified parameters are published and written (session A); the log decodes
              completely and the measured poses match the simulator's truth.
   disk full: session A lives on a 1 MiB tmpfs (private mount namespace: run under `unshare -m`); after two
              journalled samples a filler takes the rest of it ([R1] item 3, ENOSPC while the journal is
              written): the status says why, the samples captured meanwhile are kept in memory, and once the
              filler goes they are written — the journal ends with every pose once, in order, no torn line.
2. late:      a controller process started after the identification still receives them (latched).
3. replay:    stewart-calibd --replay of the logger's log gives A's parameters bit for bit (session R).
4. logplayer: lcm-logplayer plays the log into a second live daemon (session B): same parameters within 1e-9 mm.
5. kill -9:   20 replays killed at random moments and continued with --replay --resume: R's parameters bit for bit.
              Two kill chains run at a time (a replay keeps about one core busy).
A live daemon that lost pairs to the network (udpm) cannot be reproduced exactly by anything; the test then
says so and compares with a tolerance instead of failing for the network's sake.
"""
import argparse
import concurrent.futures
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

from children import fail, rig_config, spawn, stop, test_paths  # tests/integration/children.py

URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"


def params(report_path):
    j = json.load(open(report_path))
    if not j.get("accepted"):
        fail(f"{report_path}: not accepted: {j.get('reason')}")
    return [j["identified_params"][n] for n in j["parameter_order"]], j


def max_diff(a, b):
    return max(abs(x - y) for x, y in zip(a, b))


def wait_file(path, seconds, procs=()):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if os.path.exists(path):
            return True
        for name, p in procs:
            if p.poll() is not None:
                fail(f"{name} exited with {p.returncode}")
        time.sleep(0.2)
    return False


class DiskFull:
    """Session A on a small tmpfs that a filler file takes while the daemon journals ([R1] item 3: ENOSPC)."""

    def __init__(self, session, env, venv_bin):
        self.session, self.journal = session, os.path.join(session, "journal.jsonl")
        os.makedirs(session)
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "stewart-disk-full", session],
                           capture_output=True, text=True)
        if r.returncode != 0:
            fail(f"cannot mount a tmpfs for the disk-full step ({r.stderr.strip()}): run me under "
                 "`unshare -m --propagation private` inside scripts/netns-run (tests/integration/CMakeLists.txt does)")
        # The schedule status messages, heard by a listener of our own (the logger's file is still being written).
        self.listener = spawn([os.path.join(venv_bin, "python"), "-u", "-c", f"""
import lcm, sys
from stewart import schedule_status_t
lc = lcm.LCM("{URL}")
def on(ch, d):
    m = schedule_status_t.decode(d)
    print(m.captured_calibration + m.captured_validation + m.skipped, m.message.replace(chr(10), " "), flush=True)
lc.subscribe("STEWART_SCHEDULE_STATUS", on)
while True:
    lc.handle()
"""], env=env, stdout=subprocess.PIPE, text=True)
        self.lines = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.listener.stdout:
            n, _, msg = line.rstrip("\n").partition(" ")
            self.lines.append((int(n), msg))

    def _journal_lines(self):
        return sum(1 for _ in open(self.journal)) if os.path.exists(self.journal) else 0

    def _wait(self, what, pred, seconds, procs):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if pred():
                return
            for name, p in procs:
                if p.poll() is not None:
                    fail(f"disk full: {name} exited with {p.returncode} while waiting for {what}")
            time.sleep(0.05)
        fail(f"disk full: no {what} within {seconds} s; last status {self.lines[-1:]!r}")

    def run(self, procs):
        self._wait("two journalled samples", lambda: self._journal_lines() >= 3, 120, procs)
        filler = os.path.join(self.session, "filler")
        fd = os.open(filler, os.O_WRONLY | os.O_CREAT, 0o644)
        for block in (65536, 512, 1):  # until not one byte more fits
            try:
                while True:
                    os.write(fd, b"\0" * block)
            except OSError:
                pass
        os.close(fd)
        captured = lambda: max((n for n, _ in self.lines), default=0)  # noqa: E731
        # tmpfs gives whole pages: the journal may still grow into its last page's slack before a write fails.
        self._wait("status naming the full disk", lambda: any(m.startswith("journal: ") and "space" in m
                                                             for _, m in self.lines), 60, procs)
        on_disk = self._journal_lines()  # the failed write was cut back to the last whole line
        self._wait("two more poses captured while the disk is full", lambda: captured() >= on_disk - 1 + 2, 120, procs)
        kept = captured() - (self._journal_lines() - 1)
        if self._journal_lines() != on_disk:
            fail(f"disk full: the journal changed from {on_disk} to {self._journal_lines()} lines on a full disk")
        full_msg = next(m for _, m in self.lines if m.startswith("journal: "))
        os.remove(filler)
        self._wait("the kept entries written once there is room", lambda: any("kept entries written" in m
                                                                             for _, m in self.lines), 30, procs)
        self.report = (f"disk full after {on_disk - 1} samples: status {full_msg[:90]!r}; {kept} poses kept in memory "
                       f"and written when the filler went")

    def check_journal(self, poses):
        text = open(self.journal).read()
        lines = text.split("\n")
        if lines[-1] != "":
            fail("disk full: the journal ends in a torn line")
        entries = [json.loads(x) for x in lines[1:-1]]
        idx = [e["index"] for e in entries]
        if idx != list(range(poses)):
            fail(f"disk full: journal indices {idx}, expected each of 0..{poses - 1} once, in order")
        self.listener.kill()
        print(f"1d. {self.report}; the journal holds all {poses} poses once, in order", flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--keep", action="store_true")
    a = ap.parse_args()
    build, src, bin_, venv_bin = test_paths(a, "udpm multicast must stay on a private loopback")
    env = dict(os.environ, PYTHONPATH=os.path.join(build, "lcmtypes", "python"))
    tmp = tempfile.mkdtemp(prefix="stewart-calibration-")
    cfgdir = os.path.join(src, "config")

    # Configuration: rig.yaml with absolute paths, the coded-target stage, a short schedule.
    sched = os.path.join(tmp, "schedule.yaml")
    subprocess.run([os.path.join(bin_, "stewart"), "schedule", "generate", "--poses", "10", "--validation", "3",
                    "--position-range", "40", "40", "25", "--orientation-range-deg", "8", "8", "8", "--out", sched],
                   check=True, capture_output=True)
    rig = rig_config(cfgdir, sched)
    rig = rig.replace("status_period_ms: 1000", "status_period_ms: 500")
    cfg = os.path.join(tmp, "rig.yaml")
    open(cfg, "w").write(rig)
    truth = os.path.join(tmp, "truth.yaml")
    subprocess.run([os.path.join(bin_, "stewart-sim"), "--config", cfg, "--write-truth", truth, "--seed", "3"],
                   check=True, capture_output=True)

    # 1. live
    log = os.path.join(tmp, "live.lcm")
    logger = spawn([os.path.join(venv_bin, "lcm-logger"), "-f", "-q", f"--lcm-url={URL}", log])
    A = os.path.join(tmp, "A")
    disk = DiskFull(A, env, venv_bin)
    daemon_log = open(os.path.join(tmp, "daemon-A.log"), "w")
    daemon = spawn([os.path.join(bin_, "stewart-calibd"), "--config", cfg, "--lcm-url", URL, "--start",
                               "--session", A], stdout=daemon_log, stderr=subprocess.STDOUT)
    time.sleep(0.5)
    sim_log = open(os.path.join(tmp, "sim.log"), "w")
    sim = spawn([os.path.join(bin_, "stewart-sim"), "--config", cfg, "--truth", truth, "--seed", "3",
                            "--lcm-url", URL, "--images-hz", "10", "--survey-s", "3"],  # 20 pairs for bb_T_ee + 10
                           stdout=sim_log, stderr=subprocess.STDOUT)
    t0 = time.monotonic()
    disk.run([("stewart-calibd", daemon), ("stewart-sim", sim)])
    if not wait_file(os.path.join(A, "report.json"), 240, [("stewart-calibd", daemon), ("stewart-sim", sim)]):
        fail(f"no report.json in {A} after 240 s; see {tmp}/daemon-A.log")
    time.sleep(0.5)
    disk.check_journal(13)
    live, jA = params(os.path.join(A, "report.json"))
    print(f"1. live: schedule and identification in {time.monotonic() - t0:.0f} s; held-out error "
          f"{jA['before_mean_mm']:.4f} -> {jA['after_mean_mm']:.4f} mm; pairs {jA['frames']}, dropped "
          f"{jA['frames_dropped']}", flush=True)
    if not os.path.exists(os.path.join(A, "geometry.yaml")):
        fail("geometry.yaml not written")

    # 2. a controller that starts after the identification
    late = subprocess.run([os.path.join(venv_bin, "python"), "-c", f"""
import lcm, sys, time
from stewart import kinematic_params_t
lc = lcm.LCM("{URL}")
got = []
lc.subscribe("STEWART_KINEMATIC_PARAMS", lambda ch, d: got.append(kinematic_params_t.decode(d)))
end = time.time() + 5
while not got and time.time() < end:
    lc.handle_timeout(100)
if not got:
    sys.exit(3)
p = got[0]
print(p.source, p.calibration_id, repr(p.delta_zeta_mm[0]), p.model or "-", max(abs(k) for k in p.actuator_scale))
"""], env=env, capture_output=True, text=True, timeout=30)
    if late.returncode != 0:
        fail(f"a late controller received no parameters (exit {late.returncode}): {late.stderr}")
    source, cal_id, dz0, model, kmax = late.stdout.split()
    if model != "paper" or float(kmax) != 0.0:
        fail(f"the late controller got model {model!r}, largest |k_i| {kmax}: expected the paper model, no k_i")
    if int(source) != 1 or abs(float(dz0) - live[0]) > 1e-12:
        fail(f"the late controller got {late.stdout!r}, expected the identified parameters (B1.x = {live[0]!r})")
    print(f"2. late controller: identified parameters of {cal_id} received (latched)", flush=True)
    for name, p in (("stewart-sim", sim), ("stewart-calibd", daemon), ("lcm-logger", logger)):
        rc = stop(p)
        if rc != 0:
            fail(f"{name} exit code {rc} on SIGINT")
    status = subprocess.run([os.path.join(venv_bin, "python"), "-c", f"""
import lcm
from stewart import daemon_status_t
last = None
for ev in lcm.EventLog("{log}", "r"):
    if ev.channel == "STEWART_DAEMON_STATUS":
        last = daemon_status_t.decode(ev.data)
print(last.frames_in, last.frames_dropped, last.leg_messages_in)
"""], env=env, capture_output=True, text=True)
    frames_in, dropped, legs_in = (int(x) for x in status.stdout.split())
    count = subprocess.run([os.path.join(venv_bin, "python"), "-c", f"""
import lcm
n = {{"STEWART_STEREO": 0, "STEWART_LEGS": 0}}
for ev in lcm.EventLog("{log}", "r"):
    if ev.channel in n:
        n[ev.channel] += 1
print(n["STEWART_STEREO"], n["STEWART_LEGS"])
"""], env=env, capture_output=True, text=True)
    logged_pairs, logged_legs = (int(x) for x in count.stdout.split())
    # udpm: the logger and the daemon have sockets of their own and may lose different datagrams.
    exact = dropped == 0 and frames_in == logged_pairs and legs_in == logged_legs
    print(f"   log {os.path.getsize(log) / 1e9:.2f} GB: {logged_pairs} pairs and {logged_legs} leg readings logged; "
          f"the daemon received {frames_in} and {legs_in}, dropped {dropped} -> "
          f"{'exact comparison' if exact else 'the network lost messages on one side: tolerance 0.05 mm'}")

    # The live session's log: every channel decodes with the generated Python types, and the coded-target
    # measurement of every measured pair matches the simulator's truth ([D1] acceptance 2 on the real stage).
    r = subprocess.run([os.path.join(venv_bin, "python"), os.path.join(src, "tests", "integration", "check_log.py"), log,
                        "--require", "STEWART_STEREO", "STEWART_LEGS", "STEWART_MEASURED_POSE", "STEWART_DAEMON_STATUS",
                        "STEWART_SIM_TRUTH", "STEWART_POSE_REQUEST", "STEWART_SCHEDULE_STATUS",
                        "STEWART_KINEMATIC_PARAMS"], env=env, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"the log does not decode completely: {r.stdout[-1500:]} {r.stderr[-1500:]}")
    acc = subprocess.run([os.path.join(venv_bin, "python"), "-c", f"""
import lcm, math
from stewart import measured_pose_t
truth, meas = {{}}, []
for ev in lcm.EventLog("{log}", "r"):
    if ev.channel == "STEWART_SIM_TRUTH":
        m = measured_pose_t.decode(ev.data); truth[m.utime] = m
    elif ev.channel == "STEWART_MEASURED_POSE":
        m = measured_pose_t.decode(ev.data)
        if m.status == measured_pose_t.STATUS_OK: meas.append(m)
dp, da = [], []
for m in meas:
    t = truth.get(m.utime)
    if t is None: continue
    dp.append(math.dist(m.t_mm, t.t_mm)); da.append(max(abs(a - b) for a, b in zip(m.angles_rad, t.angles_rad)))
print(len(dp), math.sqrt(sum(x * x for x in dp) / len(dp)), max(dp), math.degrees(max(da)))
"""], env=env, capture_output=True, text=True)
    n, rms, worst, worst_deg = acc.stdout.split()
    n, rms, worst, worst_deg = int(n), float(rms), float(worst), float(worst_deg)
    print(f"   log decodes completely; {n} measured poses vs the truth: RMS {rms * 1000:.1f} um, worst "
          f"{worst * 1000:.1f} um, worst angle {worst_deg:.4f} deg", flush=True)
    # Bounds: [V2]'s one-target-hidden bound (30 um) on the RMS; every single pair within 0.1 mm / 0.02 deg
    # (moving pairs included: the truth is the pose at the exposure).
    if n < 100 or rms > 0.030 or worst > 0.1 or worst_deg > 0.02:
        fail(f"measured poses vs truth: n {n}, RMS {rms} mm, worst {worst} mm, {worst_deg} deg")

    # 3. replay
    R = os.path.join(tmp, "R")
    t = time.monotonic()
    r = subprocess.run([os.path.join(bin_, "stewart-calibd"), "--config", cfg, "--replay", log, "--out", R, "--start",
                        "--no-progress"], capture_output=True, text=True, timeout=600)
    print("3. replay:", r.stdout.strip()[:300], flush=True)
    if r.returncode != 0:
        fail(f"replay exit {r.returncode}: {r.stderr[-2000:]}")
    replay_s = time.monotonic() - t
    replayed, _ = params(os.path.join(R, "report.json"))
    d = max_diff(replayed, live)
    print(f"   replay vs live: max |difference| {d:.3g} mm ({replay_s:.1f} s)")
    if exact and replayed != live:
        fail("replay of the log differs from the live run that made it")
    if not exact and d > 0.05:
        fail(f"replay differs from the live run by {d} mm")

    # 4. lcm-logplayer into a second live daemon
    B = os.path.join(tmp, "B")
    daemon_b = spawn([os.path.join(bin_, "stewart-calibd"), "--config", cfg, "--lcm-url", URL, "--start",
                                 "--session", B], stdout=open(os.path.join(tmp, "daemon-B.log"), "w"),
                                stderr=subprocess.STDOUT)
    time.sleep(0.5)
    # Only the rig's channels: the log also holds daemon A's pose requests, and a daemon that sees another
    # session's pose requests refuses to drive the platform ([R1] defect 5).
    player = spawn([os.path.join(venv_bin, "lcm-logplayer"), f"--lcm-url={URL}",
                    "--regexp=^STEWART_(LEGS|STEREO|CAM_LEFT|CAM_RIGHT|COMMAND)$", log],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if not wait_file(os.path.join(B, "report.json"), 300, [("stewart-calibd B", daemon_b)]):
        fail("the second daemon produced no report.json")
    time.sleep(0.3)
    stop(player)
    stop(daemon_b)
    played, _ = params(os.path.join(B, "report.json"))
    d = max_diff(played, replayed)
    print(f"4. lcm-logplayer -> second daemon: max |difference| to the replay {d:.3g} mm", flush=True)
    if d > 1e-9:
        print("   (the second daemon received", json.load(open(os.path.join(B, "report.json")))["frames"],
              "pairs over udpm)")
        fail(f"the second live daemon differs by {d} mm (> 1e-9 mm)")

    # 5. kill -9 at random moments, then --resume; two kill chains at a time (each replay uses about one core).
    rng = random.Random(2024)
    moments = [rng.uniform(0.05, replay_s) for _ in range(a.kills)]

    def kill_and_resume(k):
        K = os.path.join(tmp, f"K{k}")
        p = spawn([os.path.join(bin_, "stewart-calibd"), "--config", cfg, "--replay", log, "--out", K,
                   "--start", "--no-progress"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(moments[k])
        killed = p.poll() is None
        if killed:
            p.send_signal(signal.SIGKILL)
        p.wait()
        journal = os.path.join(K, "journal.jsonl")
        n = sum(1 for _ in open(journal)) - 1 if os.path.exists(journal) else 0
        r = subprocess.run([os.path.join(bin_, "stewart-calibd"), "--config", cfg, "--replay", log, "--resume", K,
                            "--start", "--no-progress"], capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            return f"kill {k + 1}: resume exit {r.returncode}: {r.stdout[-500:]} {r.stderr[-1500:]}"
        resumed, _ = params(os.path.join(K, "report.json"))
        if resumed != replayed:
            return f"kill {k + 1} (journal entries {n}): resumed parameters differ by {max_diff(resumed, replayed)} mm"
        print(f"5. kill {k + 1:2d}: {'killed' if killed else 'finished'} with {n:2d} journal entries; resumed: identical",
              flush=True)
        shutil.rmtree(K)
        return None

    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        errors = [e for e in pool.map(kill_and_resume, range(a.kills)) if e]
    if errors:
        fail("; ".join(errors))
    if not a.keep:
        subprocess.run(["umount", A], check=False)
        shutil.rmtree(tmp)
    print("PASS" + (f"; files in {tmp}" if a.keep else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
