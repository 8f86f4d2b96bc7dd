#!/usr/bin/env python3
"""[P1] acceptance 1, the run: the example controller shim (built against the installed package) between the installed
stewart-calibd and the installed stewart-sim, only inside scripts/netns-run; tests/integration/install_kit.sh calls it.

  stewart-calibd --start (an 8 + 4 pose schedule, coded targets)  <- STEWART_LEGS --  controller-shim  <- SIM_DRIVE_LEGS --  stewart-sim
                                                          -- STEWART_POSE_REQUEST ->          -- SIM_DRIVE_REQUEST ->
                                                          -- STEWART_KINEMATIC_PARAMS ->  shim, Python kit client
stewart-sim is the lab's controller here (its legs and pose-request channels renamed, so the daemon hears only the
shim) and renders the cameras. Checks: the schedule completes and the parameters are accepted; the shim obeyed
every pose request and refused none; the shim's IK with the identified parameters at a probe pose equals
`stewart ik` on the session's geometry.yaml, and so does the Python kit client's, run with Debian's python3 and
only the installed modules (the bundled lcm); every process stops on SIGINT with exit 0.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time

from children import fail, rig_config, spawn, stop  # tests/integration/children.py

URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
PROBE = [12.0, -8.0, 530.0, 3.0, -2.0, 4.0]  # x y z (mm) alpha beta gamma (deg)

PY_CLIENT = r"""
import math, sys, time
import lcm
import stewart_calib
from stewart_calib import ControllerClient
assert "/stewart-calib/python/" in stewart_calib.__file__ and "/stewart-calib/python/" in lcm.__file__, \
    (stewart_calib.__file__, lcm.__file__)
lc = lcm.LCM(sys.argv[1])
got = []
c = ControllerClient(lc, on_params=lambda g: got.append(g) if g.identified else None)
end = time.time() + float(sys.argv[2])
while not got and time.time() < end:
    c.handle(100)
if not got:
    sys.exit("no identified parameters received")
