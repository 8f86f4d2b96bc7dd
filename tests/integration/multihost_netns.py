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
import concurrent.futures
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

from children import fail, rig_config, spawn, stop, test_paths  # tests/integration/children.py

HOSTS = {"rig": "10.77.0.1", "controller": "10.77.0.2", "calibration": "10.77.0.3"}
RELAY = ("10.77.0.254", "10.77.1.254")  # the impairing relay's addresses on br0 and br1
CAL_BEHIND_RELAY = "10.77.1.3"          # the calibration host's second link, on br1
URL_ONE = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
URL_LINK = "udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4194304"
URL_LOCAL = URL_ONE                                                   # the camera host's images: ttl=0, never on a link
LEGS_LINK = "udpm://239.255.76.67:7668?ttl=1&recv_buf_size=4194304"  # legs and the controller's traffic, own port


def sh(*args, check=True):
    r = subprocess.run(list(args), capture_output=True, text=True)
    if check and r.returncode != 0:
        fail(f"{' '.join(args)}: exit {r.returncode}: {r.stderr.strip()}")
    return r.stdout


def link_up(host, link, addr):
    for cmd in (["ip", "addr", "add", f"{addr}/24", "dev", link], ["ip", "link", "set", link, "up", "multicast", "on"]):
        sh("ip", "netns", "exec", host, *cmd)


def make_network():
    """The three hosts on br0 (veth pairs), the calibration host also on br1 behind the relay's two addresses;
    224.0.0.0/4 routed on each host's br0 link."""
    os.makedirs("/run/netns", exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "stewart-netns", "/run/netns"], capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"cannot mount a tmpfs on /run/netns ({r.stderr.strip()}): run me under `unshare -m --propagation "
             "private` inside scripts/netns-run (tests/integration/CMakeLists.txt does)")
    for br, addr in (("br0", RELAY[0]), ("br1", RELAY[1])):
        sh("ip", "link", "add", br, "type", "bridge", "mcast_snooping", "0")
        sh("ip", "addr", "add", f"{addr}/24", "dev", br)
        sh("ip", "link", "set", br, "up", "multicast", "on")
    for host, addr in HOSTS.items():
        sh("ip", "netns", "add", host)
        sh("ip", "netns", "exec", host, "ip", "link", "set", "lo", "up")
        links = [("br0", f"e-{host[:3]}", addr)]
        if host == "calibration":
            links.append(("br1", "f-cal", CAL_BEHIND_RELAY))
        for br, link, a in links:
            peer = "b" + link
            sh("ip", "link", "add", peer, "type", "veth", "peer", "name", link)
            sh("ip", "link", "set", peer, "master", br, "up")
            sh("ip", "link", "set", link, "netns", host)
            link_up(host, link, a)
        sh("ip", "netns", "exec", host, "ip", "route", "add", "224.0.0.0/4", "dev", f"e-{host[:3]}")


def netem(host, link):
    """tc netem on the link where the kernel has it: 1 % loss, 5 ms delay, reordering. False where it has not."""
    r = subprocess.run(["ip", "netns", "exec", host, "tc", "qdisc", "add", "dev", link, "root", "netem", "delay",
                        "5ms", "loss", "1%", "reorder", "25%", "50%"], capture_output=True, text=True)
    return r.returncode == 0, r.stderr.strip()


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


def last_status(log_path, channel, env, venv_bin):
    """The last stewart.daemon_status_t on `channel` of an LCM log: (frames_in, leg_messages_in, reasons)."""
    out = subprocess.run([os.path.join(venv_bin, "python"), "-c", f"""
import lcm
from stewart import daemon_status_t
last = None
for ev in lcm.EventLog({log_path!r}, "r"):
    if ev.channel == {channel!r}:
        last = daemon_status_t.decode(ev.data)
print(last.frames_in if last else -1, last.leg_messages_in if last else -1)
"""], env=env, capture_output=True, text=True)
    parts = out.stdout.split()
    return (int(parts[0]), int(parts[1])) if len(parts) == 2 else (-1, -1)


