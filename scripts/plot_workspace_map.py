#!/usr/bin/env python3
"""Workspace map of the true accuracy after compensation, from
`stewart evaluate --truth TRUE.yaml --geometry G.yaml [--geometry …] --out MAP.json`:

  workspace_map.png   per geometry: (a) dP over the x/y plane (colour; poses of all heights and orientations),
                      (b) dP against z, with the per-z mean

usage: plot_workspace_map.py MAP.json OUT.png [--title TEXT]
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("map_json")
    ap.add_argument("out_png")
    ap.add_argument("--title", default="true accuracy after compensation (command X -> IK of G -> FK of the truth)")
    a = ap.parse_args()
    try:
        with open(a.map_json) as f:
            rep = json.load(f)
        results = rep["results"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit("plot_workspace_map.py: %s is not a `stewart evaluate --truth` report: %s" % (a.map_json, e))
    if not results:
        sys.exit("plot_workspace_map.py: %s has no results (no --geometry given?)" % a.map_json)
    fig, axes = plt.subplots(len(results), 2, figsize=(11, 4.2 * len(results)), squeeze=False)
    vmax = max(max((p["dP_mm"] for p in r["poses"]), default=0) for r in results) * 1e3
    for row, r in zip(axes, results):
        t = np.array([p["t_mm"] for p in r["poses"]])
        dp = np.array([p["dP_mm"] for p in r["poses"]]) * 1e3
        s = r["stats"]
        name = os.path.basename(r["geometry"])
        # Grid poses share x/y nodes (all heights and orientations): colour = mean dP per node, size = max.
        xy = np.round(t[:, :2], 3)
        nodes = np.unique(xy, axis=0)
        mean_xy = np.array([dp[(xy == n).all(axis=1)].mean() for n in nodes])
        max_xy = np.array([dp[(xy == n).all(axis=1)].max() for n in nodes])
        sc = row[0].scatter(nodes[:, 0], nodes[:, 1], c=mean_xy, s=40 + 400 * max_xy / max(vmax, 1e-12),
                            cmap="viridis", vmin=0, vmax=vmax)
        row[0].set_xlabel("x (mm)"), row[0].set_ylabel("y (mm)")
        row[0].set_title("(a) %s: mean dP per x/y node (size: max)\nmean %.1f, max %.1f um" % (name, s["mean_mm"] * 1e3, s["max_mm"] * 1e3))
        row[0].set_aspect("equal", adjustable="datalim")
        fig.colorbar(sc, ax=row[0], label="dP (um)")
        row[1].scatter(t[:, 2], dp, s=8, alpha=0.5)
        zs = np.unique(np.round(t[:, 2], 3))
        row[1].plot(zs, [dp[np.isclose(t[:, 2], z, atol=1e-3)].mean() for z in zs], "k.-", label="mean per z")
        row[1].set_xlabel("z (mm)"), row[1].set_ylabel("dP (um)")
        row[1].set_title("(b) dP against z, %d poses\nRMS %.1f um, mean dPhi %.4f deg"
                         % (s["n"], s["rms_mm"] * 1e3, s["mean_deg"]))
        row[1].legend()
    fig.suptitle(a.title, fontsize=10)
    fig.tight_layout()
    fig.savefig(a.out_png, dpi=110)
    print("wrote %s" % a.out_png)


if __name__ == "__main__":
    main()
