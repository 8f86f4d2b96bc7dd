#!/usr/bin/env python3
"""[R1] item 3: faults a rig really has, against the real stewart-calibd over udpm, only inside scripts/netns-run.

  scripts/netns-run .venv/bin/python tests/integration/faults_netns.py --build build

The test itself is the rig (Python LCM): leg readings at 200 Hz and blank 2048x1536 stereo pairs at 5 Hz
(the coded-target stage finds nothing in them: every pose fails with its reason, which is all these faults
need — the subject is the link and clock handling), on the host clock plus an offset that can jump.

1. legs:    malformed leg messages (a string length of 0) are counted and the daemon goes on; the controller restarts (seq from 1 again, clock going on), its readings pause for longer than the
            hold limit and the legs' silence timeout, then the host clock steps back by 60 s (legs and cameras).
            Expected: legs.publisher_restart 1 and legs.clock_backwards 1, no reading refused, the legs link
            SILENT during the pause and OK after it, poses with interpolated legs again after each fault.
2. cameras: per-camera image_t (input.mode image_pair): the right camera stops while the left goes on, then comes
            back late (30 ms after its partner) and once out of order. Expected: image.unpaired counted, pairs
            again after it, status cameras OK at the end.
3. two daemons on the same URL and session root, both --start: never do both drive the platform; the one that
            stops says which session was driving. A second daemon on the same session directory is refused.
Every daemon stops on SIGINT with exit 0; none crashed.
"""
import argparse
import contextlib
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time

from children import fail, spawn, stop  # tests/integration/children.py

URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
W, H = 2048, 1536


def load_types(build):
    sys.path.insert(0, os.path.join(build, "lcmtypes", "python"))
    import lcm  # noqa: E402
    from bot_core import image_t, images_t  # noqa: E402
    from stewart import daemon_status_t, leg_readings_t, measured_pose_t, schedule_status_t  # noqa: E402
    return lcm, image_t, images_t, daemon_status_t, leg_readings_t, measured_pose_t, schedule_status_t


class Rig:
    """Legs and cameras on one LCM, with faults switched by the test."""

    def __init__(self, T, mode):
        self.T, self.mode = T, mode
        self.lc = T[0].LCM(URL)
        self.offset_us = 0          # added to the host clock (a clock step)
        self.legs_on = True
        self.right_on = True
        self.right_delay_s = 0.0
        self.swap_next_right = False
        self.seq = 0
        self.stop = False
        self.pixels = bytes(W * H)
        self.status, self.poses, self.sched = [], [], []
        self.lock = threading.Lock()
        self.lc.subscribe("STEWART_DAEMON_STATUS", self._on_status)
        self.lc.subscribe("STEWART_MEASURED_POSE", self._on_pose)
        self.lc.subscribe("STEWART_SCHEDULE_STATUS", self._on_sched)

    def now(self):
        return int(time.time() * 1e6) + self.offset_us

    def _on_status(self, ch, data):
        with self.lock:
            self.status.append((time.monotonic(), self.T[3].decode(data)))

    def _on_pose(self, ch, data):
        with self.lock:
            self.poses.append((time.monotonic(), self.T[5].decode(data)))

    def _on_sched(self, ch, data):
        with self.lock:
            self.sched.append((time.monotonic(), self.T[6].decode(data)))

    def image(self, utime):
        im = self.T[1]()
        im.utime, im.width, im.height, im.row_stride = utime, W, H, W
        im.pixelformat = 1497715271  # GRAY
        im.size, im.data = W * H, self.pixels
        im.nmetadata, im.metadata = 0, []
        return im

    def run(self):
        t_next_leg = t_next_pair = time.monotonic()
        while not self.stop:
            self.lc.handle_timeout(1)
            now = time.monotonic()
            if now >= t_next_leg:
                t_next_leg += 0.005
                if self.legs_on:
                    self.seq += 1
                    m = self.T[4]()
                    m.utime, m.seq, m.q_mm, m.controller_state, m.controller_message = self.now(), self.seq, [0.0] * 6, 3, ""
                    self.lc.publish("STEWART_LEGS", m.encode())
            if now >= t_next_pair:
                t_next_pair += 0.2
                u = self.now()
                if self.mode == "images_t":
                    p = self.T[2]()
                    p.utime, p.n_images, p.images, p.image_types = u, 2, [self.image(u), self.image(u)], [0, 1]
                    self.lc.publish("STEWART_STEREO", p.encode())
                else:
                    self.lc.publish("STEWART_CAM_LEFT", self.image(u).encode())
                    if self.right_on:
                        if self.right_delay_s:
                            time.sleep(self.right_delay_s)
                        if self.swap_next_right:  # the next pair's right image first, then this one's
                            self.swap_next_right = False
                            self.lc.publish("STEWART_CAM_RIGHT", self.image(u + 200000).encode())
                        self.lc.publish("STEWART_CAM_RIGHT", self.image(u).encode())

    def last_status(self):
        with self.lock:
            return self.status[-1][1] if self.status else None


