#!/usr/bin/env python3
"""[V3] item 4: replay speed with and without tracking, and the tracked poses against full detection and the truth.

  .venv/bin/python bench/replay_tracking.py --build build [--seconds-per-pose 1.0] [--keep DIR]

stewart-sim --log (no network: it writes the LCM log itself) visits 7 poses of a generated schedule with 20 stereo
pairs/s (2048x1536, the coded-target rig of config/rig.yaml); then `stewart-calibd --replay --measure-all` measures
every pair three times: full detection, tracking.redetect_every 10 and 30. Prints pairs/s (wall and CPU), and for each
the RMS position error against the simulator's truth and the RMS difference to full detection over the same pairs.
"""
import argparse
import math
import os
import re
import resource
import subprocess
import sys
import tempfile
import time


def poses(path, channel, T):
    out = {}
    for ev in T.lcm.EventLog(path, "r"):
        if ev.channel == channel:
            m = T.measured_pose_t.decode(ev.data)
            if channel != "STEWART_MEASURED_POSE" or m.status == 0:
                out[m.utime] = m
    return out


def rms_um(a, b):
    common = sorted(set(a) & set(b))
    d = [math.dist(a[u].t_mm, b[u].t_mm) for u in common]
    return len(common), 1000 * math.sqrt(sum(x * x for x in d) / max(len(d), 1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--seconds-per-pose", type=float, default=1.0)
    ap.add_argument("--keep")
    a = ap.parse_args()
    build, src = os.path.abspath(a.build), os.path.abspath(a.source)
    sys.path.insert(0, os.path.join(build, "lcmtypes", "python"))
    import lcm  # noqa: E402
    from stewart import measured_pose_t  # noqa: E402
    T = argparse.Namespace(lcm=lcm, measured_pose_t=measured_pose_t)
    bin_, cfgdir = os.path.join(build, "bin"), os.path.join(src, "config")
    tmp = a.keep or tempfile.mkdtemp(prefix="stewart-replay-tracking-")
    os.makedirs(tmp, exist_ok=True)
    sched = os.path.join(tmp, "schedule.yaml")
    subprocess.run([os.path.join(bin_, "stewart"), "schedule", "generate", "--poses", "7", "--validation", "0",
                    "--position-range", "40", "40", "25", "--orientation-range-deg", "8", "8", "8", "--out", sched],
                   check=True, capture_output=True)
    text = open(sched).read().replace("calibration_poses:\n", "calibration_poses:\n  - [0, 0, 520, 0, 0, 0]\n", 1)
    sim_sched = os.path.join(tmp, "schedule-sim.yaml")
    open(sim_sched, "w").write(text)
    rig = open(os.path.join(cfgdir, "rig.yaml")).read()
    rig = re.sub(r"^(platform|stereo_calibration|target_layout): (\S+)",
                 lambda m: f"{m.group(1)}: {os.path.join(cfgdir, m.group(2))}", rig, flags=re.M)
    rig = re.sub(r"^(  schedule: )(\S+)", lambda m: m.group(1) + sched, rig, flags=re.M)
    rig = re.sub(r"^(  mode: )active", r"\1passive", rig, flags=re.M)
    configs = {}
    for k in (0, 10, 30):
        configs[k] = os.path.join(tmp, f"rig-K{k}.yaml")
        open(configs[k], "w").write(re.sub(r"^(      redetect_every: )0", rf"\g<1>{k}", rig, flags=re.M))
    truth, log = os.path.join(tmp, "truth.yaml"), os.path.join(tmp, "run.lcm")
    subprocess.run([os.path.join(bin_, "stewart-sim"), "--config", configs[0], "--write-truth", truth, "--seed", "2"],
                   check=True, capture_output=True)
    subprocess.run([os.path.join(bin_, "stewart-sim"), "--config", configs[0], "--truth", truth, "--log", log,
                    "--schedule", sim_sched, "--dwell-s", str(a.seconds_per_pose), "--images-hz", "20",
                    "--survey-s", "2.5"], check=True, capture_output=True)
    print(f"log: {os.path.getsize(log) / 1e9:.2f} GB; load {os.getloadavg()[0]:.1f}", flush=True)
    truth_poses = poses(log, "STEWART_SIM_TRUTH", T)
    results = {}
    for k, cfg in configs.items():
        out_log = os.path.join(tmp, f"poses-K{k}.lcm")
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.monotonic()
        r = subprocess.run([os.path.join(bin_, "stewart-calibd"), "--config", cfg, "--replay", log, "--out",
                            os.path.join(tmp, f"out-K{k}"), "--start", "--no-progress", "--measure-all",
                            "--out-log", out_log], capture_output=True, text=True)
        wall = time.monotonic() - t0
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        m = re.search(r"(\d+) pairs \((\d+) measured\)", r.stdout)
        if not m:
            sys.exit(f"replay K={k} printed no summary: {r.stdout[-500:]} {r.stderr[-500:]}")
        pairs = int(m.group(2))
        results[k] = poses(out_log, "STEWART_MEASURED_POSE", T)
        n, vs_truth = rms_um(results[k], truth_poses)
        line = (f"{'full detection' if k == 0 else f'tracking K={k}':>15}: {pairs} pairs in {wall:.2f} s = "
                f"{pairs / wall:.0f} pairs/s (process CPU {cpu:.2f} s, {1000 * cpu / pairs:.2f} ms per pair); "
                f"{len(results[k])} poses, RMS vs truth {vs_truth:.2f} um")
        if k:
            n, vs_full = rms_um(results[k], results[0])
            line += f", vs full detection {vs_full:.2f} um over {n} pairs"
        print(line, flush=True)
    if not a.keep:
        subprocess.run(["rm", "-rf", tmp])


if __name__ == "__main__":
    main()