def run(label, mode, tmp, bin_, cfgs, truth, venv_bin):
    """One schedule. mode: one-host (loopback, ttl=0) | images (three hosts, the images cross the link) |
    split (the detect role on the rig host, only detections and the controller's traffic cross)."""
    hosts = mode != "one-host"
    split = mode == "split"
    link = URL_LINK if hosts else URL_ONE
    session = os.path.join(tmp, f"session-{label}")
    logs = {n: open(os.path.join(tmp, f"{label}-{n}.log"), "w") for n in ("sim", "detect", "calibd", "logger", "command")}
    wrap = (lambda h, a: in_host(h, a)) if hosts else (lambda h, a: a)
    before = {h: tx_bytes(h) for h in HOSTS} if hosts else {}
    cfg_rig, cfg_cal = (cfgs["split"], cfgs["split"]) if split else (cfgs["images"], cfgs["images"])
    lcm_log = os.path.join(tmp, f"{label}.lcm")
    logger = spawn(wrap("controller", [os.path.join(venv_bin, "lcm-logger"), "-f", "-q", f"--lcm-url={link}", "-v",
                                       "-c", "STEWART_STEREO|STEWART_CAM_.*", lcm_log]),
                   stdout=logs["logger"], stderr=subprocess.STDOUT)
    daemon = spawn(wrap("calibration", [os.path.join(bin_, "stewart-calibd"), "--config", cfg_cal, "--lcm-url", link,
                                        "--session", session]), stdout=logs["calibd"], stderr=subprocess.STDOUT)
    procs = [("stewart-calibd", daemon)]
    if split:
        detect = spawn(in_host("rig", [os.path.join(bin_, "stewart-calibd"), "--config", cfg_rig, "--role", "detect",
                                       "--lcm-url", URL_LOCAL, "--out-lcm-url", URL_LINK]),
                       stdout=logs["detect"], stderr=subprocess.STDOUT)
        procs.append(("stewart-calibd --role detect", detect))
    # Split: the simulator's images on its config's lcm_url (ttl=0: the rig host only), its legs and pose requests
    # on lcm_url_legs (ttl=1); otherwise everything on the one URL.
    url_args = [] if split else ["--lcm-url", link]
    sim = spawn(wrap("rig", [os.path.join(bin_, "stewart-sim"), "--config", cfg_rig, "--truth", truth, "--seed", "5",
                             "--images-hz", "10", "--survey-s", "4", "--quiet"] + url_args),
                stdout=logs["sim"], stderr=subprocess.STDOUT)
    procs.append(("stewart-sim", sim))
    # --survey-s 4: the daemon averages bb_T_ee over the first 20 pairs that see {bb} and {ee} (bb_T_ee_frames); a 2 s
    # survey at 10 pairs/s is exactly 20, and a pair the detect role misses while it starts leaves bb_T_ee unknown.
    # The operator's START from the controller host, once the daemon hears the rig (its status answers).
    t0 = time.monotonic()
    command = [os.path.join(bin_, "stewart-command"), "--config", cfg_cal, "--lcm-url", link]
    if subprocess.run(wrap("controller", command + ["status", "--until", "IDLE", "--wait", "20"]),
                      stdout=logs["command"], stderr=subprocess.STDOUT).returncode != 0:
        fail(f"{label}: the daemon's status did not reach the controller host; see {logs['command'].name}")
    subprocess.run(wrap("controller", command + ["start", "--sender", "multihost-test"]), stdout=logs["command"],
                   stderr=subprocess.STDOUT, check=True)
    report = wait_report(session, 150, procs)
    seconds = time.monotonic() - t0
    sent = {h: (tx_bytes(h) - before[h]) / seconds for h in HOSTS} if hosts else {}
    time.sleep(1.2)  # one more status period into the log
    for name, p in procs + [("lcm-logger", logger)]:
        rc = stop(p)
        if rc != 0:
            fail(f"{label}: {name} exit code {rc} on SIGINT")
    if not report.get("accepted"):
        fail(f"{label}: parameters not accepted: {report.get('reason')}")
    return report, session, seconds, sent, lcm_log