@contextlib.contextmanager
def running(T, mode):
    """The rig publishing on its own thread for the duration of the block."""
    rig = Rig(T, mode)
    th = threading.Thread(target=rig.run)
    th.start()
    try:
        yield rig
    finally:
        rig.stop = True
        th.join()


def reasons(st):
    return dict(zip(st.reason, st.reason_count))


def config(src, tmp, mode, name):
    rig = open(os.path.join(src, "config", "rig.yaml")).read()
    cfgdir = os.path.join(src, "config")
    rig = re.sub(r"^(platform|stereo_calibration|target_layout): (\S+)",
                 lambda m: f"{m.group(1)}: {os.path.join(cfgdir, m.group(2))}", rig, flags=re.M)
    rig = re.sub(r"^(  schedule: )(\S+)", lambda m: m.group(1) + os.path.join(cfgdir, "schedules", "quick.yaml"),
                 rig, flags=re.M)
    rig = rig.replace("mode: images_t ", f"mode: {mode} ")
    rig = rig.replace("session_root: sessions", f"session_root: {os.path.join(tmp, 'sessions')}")
    path = os.path.join(tmp, name)
    open(path, "w").write(rig)
    return path


def daemon(build, cfg, log, *extra):
    return spawn([os.path.join(build, "bin", "stewart-calibd"), "--config", cfg, "--lcm-url", URL, *extra],
                 stdout=open(log, "w"), stderr=subprocess.STDOUT)


def wait_status(rig, pred, limit_s, what):
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit_s:
        st = rig.last_status()
        if st is not None and pred(st):
            return st
        time.sleep(0.05)
    st = rig.last_status()
    fail(f"{what}: not within {limit_s} s; last status: {st.message if st else None!r}, "
         f"reasons {reasons(st) if st else None}")


def stop_clean(p, what):
    rc = stop(p, signal.SIGINT)
    if rc != 0:
        fail(f"{what} exited {rc} on SIGINT (crash or fault); see its log")


def legs_faults(T, build, src, tmp):
    cfg = config(src, tmp, "images_t", "legs.yaml")
    with running(T, "images_t") as rig:
        d = daemon(build, cfg, os.path.join(tmp, "daemon-legs.log"))
        wait_status(rig, lambda s: s.legs == 1 and s.cameras == 1, 15, "legs and cameras OK")
        time.sleep(1.0)
        # 1o. malformed leg and command messages (string length 0: lcm-gen's decode threw std::length_error,
        # which killed the daemon, [R1] defect 1).
        m = T[4]()
        m.utime, m.seq, m.q_mm, m.controller_state, m.controller_message = 1, 1, [0.0] * 6, 3, "x"
        b = bytearray(m.encode())
        b[8 + 8 + 8 + 48 + 1:8 + 8 + 8 + 48 + 1 + 4] = (0).to_bytes(4, "big")
        for _ in range(3):
            rig.lc.publish("STEWART_LEGS", bytes(b))
            rig.lc.publish("STEWART_COMMAND", bytes(b))  # a leg message on the command channel, too
        st = wait_status(rig, lambda s: reasons(s).get("legs.truncated", 0) == 3, 5, "malformed legs counted")
        if d.poll() is not None:
            fail(f"the daemon died on malformed messages (exit {d.returncode})")
        rejected_before = st.leg_messages_rejected
        # 1a. controller restart: seq from 1 again, its clock going on.
        rig.seq = 0
        t_restart = time.monotonic()
        time.sleep(1.5)
        st = wait_status(rig, lambda s: reasons(s).get("legs.publisher_restart", 0) == 1, 5, "publisher restart counted")
        if st.leg_messages_rejected != rejected_before or reasons(st).get("legs.duplicate_seq", 0) != 0:
            fail(f"after the restart readings were refused: rejected {st.leg_messages_rejected}, {reasons(st)}")
        t_restart_ok = time.monotonic()
        # 1b. readings pause for 1.2 s (hold 50 ms, silence 500 ms).
        rig.legs_on = False
        wait_status(rig, lambda s: s.legs == 2, 3, "legs SILENT during the pause")
        time.sleep(0.4)
        rig.legs_on = True
        wait_status(rig, lambda s: s.legs == 1, 3, "legs OK after the pause")
        time.sleep(1.0)
        # 1c. the host clock steps back by 60 s (legs and cameras alike).
        rig.offset_us = -60_000_000
        time.sleep(2.0)
        st = wait_status(rig, lambda s: reasons(s).get("legs.clock_backwards", 0) == 1, 5, "clock step counted")
        if st.leg_messages_rejected != rejected_before:
            fail(f"after the clock step readings were refused: {st.leg_messages_rejected - rejected_before}")
        with rig.lock:
            poses = list(rig.poses)
        after_restart = [p for t, p in poses if t_restart + 0.3 < t < t_restart_ok]  # before the pause began
        tail = [p for t, p in poses[-5:]]
        unavailable = sum(1 for t, p in poses if p.legs_status == 2)
        if not after_restart or any(p.legs_status == 2 for p in after_restart):
            fail(f"poses after the controller restart had no legs: {[p.legs_status for _, p in poses]}")
        if not tail or any(p.legs_status == 2 for p in tail):
            fail(f"poses after the clock step had no legs: {[p.legs_status for p in tail]}")
        if unavailable == 0:
            fail("no pose said LEGS_UNAVAILABLE during the 1.2 s pause of the legs")
        print(f"1. legs: restart and clock step counted once each, 0 readings refused; {unavailable} poses without "
              f"legs during the pause, legs interpolated again after each fault ({len(poses)} poses)", flush=True)
    stop_clean(d, "stewart-calibd (legs faults)")


