#!/usr/bin/env python3
"""Takes docs/lcm-spy.png: lcm-spy (scripts/lcm-spy, with our jar) under Xvfb, listing the channels of
stewart-calibd-testrig fed by stewart-synth-rig (the tests' stand-in rig, tests/fixtures/dots_rig), with one
measured pose opened and decoded field by field.
Run inside the private network namespace (it uses udpm):

  scripts/netns-run .venv/bin/python docs/lcm_spy_screenshot.py --build build --out docs/lcm-spy.png

The row clicked (--row-y) is the position of STEWART_MEASURED_POSE in the channel table at 1280×800;
check the picture after a change of channels.
"""
import argparse
import ctypes
import os
import subprocess
import sys
import tempfile
import time

from PIL import Image, ImageGrab

URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"


def click(display, x, y, double=False):
    x11 = ctypes.cdll.LoadLibrary("libX11.so.6")
    xtst = ctypes.cdll.LoadLibrary("libXtst.so.6")
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    d = ctypes.c_void_p(x11.XOpenDisplay(display.encode()))
    xtst.XTestFakeMotionEvent.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_ulong]
    xtst.XTestFakeButtonEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
    x11.XFlush.argtypes = [ctypes.c_void_p]
    xtst.XTestFakeMotionEvent(d, -1, x, y, 0)
    x11.XFlush(d)
    time.sleep(0.2)
    for _ in range(2 if double else 1):
        xtst.XTestFakeButtonEvent(d, 1, 1, 0)
        xtst.XTestFakeButtonEvent(d, 1, 0, 0)
        x11.XFlush(d)
        time.sleep(0.05)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="docs/lcm-spy.png")
    ap.add_argument("--row-y", type=int, default=75, help="y of the STEWART_MEASURED_POSE row (0: no click)")
    ap.add_argument("--wait", type=float, default=10.0)
    a = ap.parse_args()
    if os.environ.get("STEWART_IN_NETNS") != "1":
        sys.exit("run inside scripts/netns-run")
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    build = os.path.abspath(a.build)
    display = ":77"
    tmp = tempfile.mkdtemp(prefix="stewart-spy-")
    rig = open(os.path.join(build, "tests", "fixtures", "dots_rig", "rig.yaml")).read()  # absolute paths
    rig = rig.replace("publish_detections: false", "publish_detections: true")
    cfg = os.path.join(tmp, "rig.yaml")
    open(cfg, "w").write(rig)
    procs = []
    try:
        procs.append(subprocess.Popen(["Xvfb", display, "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
                                      stderr=subprocess.DEVNULL))
        time.sleep(1.0)
        env = dict(os.environ, DISPLAY=display, STEWART_BUILD_DIR=build)
        procs.append(subprocess.Popen([os.path.join(build, "bin", "stewart-calibd-testrig"), "--config", cfg,
                                       "--lcm-url", URL],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        procs.append(subprocess.Popen([os.path.join(build, "bin", "stewart-synth-rig"), "--config", cfg, "--lcm-url",
                                       URL, "--duration", "120", "--images-hz", "5"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        procs.append(subprocess.Popen([os.path.join(src, "scripts", "lcm-spy")], env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        time.sleep(a.wait)
        # Without a window manager the detail window opens on top of the list: take the list
        # first, then open one channel and take its window, and put the two side by side.
        listing = ImageGrab.grab(xdisplay=display).crop((0, 0, 800, 600))
        img = listing
        if a.row_y:
            click(display, 300, a.row_y, double=True)
            time.sleep(3.0)
            detail = ImageGrab.grab(xdisplay=display).crop((0, 0, 650, 400))
            img = Image.new("RGB", (800 + 10 + 650, 600), (40, 40, 40))
            img.paste(listing, (0, 0))
            img.paste(detail, (810, 0))
        img = img.convert("P", palette=Image.ADAPTIVE, colors=64)  # small PNG
        img.save(a.out, optimize=True)
        print(f"{a.out}: {img.size[0]}x{img.size[1]}, {os.path.getsize(a.out)} bytes")
    finally:
        for p in reversed(procs):
            p.terminate()
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()


if __name__ == "__main__":
    main()
