"""The processes an integration test starts: every one is stopped when the test ends, passes or fails, so that
nothing outlives it (a logger left running fills the disk at about 60 MB/s of images)."""
import atexit
import os
import re
import signal
import subprocess
import sys

_children = []


def spawn(*args, **kwargs):
    """subprocess.Popen, remembered for stop_all()."""
    p = subprocess.Popen(*args, **kwargs)
    _children.append(p)
    return p


def stop(p, sig=signal.SIGINT, timeout=10):
    """Signals p, waits up to `timeout` s, then kills it; returns its exit code."""
    if p.poll() is None:
        p.send_signal(sig)
        try:
            p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
    return p.returncode


def stop_all():
    for p in reversed(_children):
        stop(p, timeout=3)


atexit.register(stop_all)


def test_paths(a, why):
    """(build, source, build/bin, .venv/bin) of a test's --build/--source; fails outside scripts/netns-run."""
    import os
    if os.environ.get("STEWART_IN_NETNS") != "1":
        fail(f"run me inside scripts/netns-run ({why})")
    build, src = os.path.abspath(a.build), os.path.abspath(a.source)
    return build, src, os.path.join(build, "bin"), os.path.join(src, ".venv", "bin")


def fail(msg):
    print("FAIL:", msg, file=sys.stderr, flush=True)
    stop_all()
    sys.exit(1)


def rig_config(cfgdir, schedule):
    """The text of cfgdir/rig.yaml with its platform, stereo calibration and target layout as absolute paths
    and `schedule` as the calibration schedule: a configuration that works from any directory."""
    rig = open(os.path.join(cfgdir, "rig.yaml")).read()
    rig = re.sub(r"^(platform|stereo_calibration|target_layout): (\S+)",
                 lambda m: f"{m.group(1)}: {os.path.join(cfgdir, m.group(2))}", rig, flags=re.M)
    return re.sub(r"^(  schedule: )(\S+)", lambda m: m.group(1) + schedule, rig, flags=re.M)