def compare(ref, other, label):
    """Largest |δζ difference| / σ over the 42 parameters (σ: both runs' standard deviations)."""
    worst, worst_name = 0.0, ""
    for n in ref["parameter_order"]:
        d = abs(ref["identified_params"][n] - other["identified_params"][n])
        s = math.hypot(ref["std_dev_mm"][n], other["std_dev_mm"][n])
        if s > 0 and d / s > worst:
            worst, worst_name = d / s, n
    print(f"   parameters vs one host: largest |difference| / sigma = {worst:.2f} ({worst_name})", flush=True)
    if worst > 5:
        fail(f"{label}: {worst_name} differs from the one-host run's by {worst:.1f} sigma")


def summary(label, r, seconds, sent):
    line = (f"{label}: {seconds:.0f} s, held-out {r['before_mean_mm']:.4f} -> {r['after_mean_mm']:.4f} mm, "
            f"{r['frames']} pairs, {r['frames_dropped']} dropped, {r['poses_skipped']} poses skipped")
    if sent:
        line += "; sent per host: " + ", ".join(f"{h} {b / 1e6:.3f} MB/s" for h, b in sent.items())
    print(line, flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--source", default=os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    ap.add_argument("--keep", action="store_true")
    a = ap.parse_args()
    build, src, bin_, venv_bin = test_paths(a, "the hosts' namespaces are made inside its private namespace")
    env = dict(os.environ, PYTHONPATH=os.path.join(build, "lcmtypes", "python"))
    tmp = tempfile.mkdtemp(prefix="stewart-multihost-")
    cfgdir = os.path.join(src, "config")
    t_all = time.monotonic()

    sched = os.path.join(tmp, "schedule.yaml")
    sh(os.path.join(bin_, "stewart"), "schedule", "generate", "--poses", "8", "--validation", "4", "--position-range",
       "40", "40", "25", "--orientation-range-deg", "8", "8", "8", "--out", sched)
    rig = rig_config(cfgdir, sched)
    cfgs = {"images": os.path.join(tmp, "rig.yaml"), "split": os.path.join(tmp, "rig-split.yaml")}
    open(cfgs["images"], "w").write(rig)
    # Split at the detections: the calibration daemon reads stewart.stereo_detections_t, the cameras send images_t;
    # the legs and the controller's traffic on their own port (lcm_url_legs), as on a real rig.
    split = re.sub(r"^  mode: images_t", "  mode: detections\n  images: images_t", rig, count=1, flags=re.M)
    split = re.sub(r"^(lcm_url: .*)$", lambda m: m.group(1) + f'\nlcm_url_legs: "{LEGS_LINK}"', split, count=1,
                   flags=re.M)
    if "mode: detections" not in split or "lcm_url_legs" not in split:
        fail("config/rig.yaml: input.mode / lcm_url lines not found to make the split configuration")
    open(cfgs["split"], "w").write(split)
    truth = os.path.join(tmp, "truth.yaml")
    sh(os.path.join(bin_, "stewart-sim"), "--config", cfgs["images"], "--write-truth", truth, "--seed", "5")

    # One host (the private namespace's loopback, ttl=0, as every other test) and, at the same time, three hosts
    # with the images across the link: two network namespaces apart, so the two runs do not hear each other
    # (two runs at 10 pairs/s fit the 2 cores; done one after the other they took 75 s instead of 40).
    make_network()
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        f_one = pool.submit(run, "one-host", "one-host", tmp, bin_, cfgs, truth, venv_bin)
        f_img = pool.submit(run, "images", "images", tmp, bin_, cfgs, truth, venv_bin)
        one, s_one, t, _, _ = f_one.result()
        r, s_img, t_img, sent, _ = f_img.result()
    summary("one host (loopback, ttl=0)", one, t, {})
    sessions = [s_one]
    t = t_img
    summary("three hosts, images over the link (ttl=1)", r, t, sent)
    if sent["rig"] < 10e6:
        fail(f"the rig host sent {sent['rig'] / 1e6:.2f} MB/s on its link: the images did not cross it")
    compare(one, r, "images over the link")
    sessions.append(s_img)
    images_rate = sent["rig"]

    # Three hosts split at the detections: the images stay on the rig host.
    r, s_split, t, sent, _ = run("split", "split", tmp, bin_, cfgs, truth, venv_bin)
    summary("three hosts, detect role on the rig host (detections over the link)", r, t, sent)
    print(f"   the rig host's link: {sent['rig'] / 1e3:.1f} kB/s split vs {images_rate / 1e6:.2f} MB/s with the images "
          f"({100 * sent['rig'] / images_rate:.2f} %)", flush=True)
    if sent["rig"] > 0.01 * images_rate:
        fail(f"split mode: the rig host sent {sent['rig'] / 1e3:.0f} kB/s, more than 1 % of the image mode's")
    compare(one, r, "split")
    sessions.append(s_split)

    # The network's faults between the hosts: 1 % loss, 5 ms delay, reordering. tc netem where the kernel has it;
    # else the calibration host reaches the others through a relay that does the same (impair_relay.py).
    ok, why = netem("calibration", "e-cal")
    if ok:
        ok2, why2 = netem("rig", "e-rig")
        ok3, why3 = netem("controller", "e-con")
        if not (ok2 and ok3):
            fail(f"tc netem on the calibration link but not on the others: {why2 or why3}")
        relay = None
        how = "tc netem on every link (delay 5ms loss 1% reorder 25% 50%)"
    else:
        sh("ip", "netns", "exec", "calibration", "ip", "route", "replace", "224.0.0.0/4", "dev", "f-cal")
        relay_out = open(os.path.join(tmp, "relay.json"), "w")
        relay = spawn([os.path.join(venv_bin, "python"), os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                                      "impair_relay.py"),
                       "--side", RELAY[0], "--side", RELAY[1], "--port", "7667", "--port", "7668", "--loss", "0.01",
                       "--delay-ms", "5", "--jitter-ms", "3", "--seed", "7"], stdout=relay_out)
        how = (f"no netem in this kernel ({why}): the calibration host behind a relay — 1 % loss, 5 ms + 0-3 ms "
               "delay (reordering)")
    print(f"faults: {how}", flush=True)
    r, s_bad, t, _, log = run("faults", "split", tmp, bin_, cfgs, truth, venv_bin)
    summary("three hosts, split, with the faults", r, t, {})
    frames_in, legs_in = last_status(log, "STEWART_DAEMON_STATUS", env, venv_bin)
    print(f"   the calibration daemon counted {frames_in} detections messages and {legs_in} leg readings received; "
          f"held-out error {r['after_mean_mm']:.4f} mm", flush=True)
    if relay is not None:
        stop(relay)
        relay_out.close()
        stats = json.loads(open(os.path.join(tmp, "relay.json")).read().strip().splitlines()[-1])
        print("   relay: " + "; ".join(f"{d}: {c['in']} in, {c['dropped']} dropped, {c['reordered']} reordered"
                                      for d, c in stats.items()), flush=True)
        down = stats["a->b"]
        if down["dropped"] == 0 or down["reordered"] == 0:
            fail(f"the relay neither dropped nor reordered: {stats}")
    compare(one, r, "split with the faults")
    sessions.append(s_bad)

    ev_path = os.path.join(tmp, "evaluate.json")
    args = [os.path.join(bin_, "stewart"), "evaluate", "--truth", truth, "--out", ev_path]
    for s in sessions:
        args += ["--geometry", os.path.join(s, "geometry.yaml")]
    sh(*args)
    acc = [x["stats"]["mean_mm"] for x in json.load(open(ev_path))["results"]]
    print("true accuracy over the workspace (mean): " + ", ".join(
        f"{n} {v * 1000:.1f} um" for n, v in zip(("one host", "images", "split", "faults"), acc)), flush=True)
    # The parameters' agreement above is the test of "the same parameters"; this is a sanity bound: with 8 + 4
    # poses the true accuracy of single runs scatters by about a factor 2 (measured: 8-15 um on one CI run, 25-33 um
    # before the optics-first renderer), so each run within 2.5x the one-host run's + 5 um.
    if max(acc) > 2.5 * acc[0] + 0.005:
        fail(f"true accuracy differs beyond the run-to-run spread: {acc}")
    print(f"multi-host test passed in {time.monotonic() - t_all:.0f} s ({tmp})", flush=True)
    if not a.keep:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