p = [float(v) for v in sys.argv[3:9]]
q = got[0].ik(p[:3], [math.radians(v) for v in p[3:]])
print(got[0].calibration_id, " ".join(f"{v:.9f}" for v in q))
"""


POSES = (8, 4)  # calibration, validation


def write_configs(prefix, tmp, schedule):
    cfgdir = os.path.join(prefix, "share", "stewart-calib", "config")
    rig = re.sub(r"^(  stage: )dots", r"\1coded_targets", rig_config(cfgdir, schedule), flags=re.M)
    daemon_cfg = os.path.join(tmp, "rig.yaml")
    open(daemon_cfg, "w").write(rig)
    sim = re.sub(r"^(  legs: )STEWART_LEGS", r"\1SIM_DRIVE_LEGS", rig, flags=re.M)
    sim = re.sub(r"^(  pose_request: )STEWART_POSE_REQUEST", r"\1SIM_DRIVE_REQUEST", sim, flags=re.M)
    if sim.count("SIM_DRIVE_") != 2:
        fail("config/rig.yaml: channels.legs / channels.pose_request lines not found to rename for stewart-sim")
    sim_cfg = os.path.join(tmp, "sim.yaml")
    open(sim_cfg, "w").write(sim)
    return daemon_cfg, sim_cfg, os.path.join(cfgdir, "platforms", "reference.yaml")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--prefix", required=True)
    ap.add_argument("--shim", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--tmp", required=True)
    ap.add_argument("--timeout-s", type=float, default=300)
    a = ap.parse_args()
    if os.environ.get("STEWART_IN_NETNS") != "1":
        fail("run me inside scripts/netns-run (udpm multicast must stay on a private loopback)")
    bin_ = os.path.join(a.prefix, "bin")
    # A short schedule (8 + 4 poses, by the installed `stewart`): the whole kit path in half the quick
    # schedule's time (CI).
    schedule = os.path.join(a.tmp, "schedule.yaml")
    subprocess.run([os.path.join(bin_, "stewart"), "schedule", "generate", "--poses", str(POSES[0]), "--validation",
                    str(POSES[1]), "--position-range", "40", "40", "25", "--orientation-range-deg", "8", "8", "8",
                    "--out", schedule], check=True, capture_output=True)
    daemon_cfg, sim_cfg, platform = write_configs(a.prefix, a.tmp, schedule)
    truth = os.path.join(a.tmp, "truth.yaml")
    subprocess.run([os.path.join(bin_, "stewart-sim"), "--config", sim_cfg, "--write-truth", truth, "--seed", "2"],
                   check=True, capture_output=True)
    session = os.path.join(a.tmp, "session")
    logs = {n: open(os.path.join(a.tmp, n + ".log"), "w") for n in ("stewart-calibd", "stewart-sim", "shim", "python")}
    t0 = time.monotonic()
    daemon = spawn([os.path.join(bin_, "stewart-calibd"), "--config", daemon_cfg, "--lcm-url", URL, "--start",
                    "--session", session], stdout=logs["stewart-calibd"], stderr=subprocess.STDOUT)
    shim = spawn([a.shim, "--platform", platform, "--lcm-url", URL, "--rate-hz", "200",
                  "--probe", " ".join(str(v) for v in PROBE)], stdout=subprocess.PIPE, stderr=logs["shim"], text=True)
    # Debian's python3 with nothing but the installed modules on its path (no venv, no build tree).
    py_env = {"PATH": "/usr/bin:/bin", "PYTHONPATH": os.path.join(a.prefix, "lib", "stewart-calib", "python")}
    py = spawn(["/usr/bin/python3", "-c", PY_CLIENT, URL, str(a.timeout_s)] + [str(v) for v in PROBE],
               stdout=subprocess.PIPE, stderr=logs["python"], text=True, env=py_env)
    time.sleep(0.5)
    # --survey-s 5: the daemon averages bb_T_ee over the first 20 pairs that see {bb} (measurement.coded_targets.
    # bb_T_ee_frames); at 10 pairs/s a 2 s survey is exactly 20 and one pair dropped while rendering under load
    # leaves bb_T_ee unknown, so every pose fails "reference cluster not measured".
    sim = spawn([os.path.join(bin_, "stewart-sim"), "--config", sim_cfg, "--truth", truth, "--seed", "2",
                 "--lcm-url", URL, "--images-hz", "10", "--survey-s", "5", "--quiet"],
                stdout=logs["stewart-sim"], stderr=subprocess.STDOUT)
    procs = [("stewart-calibd", daemon), ("stewart-sim", sim), ("controller-shim", shim)]
    report = os.path.join(session, "report.json")
    while not os.path.exists(report):
        if time.monotonic() - t0 > a.timeout_s:
            fail(f"no {report} after {a.timeout_s:.0f} s; logs in {a.tmp}")
        for name, p in procs:
            if p.poll() is not None:
                fail(f"{name} exited with {p.returncode} before the schedule ended; logs in {a.tmp}")
        time.sleep(0.5)
    schedule_s = time.monotonic() - t0
    try:
        py_out, _ = py.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        fail(f"the Python kit client received no identified parameters; see {a.tmp}/python.log")
    if py.returncode != 0:
        fail(f"the Python kit client failed ({py.returncode}): {open(os.path.join(a.tmp, 'python.log')).read()}")
    time.sleep(1.5)  # the shim gets the latched parameters with the next status period
    codes = {name: stop(p) for name, p in reversed(procs)}
    shim_out = shim.stdout.read()
    bad = {n: c for n, c in codes.items() if c != 0}
    if bad:
        fail(f"exit codes on SIGINT: {bad}; logs in {a.tmp}")

    r = json.load(open(report))
    if not os.path.exists(os.path.join(session, "geometry.yaml")):
        fail(f"the identified parameters were not accepted: {r.get('gate', r.get('accepted'))}")
    summary = shim_out.strip().splitlines()[-1]
    m = re.match(r"shim: (\d+) readings published, (\d+) requests obeyed, (\d+) refused, (\d+) parameter sets applied",
                 summary)
    if not m:
        fail(f"shim summary not found in its output: {shim_out[-500:]}")
    published, obeyed, refused, applied = (int(g) for g in m.groups())
    totals = {int(t) for t in re.findall(r"^shim: pose \d+/(\d+) accepted$", shim_out, re.M)}
    total = max(totals) if totals else 0
    if refused != 0 or total != sum(POSES) or obeyed < total:
        fail(f"the shim obeyed {obeyed} of {total} pose requests and refused {refused} (the schedule has {sum(POSES)})")
    probes = re.findall(r"^shim: parameters applied: (\S+) \(identified, model \S+\); probe q_mm = (.*)$", shim_out, re.M)
    if not probes:
        fail(f"the shim never applied identified parameters: {shim_out[-800:]}")
    shim_id, shim_q = probes[-1][0], [float(v) for v in probes[-1][1].split()]
    ik = subprocess.run([os.path.join(bin_, "stewart"), "ik", "--platform", os.path.join(session, "geometry.yaml"),
                         "--pose"] + [str(v) for v in PROBE] + ["--json"], capture_output=True, text=True)
    if ik.returncode not in (0, 1):
        fail(f"stewart ik: {ik.stderr}")
    want = json.loads(ik.stdout)["q_mm"]
    py_id, *py_q = py_out.split()
    py_q = [float(v) for v in py_q]
    d_shim = max(abs(x - y) for x, y in zip(shim_q, want))
    d_py = max(abs(x - y) for x, y in zip(py_q, want))
    print(f"kit: schedule done in {schedule_s:.0f} s ({total} poses); shim published {published} readings at 200 Hz, "
          f"obeyed {obeyed}, refused {refused}, applied {applied} parameter sets (the last {shim_id}); held-out error "
          f"{r['before_mean_mm']:.4f} -> {r['after_mean_mm']:.4f} mm", flush=True)
    print(f"kit: IK at the probe pose with the identified parameters: shim vs `stewart ik` of geometry.yaml "
          f"{d_shim:.2e} mm, Python client (Debian python3, installed modules) {d_py:.2e} mm", flush=True)
    if shim_id != py_id or d_shim > 1e-6 or d_py > 1e-6:
        fail(f"IK disagrees: shim {shim_id} {shim_q}, python {py_id} {py_q}, stewart ik {want}")


if __name__ == "__main__":
    main()