def camera_faults(T, build, src, tmp):
    cfg = config(src, tmp, "image_pair", "cameras.yaml")
    with running(T, "image_pair") as rig:
        d = daemon(build, cfg, os.path.join(tmp, "daemon-cameras.log"))
        st = wait_status(rig, lambda s: s.cameras == 1 and s.frames_in >= 5, 15, "pairs from both cameras")
        rig.right_on = False
        time.sleep(1.6)
        st = wait_status(rig, lambda s: reasons(s).get("image.unpaired", 0) >= 3, 3, "left halves without partner")
        before = st.frames_in
        rig.right_on, rig.right_delay_s = True, 0.03  # back, 30 ms late (same utime: still pairs)
        time.sleep(1.2)
        rig.swap_next_right = True                    # once out of order
        time.sleep(1.2)
        st = wait_status(rig, lambda s: s.frames_in >= before + 8 and s.cameras == 1, 5, "pairs again")
        print(f"2. cameras: right camera stopped 1.6 s, then late by 30 ms and once out of order: "
              f"image.unpaired {reasons(st)['image.unpaired']}, pairs {before} -> {st.frames_in}, cameras OK",
              flush=True)
    stop_clean(d, "stewart-calibd (camera faults)")


# schedule_status_t states of a daemon that owns the platform: REQUEST, MOVING, SETTLING, CAPTURING,
# WAITING_CONFIRM and WAITING_MEASUREMENT (daemon/wire.cpp drivesPlatform).
DRIVING = (1, 2, 3, 4, 9, 10)


def two_daemons(T, build, src, tmp):
    cfg = config(src, tmp, "images_t", "two.yaml")
    with running(T, "images_t") as rig:
        a = daemon(build, cfg, os.path.join(tmp, "daemon-A.log"), "--start")
        t0 = time.monotonic()
        while time.monotonic() - t0 < 15:
            with rig.lock:
                if any(s.state in DRIVING for _, s in rig.sched):
                    break
            time.sleep(0.05)
        else:
            fail("daemon A never started its schedule")
        time.sleep(1.1)  # another second: another default session directory (the same one is refused, see below)
        b = daemon(build, cfg, os.path.join(tmp, "daemon-B.log"), "--start")
        time.sleep(4.0)
        with rig.lock:
            recent = [s for t, s in rig.sched if t > time.monotonic() - 1.5]
        ids = {s.calibration_id for s in recent}
        driving = {s.calibration_id for s in recent if s.state in DRIVING}
        if len(ids) != 2:
            fail(f"expected the schedule status of two daemons, saw {ids}")
        if len(driving) > 1:
            fail(f"two daemons drive the platform at once: {driving}")
        stopped = [s for s in recent if s.state not in DRIVING]
        said = [s.message for s in stopped if "another stewart-calibd (session" in s.message]
        if not said:
            fail(f"the daemon that does not drive does not say why: {[s.message for s in stopped]}")
        # The same session directory twice: refused at start, exit 2, with the holder's pid.
        session = next(iter(driving)) if driving else next(iter(ids))
        c = subprocess.run([os.path.join(build, "bin", "stewart-calibd"), "--config", cfg, "--lcm-url", URL,
                            "--resume", os.path.join(tmp, "sessions", session)], capture_output=True, text=True,
                           timeout=20)
        if c.returncode != 2 or "is in use by another stewart-calibd (pid" not in c.stderr + c.stdout:
            fail(f"a second daemon on session {session}: exit {c.returncode}, {(c.stderr + c.stdout)[-400:]!r}")
        print(f"3. two daemons: {len(driving)} drives ({', '.join(driving) or 'none'}); the other says: "
              f"{said[0][:110]}...; a third on the same session: exit 2, refused", flush=True)
        stop_clean(b, "stewart-calibd B")
    stop_clean(a, "stewart-calibd A")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    a = ap.parse_args()
    if os.environ.get("STEWART_IN_NETNS") != "1":
        fail("run me inside scripts/netns-run (udpm multicast must stay on a private loopback)")
    build, src = os.path.abspath(a.build), os.path.abspath(a.source)
    T = load_types(build)
    tmp = tempfile.mkdtemp(prefix="stewart-faults-")
    legs_faults(T, build, src, tmp)
    camera_faults(T, build, src, tmp)
    two_daemons(T, build, src, tmp)
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
