#!/usr/bin/env python3
"""[D4] item 3: the rig on several hosts over LCM — three network namespaces joined by veth links and a bridge.

  scripts/netns-run unshare -m --propagation private .venv/bin/python tests/integration/multihost_netns.py --build build

Hosts (network namespaces made here, inside the private namespace of scripts/netns-run, so nothing reaches a real
network; /run/netns on a tmpfs of a private mount namespace, gone when the test ends):
  rig          10.77.0.1  stewart-sim: the cameras and the controller (legs, pose requests)
  controller   10.77.0.2  the operator's side: lcm-logger of every channel but the images, stewart-command start
  calibration  10.77.0.3  stewart-calibd
joined by veth pairs on the bridge br0 (multicast snooping off), 224.0.0.0/4 routed on each host's link only,
LCM udpm with ttl=1. Runs the same short schedule (8 + 4 poses) once on one host (loopback, ttl=0) and once across
the hosts; the parameters of the two runs must agree within the run-to-run spread (every δζ within 5 σ of their
difference, σ from the runs' standard deviations), and both runs must reach the same true accuracy (stewart evaluate
--truth) within a factor 1.5 + 2 µm. Reports the bytes per second each host sent on its link.
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

from children import fail, spawn, stop, test_paths  # tests/integration/children.py

HOSTS = {"rig": "10.77.0.1", "controller": "10.77.0.2", "calibration": "10.77.0.3"}
URL_ONE = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
URL_LINK = "udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4194304"


def sh(*args, check=True):
    r = subprocess.run(list(args), capture_output=True, text=True)
    if check and r.returncode != 0:
        fail(f"{' '.join(args)}: exit {r.returncode}: {r.stderr.strip()}")
    return r.stdout


def make_network():
    """The three hosts, their veth links on br0, addresses and the multicast route on the link."""
    os.makedirs("/run/netns", exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "stewart-netns", "/run/netns"], capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"cannot mount a tmpfs on /run/netns ({r.stderr.strip()}): run me under `unshare -m --propagation "
             "private` inside scripts/netns-run (tests/integration/CMakeLists.txt does)")
    sh("ip", "link", "add", "br0", "type", "bridge", "mcast_snooping", "0")
    sh("ip", "link", "set", "br0", "up")
    for host, addr in HOSTS.items():
        link, peer = f"e-{host[:3]}", f"b-{host[:3]}"
        sh("ip", "netns", "add", host)
        sh("ip", "link", "add", peer, "type", "veth", "peer", "name", link)
        sh("ip", "link", "set", peer, "master", "br0", "up")
        sh("ip", "link", "set", link, "netns", host)
        for cmd in (["ip", "link", "set", "lo", "up"], ["ip", "addr", "add", f"{addr}/24", "dev", link],
                    ["ip", "link", "set", link, "up", "multicast", "on"],
                    ["ip", "route", "add", "224.0.0.0/4", "dev", link]):
            sh("ip", "netns", "exec", host, *cmd)


def in_host(host, args):
    return ["ip", "netns", "exec", host] + args


def tx_bytes(host):
    return int(sh("ip", "netns", "exec", host, "cat", f"/sys/class/net/e-{host[:3]}/statistics/tx_bytes"))


def wait_report(session, seconds, procs):
    path = os.path.join(session, "report.json")
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if os.path.exists(path):
            time.sleep(0.3)
            return json.load(open(path))
        for name, p in procs:
            if p.poll() is not None:
                fail(f"{name} exited with {p.returncode} before the schedule finished; see its log in "
                     f"{os.path.dirname(session)}")
        time.sleep(0.2)
    fail(f"no report.json in {session} after {seconds} s")


def run(label, tmp, bin_, cfg, truth, url, hosts, venv_bin):
    """One schedule: sim on hosts['rig'], daemon on hosts['calibration'], START from hosts['controller']."""
    session = os.path.join(tmp, f"session-{label}")
    logs = {n: open(os.path.join(tmp, f"{label}-{n}.log"), "w") for n in ("sim", "calibd", "logger", "command")}
    wrap = (lambda h, a: in_host(h, a)) if hosts else (lambda h, a: a)
    before = {h: tx_bytes(h) for h in HOSTS} if hosts else {}
    logger = spawn(wrap("controller", [os.path.join(venv_bin, "lcm-logger"), "-f", "-q", f"--lcm-url={url}", "-v",
                                       "-c", "STEWART_STEREO|STEWART_CAM_.*", os.path.join(tmp, f"{label}.lcm")]),
                   stdout=logs["logger"], stderr=subprocess.STDOUT)
    daemon = spawn(wrap("calibration", [os.path.join(bin_, "stewart-calibd"), "--config", cfg, "--lcm-url", url,
                                        "--session", session]), stdout=logs["calibd"], stderr=subprocess.STDOUT)
    sim = spawn(wrap("rig", [os.path.join(bin_, "stewart-sim"), "--config", cfg, "--truth", truth, "--seed", "5",
                             "--lcm-url", url, "--images-hz", "10", "--survey-s", "2", "--quiet"]),
                stdout=logs["sim"], stderr=subprocess.STDOUT)
    # The operator's START from the controller host, once the daemon hears the rig (its status answers).
    t0 = time.monotonic()
    start = subprocess.run(wrap("controller", [os.path.join(bin_, "stewart-command"), "--config", cfg, "--lcm-url", url,
                                               "status", "--until", "IDLE", "--wait", "20"]),
                           stdout=logs["command"], stderr=subprocess.STDOUT)
    if start.returncode != 0:
        fail(f"{label}: the daemon's status did not reach the controller host; see {logs['command'].name}")
    subprocess.run(wrap("controller", [os.path.join(bin_, "stewart-command"), "--config", cfg, "--lcm-url", url, "start",
                                       "--sender", "multihost-test"]),
                   stdout=logs["command"], stderr=subprocess.STDOUT, check=True)
    report = wait_report(session, 150, [("stewart-calibd", daemon), ("stewart-sim", sim)])
    seconds = time.monotonic() - t0
    sent = {h: (tx_bytes(h) - before[h]) / seconds for h in HOSTS} if hosts else {}
    for name, p in (("stewart-sim", sim), ("stewart-calibd", daemon), ("lcm-logger", logger)):
        rc = stop(p)
        if rc != 0:
            fail(f"{label}: {name} exit code {rc} on SIGINT")
    if not report.get("accepted"):
        fail(f"{label}: parameters not accepted: {report.get('reason')}")
    return report, session, seconds, sent


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    ap.add_argument("--keep", action="store_true")
    a = ap.parse_args()
    build, src, bin_, venv_bin = test_paths(a, "the hosts' namespaces are made inside its private namespace")
    tmp = tempfile.mkdtemp(prefix="stewart-multihost-")
    cfgdir = os.path.join(src, "config")
    t_all = time.monotonic()

    sched = os.path.join(tmp, "schedule.yaml")
    sh(os.path.join(bin_, "stewart"), "schedule", "generate", "--poses", "8", "--validation", "4", "--position-range",
       "40", "40", "25", "--orientation-range-deg", "8", "8", "8", "--out", sched)
    rig = open(os.path.join(cfgdir, "rig.yaml")).read()
    rig = re.sub(r"^(platform|stereo_calibration|target_layout): (\S+)",
                 lambda m: f"{m.group(1)}: {os.path.join(cfgdir, m.group(2))}", rig, flags=re.M)
    rig = re.sub(r"^(  schedule: )(\S+)", lambda m: m.group(1) + sched, rig, flags=re.M)
    cfg = os.path.join(tmp, "rig.yaml")
    open(cfg, "w").write(rig)
    truth = os.path.join(tmp, "truth.yaml")
    sh(os.path.join(bin_, "stewart-sim"), "--config", cfg, "--write-truth", truth, "--seed", "5")

    # One host: the private namespace's loopback, ttl=0 (as every other test).
    one, s_one, t_one, _ = run("one-host", tmp, bin_, cfg, truth, URL_ONE, False, venv_bin)
    print(f"one host: {t_one:.0f} s, held-out {one['before_mean_mm']:.4f} -> {one['after_mean_mm']:.4f} mm, "
          f"{one['frames']} pairs, {one['frames_dropped']} dropped", flush=True)

    make_network()
    multi, s_multi, t_multi, sent = run("three-hosts", tmp, bin_, cfg, truth, URL_LINK, True, venv_bin)
    print(f"three hosts (ttl=1, veth + bridge): {t_multi:.0f} s, held-out {multi['before_mean_mm']:.4f} -> "
          f"{multi['after_mean_mm']:.4f} mm, {multi['frames']} pairs, {multi['frames_dropped']} dropped; sent per host: "
          + ", ".join(f"{h} {b / 1e6:.2f} MB/s" for h, b in sent.items()), flush=True)
    if sent["rig"] < 10e6:
        fail(f"the rig host sent {sent['rig'] / 1e6:.2f} MB/s on its link: the images did not cross it")

    # Same parameters within the run-to-run spread.
    names = one["parameter_order"]
    worst, worst_name = 0.0, ""
    for n in names:
        d = abs(one["identified_params"][n] - multi["identified_params"][n])
        s = math.hypot(one["std_dev_mm"][n], multi["std_dev_mm"][n])
        if s > 0 and d / s > worst:
            worst, worst_name = d / s, n
    print(f"parameters: largest |difference| / sigma = {worst:.2f} ({worst_name}) over {len(names)} parameters",
          flush=True)
    if worst > 5:
        fail(f"the three-host run's {worst_name} differs from the one-host run's by {worst:.1f} sigma")
    ev_path = os.path.join(tmp, "evaluate.json")
    sh(os.path.join(bin_, "stewart"), "evaluate", "--truth", truth, "--geometry", os.path.join(s_one, "geometry.yaml"),
       "--geometry", os.path.join(s_multi, "geometry.yaml"), "--out", ev_path)
    acc = [r["stats"]["mean_mm"] for r in json.load(open(ev_path))["results"]]
    print(f"true accuracy over the workspace: one host {acc[0] * 1000:.1f} um, three hosts {acc[1] * 1000:.1f} um "
          f"(mean)", flush=True)
    lo, hi = min(acc), max(acc)
    if hi > 1.5 * lo + 0.002:
        fail(f"true accuracy differs beyond the run-to-run spread: {acc}")
    print(f"multi-host test passed in {time.monotonic() - t_all:.0f} s ({tmp})", flush=True)
    if not a.keep:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
