#!/usr/bin/env python3
"""Figures of a `stewart simulate-identification --report FILE.json` run, after the paper:

  fig2_pose_set.png        the measurement pose set (Fig. 2: position space, orientation space)
  fig3_identification.png  identified vs set parameter errors and the iteration history (Fig. 3)
  fig5_validation.png      position / orientation error of held-out poses before and after (Fig. 5)

usage: plot_simulation.py REPORT.json OUTDIR [--title TEXT]
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def fig2(rep, out):
    poses = rep["measurement_poses"]
    t = np.array([p["t_mm"] for p in poses])
    a = np.array([p["angles_deg"] for p in poses])
    fig = plt.figure(figsize=(10, 4.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.scatter(t[:, 0], t[:, 1], t[:, 2], c="tab:blue", s=25)
    ax.set_xlabel("x (mm)"), ax.set_ylabel("y (mm)"), ax.set_zlabel("z (mm)")
    ax.set_title("(a) position space: %d distinct nodes" % len({tuple(np.round(r, 6)) for r in t}))
    ax = fig.add_subplot(1, 2, 2, projection="3d")
    ax.scatter(a[:, 0], a[:, 1], a[:, 2], c="tab:orange", s=25)
    ax.set_xlabel("alpha (deg)"), ax.set_ylabel("beta (deg)"), ax.set_zlabel("gamma (deg)")
    ax.set_title("(b) orientation space: %d distinct nodes" % len({tuple(np.round(r, 6)) for r in a}))
    fig.suptitle("Measurement pose set, %d poses (paper Fig. 2)" % len(poses))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig2_pose_set.png"), dpi=110)
    plt.close(fig)


def fig3(rep, out):
    names = rep.get("parameter_order") or list(rep["true_params"].keys())
    true = np.array([rep["true_params"][n] for n in names])
    ident = np.array([rep["identified_params"][n] for n in names])
    k = np.arange(len(names))
    fig, axs = plt.subplots(1, 2, figsize=(13, 4.5))
    ax = axs[0]
    ax.bar(k - 0.2, true, 0.4, label="set (true) error", color="tab:gray")
    ax.bar(k + 0.2, ident, 0.4, label="identified", color="tab:blue")
    if "std_dev_mm" in rep:
        sd = np.array([rep["std_dev_mm"][n] for n in names])
        ax.errorbar(k + 0.2, ident, yerr=2 * sd, fmt="none", ecolor="k", lw=0.8, label="±2σ")
    ax.set_xticks(k[::7])
    ax.set_xticklabels([names[i].split(".")[0] for i in k[::7]])
    ax.set_ylabel("parameter error (mm)")
    ax.set_title("(a) identified parameter errors, max |diff| = %.3g mm" % rep["max_abs_param_error_mm"])
    ax.legend(fontsize=8)
    ax = axs[1]
    h = rep["residual_history"]
    it = [r["iteration"] for r in h]
    ax.semilogy(it, [max(r["residual_norm"], 1e-17) for r in h], "o-", label="||δX_r||₂ (dimensionless)")
    ax.semilogy(it, [max(r["mean_position_mm"], 1e-17) for r in h], "s--", label="mean dP (mm)")
    ax.semilogy(it, [max(r["mean_orientation_deg"], 1e-17) for r in h], "^:", label="mean dΦ (deg)")
    ax.set_xlabel("iteration k")
    ax.set_title("(b) iterative process (%s)" % rep["termination"][:40])
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig3_identification.png"), dpi=110)
    plt.close(fig)


def fig5(rep, out):
    v = rep["validation_poses"]
    if not v:
        return
    k = np.arange(1, len(v) + 1)
    fig, axs = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for ax, key, unit in ((axs[0], "mm", "position error dP (mm)"), (axs[1], "deg", "orientation error dΦ (deg)")):
        ax.plot(k, [p["before_" + key] for p in v], "o-", color="tab:red", label="before calibration")
        ax.plot(k, [p["after_" + key] for p in v], "s-", color="tab:green", label="after calibration")
        ax.plot(k, [p["oracle_" + key] for p in v], ":", color="tab:gray", label="true geometry (noise floor)")
        ax.set_ylabel(unit)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axs[1].set_xlabel("held-out validation pose")
    val = rep["validation"]
    fig.suptitle("Validation (paper Fig. 5): mean dP %.3f → %.4f mm, mean dΦ %.3f → %.4f deg"
                 % (val["before_mean_mm"], val["after_mean_mm"], val["before_mean_deg"], val["after_mean_deg"]))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig5_validation.png"), dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("report")
    ap.add_argument("outdir")
    args = ap.parse_args()
    try:
        with open(args.report) as f:
            rep = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit("plot_simulation: cannot read %s: %s" % (args.report, e))
    os.makedirs(args.outdir, exist_ok=True)
    fig2(rep, args.outdir)
    fig3(rep, args.outdir)
    fig5(rep, args.outdir)


if __name__ == "__main__":
    main()
