#!/usr/bin/env python3
"""tsfsl-view's window driven with real X events (xdotool, through the X server's XTEST) under
xvfb-run: it opens, renders, and answers the mouse and the keys. A drag turns the camera, the
scroll wheel zooms in, right-drag pans, m switches the mode, b and w the overlays, q closes it;
the window report (--window-report) shows each. The .tsfsl is converted from a generated
OpenFOAM case (the ctest fixture's). Usage: check_view_window.py TSFSL_VIEW TSFSL_CONVERT CASE
"""
import json
import os
import subprocess
import sys
import tempfile
import time

view, convert, case = sys.argv[1], sys.argv[2], sys.argv[3]
tmp = tempfile.mkdtemp(prefix="tsfsl-view-window-")
failures = []
mesh = os.path.join(tmp, "case.tsfsl")
subprocess.run([convert, case, "-o", mesh, "--max-brick-cells", "300", "-q"], check=True,
               timeout=300)


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def xdo(*args):
    subprocess.run(["xdotool", *map(str, args)], check=True, timeout=60)


def run_window(report, actions):
    """Opens the window, waits for it, runs `actions(window id)`, then waits for the exit."""
    p = subprocess.Popen([view, mesh, "--width", "160", "--height", "120", "--window-report",
                          report, "--mode", "thickness"], stderr=subprocess.PIPE, text=True)
    try:
        wid = subprocess.run(["xdotool", "search", "--sync", "--onlyvisible", "--name",
                              "tsfsl-view"], check=True, capture_output=True, text=True,
                             timeout=120).stdout.split()[0]
        time.sleep(1.0)  # the first frames
        actions(wid)
        _, err = p.communicate(timeout=300)
    finally:
        if p.poll() is None:
            p.kill()
    print(err.strip())
    return p.returncode, json.load(open(report)) if os.path.exists(report) else None


def still(wid):
    xdo("mousemove", "--window", wid, 80, 60)
    time.sleep(0.5)
    xdo("key", "q")


def interact(wid):
    xdo("mousemove", "--window", wid, 60, 60)
    xdo("mousedown", 1)
    for _ in range(6):  # a drag of 60 pixels to the right and 12 down: an orbit
        xdo("mousemove_relative", "--", 10, 2)
        time.sleep(0.05)
    xdo("mouseup", 1)
    for _ in range(3):  # wheel up: zoom in
        xdo("click", 4)
    xdo("mousedown", 3)  # a right-drag: a pan
    for _ in range(3):
        xdo("mousemove_relative", "--", 0, 5)
        time.sleep(0.05)
    xdo("mouseup", 3)
    for key in ("m", "b", "w"):  # cells mode, brick boxes, wireframe
        xdo("key", key)
        time.sleep(0.2)
    time.sleep(5.0)  # a high-quality frame (0.3 s after the last change, then its render)
    xdo("key", "q")


rc0, before = run_window(os.path.join(tmp, "before.json"), still)
check(rc0 == 0, f"the window opened, rendered and closed on q (exit {rc0})")
check(before is not None and before["rays"]["entered"] > 0 and before["rays"]["lost"] == 0,
      "its frame entered the mesh and lost no ray")
rc1, after = run_window(os.path.join(tmp, "after.json"), interact)
check(rc1 == 0, f"the driven window closed on q (exit {rc1})")
if before and after:
    b, a = before["camera"], after["camera"]
    turned = sum((x - y) ** 2 for x, y in zip(b["direction"], a["direction"])) ** 0.5
    check(turned > 0.1, f"the drag turned the view direction (by {turned:.3f})")
    check(a["parallel_scale"] < 0.9 * b["parallel_scale"],
          f"the wheel zoomed in (parallel scale {b['parallel_scale']:.4g} -> "
          f"{a['parallel_scale']:.4g})")
    moved = sum((x - y) ** 2 for x, y in zip(b["target"], a["target"])) ** 0.5
    check(moved > 0, f"the right-drag panned the target (by {moved:.3g})")
    check(before["options"]["mode"] == "thickness" and after["options"]["mode"] == "cells",
          f"m switched the mode ({before['options']['mode']} -> {after['options']['mode']})")
    check(after["overlays"]["bricks"] and after["overlays"]["wireframe"],
          "b and w turned the overlays on")
    check(after["frames"]["last_high_quality"], "a high-quality frame followed the motion")
    check(after["rays"]["lost"] == 0, "no ray was lost")
sys.exit(1 if failures else 0)
