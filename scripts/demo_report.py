#!/usr/bin/env python3
"""The report of a demo run on the simulated rig ([E1]): paper Tables 2, 3, 4, the oracle, figures.

  .venv/bin/python scripts/demo_report.py DIR

Reads what scripts/demo_rig.py left in DIR (session/report.json, session/samples.csv, truth.yaml,
repeatability.json, phases.json, rig.yaml) and the per-pose errors from `stewart evaluate`; writes
DIR/report.md, DIR/report.json and the figures fig2_pose_set.png, fig3a_parameters.png,
fig3b_convergence.png, fig5_validation_errors.png, workspace_map.png (the true accuracy after calibration over
the workspace, from the simulator's truth: true_accuracy.json); prints the tables.
"""
import json
import math
import os
import re
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fdist import f_isf  # noqa: E402

REPEATABILITY_FALSE_ALARM = 1e-3  # Table 2's test: chance that a repeatable rig fails it
PLAUSIBILITY_BOUND = 3.0  # [K2] item 4: no identified parameter beyond 3 sigma of the prior
# --realistic ([E2] item 3): why each magnitude (scripts/demo_rig.py REALISTIC) is a lab hexapod's.
REALISTIC_SOURCES = {
    "actuator_scale_ppm": "encoder / ball-screw lead scale error: 0.05-0.2 % for ground screws with rotary encoders "
                          "(lead accuracy classes C3-C5 over the stroke), 1000 ppm = 0.1 % drawn uniform per leg",
    "backlash_mm": "lost motion of a preloaded ball screw and joint play: a few um; 3 um per actuator",
    "base_target_sigma_mm": "target installation on the base plate (adhesive targets / drilled seats without a "
                            "survey of their coordinates): 10-50 um; 20 um per axis",
    "platform_target_sigma_mm": "the same on the platform: 20 um per axis",
    "bb_offset": "{bb} relative to the kinematic base frame, from a CMM survey of the target plate: ~10 um, ~0.001 deg",
    "aa_offset": "{aa} relative to the platform frame: ~10 um, ~0.001 deg",
    "model": "identified with calibration.model paper+scale ([K2]: 42 parameters + the 6 k_i)",
}
# The paper's experiment (§5, the real prototype; Tables 2 and 4 and the ASME figure).
PAPER = {"before_mean_mm": 2.539, "after_mean_mm": 0.261, "before_mean_deg": 0.228, "after_mean_deg": 0.022,
         "asme_um": 44.136, "repeatability_um": 64.252, "repeatability_arcsec": 51.888}


def pct_of(before, after):
    """Improvement in per cent of `before`."""
    return 100 * (before - after) / before if before else 0.0


def read_schedule(path):
    sets = {"calibration_poses": [], "validation_poses": []}
    cur = None
    for line in open(path):
        m = re.match(r"^(\w+):", line)
        if m:
            cur = m.group(1) if m.group(1) in sets else None
            continue
        m = re.match(r"^\s*-\s*\[(.*)\]", line)
        if cur and m:
            sets[cur].append([float(x) for x in m.group(1).split(",")])
    return np.array(sets["calibration_poses"]), np.array(sets["validation_poses"])


def read_truth(path):
    text = open(path).read()
    m = re.search(r"delta_zeta_mm:\s*\[([^\]]*)\]", text)
    if not m:
        raise SystemExit(f"{path}: no truth.delta_zeta_mm")
    return np.array([float(x) for x in m.group(1).split(",")])


def run_evaluate(stewart, source, geometries, out):
    """`stewart evaluate SOURCE --geometry G … --out OUT` (SOURCE: ["--data", CSV] or ["--truth", YAML]) -> its JSON."""
    r = subprocess.run([stewart, "evaluate"] + source + ["--out", out] +
                       sum((["--geometry", g] for g in geometries), []), capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"stewart evaluate {source[0]} failed: {r.stderr.strip()}")
    return json.load(open(out))


def evaluate(stewart, samples, geometries, out):
    """Per-sample errors of each geometry on the dataset (Table 4, Fig. 5)."""
    return run_evaluate(stewart, ["--data", samples], geometries, out)


def sample_error_ratio(stewart, samples, truth, out):
    """How the measured poses' own covariances compare with their true errors: every sample's position against
    FK_truth(q) of its legs (the pose the simulated rig really held), RMS of dP over sqrt(mean(sigma_x^2 +
    sigma_y^2 + sigma_z^2)) of the daemon's per-axis sigma columns (samples.csv). ~1: the covariances are right."""
    ev = run_evaluate(stewart, ["--data", samples, "--all"], [truth], out)
    rows = {}
    import csv
    for r in csv.DictReader(open(samples)):
        rows.setdefault(r["set"], []).append(r)
    ordered = rows.get("validation", []) + rows.get("calibration", [])  # stewart evaluate --all: validation first
    dp = np.array(ev["results"][0]["dP_mm"])
    var = np.array([sum(float(r[f"sigma_{c}_mm"]) ** 2 for c in "xyz") for r in ordered])
    if len(dp) != len(var) or not len(dp):
        return None
    return {"n": int(len(dp)), "rms_dP_mm": float(np.sqrt((dp ** 2).mean())),
            "rms_predicted_mm": float(np.sqrt(var.mean())), "ratio": float(np.sqrt((dp ** 2).mean() / var.mean()))}


def frame_covariance_args(d):
    """stewart evaluate's --frame-covariance / --layout for the run in d: bb_T_ee's covariance (the daemon's
    session/bb_T_ee.yaml, averaged from its first frames, or the survey file it was given) is an error of {B} that
    every measured pose shares, so the predicted floor draws it too. [] when the run has none."""
    rig = open(os.path.join(d, "rig.yaml")).read()
    layout = re.search(r"^target_layout:\s*(\S+)", rig, re.M)
    given = re.search(r"^    bb_T_ee:\s*(\S+)", rig, re.M)
    bb = given.group(1) if given else os.path.join(d, "session", "bb_T_ee.yaml")
    if not layout or not os.path.exists(bb):
        return []
    base = os.path.dirname(os.path.join(d, "rig.yaml"))
    return ["--frame-covariance", os.path.join(base, bb), "--layout", os.path.join(base, layout.group(1))]


def true_accuracy(stewart, truth, geometries, out, covariance=None, extra=()):
    """[E2] item 2, the accuracy a platform owner sees, judged by the simulator's truth (not by the measured poses of
    Table 4): over the dense workspace grid of `stewart evaluate --truth` (>= 400 poses in its default box, +-50 /
    +-50 / +-30 mm and +-10 deg about home, each checked against the workspace), command X, legs q = IK_G(X) of each
    geometry G, the pose FK_truth(q) the simulated rig really reaches; dP, dPhi as in Eq. 20."""
    return run_evaluate(stewart, ["--truth", truth] + (["--covariance", covariance] + list(extra) if covariance else []),
                        geometries, out)


def in_target_frames(result):
    """The true accuracy of one geometry with the frames the targets define instead of the truth's kinematic frames:
    a rigid error of {B} (tau_b, omega_b) and of {A} (tau_a, omega_a) — target installation errors and frame offsets
    move the frames the measurement defines, and no calibration from those targets can see it — fitted by least
    squares over the grid to first order (position: tau_b + omega_b x t + R tau_a; orientation: omega_b + R omega_a,
    the Euler-angle differences taken as a rotation vector), and removed. Returns the rest's statistics and the
    fitted frame error."""
    rows_p, rhs_p, rows_o, rhs_o = [], [], [], []
    for p in result["poses"]:
        t = np.array(p["t_mm"])
        a = np.radians(p["angles_deg"])
        ca, sa, cb, sb, cg, sg = np.cos(a[0]), np.sin(a[0]), np.cos(a[1]), np.sin(a[1]), np.cos(a[2]), np.sin(a[2])
        R = (np.array([[cg, -sg, 0], [sg, cg, 0], [0, 0, 1]]) @ np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]]) @
             np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]]))  # Rz(gamma) Ry(beta) Rx(alpha), as kinematics/pose
        tx = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
        rows_p.append(np.hstack([np.eye(3), -tx, R]))
        rows_o.append(np.hstack([np.eye(3), R]))
        d = np.array(p["reached_minus_commanded"])
        rhs_p.append(d[:3])
        rhs_o.append(d[3:])
    A, b = np.vstack(rows_p), np.concatenate(rhs_p)
    xp = np.linalg.lstsq(A, b, rcond=None)[0]
    ep = np.linalg.norm((b - A @ xp).reshape(-1, 3), axis=1)
    Ao, bo = np.vstack(rows_o), np.concatenate(rhs_o)
    xo = np.linalg.lstsq(Ao, bo, rcond=None)[0]
    eo = np.degrees(np.linalg.norm((bo - Ao @ xo).reshape(-1, 3), axis=1))
    return {"mean_mm": float(ep.mean()), "max_mm": float(ep.max()), "rms_mm": float(np.sqrt((ep ** 2).mean())),
            "mean_deg": float(eo.mean()), "max_deg": float(eo.max()),
            "frame_error": {"tau_b_mm": xp[:3].tolist(), "omega_b_deg": np.degrees(xp[3:6]).tolist(),
                            "tau_a_mm": xp[6:].tolist()}}


def workspace_map(src, ta, index, d):
    """The workspace map of one geometry's true accuracy (scripts/plot_workspace_map.py) as workspace_map.png."""
    one = dict(ta, results=[ta["results"][index]])
    path = os.path.join(d, "true_accuracy_after.json")
    json.dump(one, open(path, "w"))
    r = subprocess.run([sys.executable, os.path.join(src, "scripts", "plot_workspace_map.py"), path,
                        os.path.join(d, "workspace_map.png"), "--title",
                        "true accuracy after calibration (command X -> IK of the identified geometry -> FK of the "
                        "simulator's truth)"], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"plot_workspace_map.py failed: {r.stderr.strip()}")


def table3(names, identified, truth, sd, prior):
    """Table 3 as rows of the 42 parameters: identified δζ with its standard deviation, the truth, the error, and
    both in units of the prior's σ; the [K2] item 4 plausibility bound (|identified δζ| <= 3 σ_prior) checked."""
    err = identified - truth
    head = "| leg | parameter | identified (mm) | std. dev. (mm) | true (mm) | error (mm) |"
    if prior > 0:
        head += " \\|identified\\| / σ_prior | \\|error\\| / σ_prior |"
    rows = [head, "|---" * (8 if prior > 0 else 6) + "|"]
    for k, n in enumerate(names):
        cells = [str(k // 7 + 1), n, f"{identified[k]:+.4f}", f"{sd[k]:.4f}" if sd is not None else "-",
                 f"{truth[k]:+.4f}", f"{err[k]:+.4f}"]
        if prior > 0:
            r = abs(identified[k]) / prior
            cells += [f"{r:.2f}" + (" **> 3**" if r > PLAUSIBILITY_BOUND else ""), f"{abs(err[k]) / prior:.3f}"]
        rows.append("| " + " | ".join(cells) + " |")
    worst = int(np.argmax(np.abs(identified)))
    plaus = {"prior_sigma_mm": prior, "max_identified_over_prior": None, "max_error_over_prior": None, "holds": None}
    if prior > 0:
        ratio = abs(identified[worst]) / prior
        plaus.update(max_identified_over_prior=float(ratio), max_error_over_prior=float(np.abs(err).max() / prior),
                     holds=bool(ratio <= PLAUSIBILITY_BOUND))
        note = (f"Prior σ_prior = {prior:g} mm about nominal (calibration.prior_mm: the tolerance of stewart-sim's truth "
                f"draw). Plausibility bound ([K2] item 4, every |identified| <= {PLAUSIBILITY_BOUND:g} σ_prior): "
                f"**{'holds' if plaus['holds'] else 'VIOLATED'}** — largest |identified| {abs(identified[worst]):.4f} mm "
                f"= {ratio:.2f} σ_prior ({names[worst]}); largest |error| {np.abs(err).max():.4f} mm "
                f"= {np.abs(err).max() / prior:.3f} σ_prior.")
    else:
        note = (f"No prior (calibration.prior_mm 0): the plausibility bound of [K2] item 4 is not checked; largest "
                f"|identified| {abs(identified[worst]):.4f} mm ({names[worst]}).")
    return rows, note, plaus


def fig2(cal, val, out):
    fig = plt.figure(figsize=(10, 4.5))
    for k, (cols, labels, title) in enumerate([((0, 1, 2), ("x (mm)", "y (mm)", "z (mm)"), "position"),
                                              ((3, 4, 5), ("alpha (deg)", "beta (deg)", "gamma (deg)"), "orientation")]):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        nodes = len({tuple(np.round(r, 6)) for r in cal[:, list(cols)]})
        ax.scatter(*(cal[:, c] for c in cols), c="tab:blue", s=22, label=f"calibration ({len(cal)} poses, {nodes} nodes)")
        if len(val):
            ax.scatter(*(val[:, c] for c in cols), c="tab:red", marker="^", s=22, label=f"validation ({len(val)})")
        ax.set_xlabel(labels[0]), ax.set_ylabel(labels[1]), ax.set_zlabel(labels[2])
        ax.set_title(f"({'ab'[k]}) {title} of the requested poses")
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle("Measurement pose set of the run (paper Fig. 2)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig2_pose_set.png"), dpi=110)
    plt.close(fig)


def fig3a(names, identified, truth, sd, out):
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(13, 4.5))
    ax.bar(x - 0.2, truth, 0.4, label="true (simulated rig)", color="tab:gray")
    ax.bar(x + 0.2, identified, 0.4, yerr=2 * sd if sd is not None else None, capsize=2,
           label="identified (error bars: 2 sigma)", color="tab:blue")
    ax.set_xticks(x)
    ax.set_xticklabels(names, rotation=90, fontsize=7)
    ax.set_ylabel("parameter error (mm)")
    ax.set_title("Identified vs true parameter errors, Eq. 11 order (paper Fig. 3a / Table 3)")
    ax.legend()
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig3a_parameters.png"), dpi=110)
    plt.close(fig)


def fig3b(history, out):
    it = [h["iteration"] for h in history]
    fig, ax1 = plt.subplots(figsize=(7, 4))
    ax1.semilogy(it, [h["mean_position_mm"] for h in history], "o-", color="tab:blue", label="mean dP (mm)")
    ax1.semilogy(it, [h["mean_orientation_deg"] for h in history], "s--", color="tab:orange", label="mean dPhi (deg)")
    ax1.set_xlabel("iteration")
    ax1.set_ylabel("mean residual on the calibration poses")
    ax1.set_title("Identification convergence (paper Fig. 3b)")
    ax1.grid(alpha=0.3, which="both")
    ax1.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig3b_convergence.png"), dpi=110)
    plt.close(fig)


def fig5(before, after, oracle, out):
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.2))
    for ax, key, unit, title in ((axs[0], "dP_mm", "mm", "position error dP"),
                                 (axs[1], "dPhi_deg", "deg", "orientation error dPhi")):
        n = np.arange(1, len(before[key]) + 1)
        ax.plot(n, before[key], "o-", color="tab:red", label="before (nominal parameters)")
        ax.plot(n, after[key], "s-", color="tab:blue", label="after (identified)")
        ax.plot(n, oracle[key], "^:", color="tab:green", label="oracle (true geometry)")
        ax.set_yscale("log")
        ax.set_xlabel("validation pose")
        ax.set_ylabel(f"{title} ({unit})")
        ax.set_title(f"{title} per validation pose (paper Fig. 5)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig5_validation_errors.png"), dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    d = os.path.abspath(sys.argv[1])
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    stewart = os.path.join(src, "build", "bin", "stewart")
    rep = json.load(open(os.path.join(d, "session", "report.json")))
    phases = json.load(open(os.path.join(d, "phases.json")))
    rpt = json.load(open(os.path.join(d, "repeatability.json")))
    names = rep["parameter_order"]
    identified = np.array([rep["identified_params"][n] for n in names])
    sd = np.array([rep["std_dev_mm"][n] for n in names]) if "std_dev_mm" in rep else None
    truth = read_truth(os.path.join(d, "truth.yaml"))
    cal, val = read_schedule(phases["schedule_file"])
    platform = re.search(r"^platform: (\S+)", open(os.path.join(d, "rig.yaml")).read(), re.M).group(1)
    truth_geo = os.path.join(d, "truth.yaml")  # with its actuator scale as k_i (sim/truth.cpp)
    ev = evaluate(stewart, os.path.join(d, "session", "samples.csv"),
                  [platform, os.path.join(d, "session", "geometry.yaml"), truth_geo],
                  os.path.join(d, "validation_errors.json"))
    before, after, oracle = ev["results"]
    has_cov = "parameter_covariance" in rep
    ta = true_accuracy(stewart, truth_geo, [platform, os.path.join(d, "session", "geometry.yaml")],
                       os.path.join(d, "true_accuracy.json"),
                       os.path.join(d, "session", "report.json") if has_cov else None, frame_covariance_args(d))
    ta_before, ta_after = (r["stats"] for r in ta["results"])
    floor = ta.get("predicted_floor")
    ta_frames = in_target_frames(ta["results"][1])
    # Improvement against what the owner has before calibration (the nominal geometry in the kinematic frames; in
    # the target frames the fit would also take the rigid part of the nominal's own error).
    ta_frames["before_mean_mm"] = in_target_frames(ta["results"][0])["mean_mm"]
    ta_frames["improvement_position_pct"] = pct_of(ta_before["mean_mm"], ta_frames["mean_mm"])
    cov_check = sample_error_ratio(stewart, os.path.join(d, "session", "samples.csv"), truth_geo,
                                   os.path.join(d, "sample_errors.json"))
    realistic = phases.get("realistic")
    workspace_map(src, ta, 1, d)

    # Table 2: repeatability (mean of 10 pairs per visit; spread over the visits).
    means = np.array([v["mean"] for v in rpt["visits"]])
    frame_sd = np.array([v["frame_sd"] for v in rpt["visits"]]).mean(axis=0)
    rep_sd = means.std(axis=0, ddof=1)
    rep_range = means.max(axis=0) - means.min(axis=0)
    frames = rpt["visits"][0]["frames"]
    # The noise a visit's mean carries: the measurement's per-frame scatter (sensor noise of the rendered images
    # through detection, triangulation and the frames) over sqrt(frames). The simulated actuators return to the
    # same extensions on every visit (no backlash by default), so any spread beyond that would be the rig's or the
    # daemon's own non-repeatability.
    expected_sd = frame_sd / math.sqrt(frames)
    ratio = rep_sd / np.maximum(expected_sd, 1e-12)
    # The bound a repeatable rig stays under: ratio² is an F(visits - 1, Σ(frames - 1)) variable when the visits
    # differ by the frames' noise alone (one-way analysis of variance), so the bound is its upper quantile at a false
    # alarm of 1e-3 over the six axes (Bonferroni). With 5 visits of 10 frames: 2.66; with 15: 1.81. A fixed bound of 2
    # fails a repeatable rig in up to 4 % of quick runs (6 × P(F(4, 45) > 4)).
    within_dof = sum(v["frames"] - 1 for v in rpt["visits"])
    ratio_bound = math.sqrt(f_isf(REPEATABILITY_FALSE_ALARM / 6, len(means) - 1, within_dof))

    # The paper's repeatability figure (§5): the largest dP, dPhi (Eq. 20) of a visit from the visits' mean.
    centre = means.mean(axis=0)
    rep_max_um = float(1e3 * np.linalg.norm(means[:, :3] - centre[:3], axis=1).max())
    rep_max_arcsec = float(3600 * np.linalg.norm(means[:, 3:] - centre[3:], axis=1).max())

    # Table 4 and the oracle.
    t4 = {k: rep[k] for k in ("before_mean_mm", "before_max_mm", "after_mean_mm", "after_max_mm", "before_mean_deg",
                              "before_max_deg", "after_mean_deg", "after_max_deg", "improvement_position_pct",
                              "improvement_orientation_pct")}
    oracle_mean_mm, oracle_mean_deg = oracle["stats"]["mean_mm"], oracle["stats"]["mean_deg"]
    after_over_oracle = rep["after_mean_mm"] / oracle_mean_mm if oracle_mean_mm > 0 else float("inf")
    param_err = identified - truth
    t3, prior_note, plaus = table3(names, identified, truth, sd, rep.get("prior_sigma_mm") or 0.0)

    fig2(cal, val, d)
    fig3a(names, identified, truth, sd, d)
    fig3b(rep["residual_history"], d)
    fig5(before, after, oracle, d)

    keys = ("mean_mm", "max_mm", "rms_mm", "mean_deg", "max_deg", "rms_deg")
    report = dict(t4)
    report.update({
        "true_accuracy": {"before": {k: ta_before[k] for k in keys}, "after": {k: ta_after[k] for k in keys},
                          "n_poses": ta_after["n"], "failures": ta["results"][1]["failures"],
                          "improvement_position_pct": pct_of(ta_before["mean_mm"], ta_after["mean_mm"]),
                          "improvement_orientation_pct": pct_of(ta_before["mean_deg"], ta_after["mean_deg"]),
                          "after_over_table4_after": ta_after["mean_mm"] / rep["after_mean_mm"]
                          if rep["after_mean_mm"] > 0 else None,
                          "after_in_target_frames": ta_frames,
                          "predicted_floor_mm": floor["stats"]["mean_mm"] if floor else None,
                          "predicted_floor": floor,
                          "after_over_predicted_floor": ta_after["mean_mm"] / floor["stats"]["mean_mm"]
                          if floor and floor["stats"]["mean_mm"] > 0 else None},
        "sample_error_vs_covariance": cov_check,
        "realistic": realistic, "model": rep.get("model"), "model_check": rep.get("model_check"),
        "extension_params": rep.get("extension_params"),
        "identified_params": rep["identified_params"], "iterations": rep["iterations"],
        "condition_number": rep["condition_number"], "n_poses": rep["n_poses"], "n_validation": rep["n_validation"],
        "true_params": {n: float(v) for n, v in zip(names, truth)},
        "max_abs_param_error_mm": float(np.abs(param_err).max()),
        "prior_sigma_mm": plaus["prior_sigma_mm"], "max_identified_over_prior": plaus["max_identified_over_prior"],
        "max_error_over_prior": plaus["max_error_over_prior"], "plausibility_bound_sigma": PLAUSIBILITY_BOUND,
        "plausibility_bound_holds": plaus["holds"], "rms_param_error_mm": float(np.sqrt((param_err ** 2).mean())),
        "oracle_mean_mm": oracle_mean_mm, "oracle_mean_deg": oracle_mean_deg, "oracle_max_mm": oracle["stats"]["max_mm"],
        "oracle_max_deg": oracle["stats"]["max_deg"], "after_over_oracle_position": after_over_oracle,
        "after_over_oracle_orientation": rep["after_mean_deg"] / oracle_mean_deg if oracle_mean_deg > 0 else None,
        "repeatability_sd": rep_sd.tolist(), "repeatability_range": rep_range.tolist(),
        "repeatability_frame_sd": frame_sd.tolist(), "repeatability_expected_sd": expected_sd.tolist(),
        "repeatability_ratio": ratio.tolist(), "repeatability_visits": len(means),
        "repeatability_ratio_bound": ratio_bound, "repeatability_false_alarm": REPEATABILITY_FALSE_ALARM,
        "repeatability_max_dP_um": rep_max_um, "repeatability_max_dPhi_arcsec": rep_max_arcsec,
        "schedule_s": rep.get("schedule_s"), "identification_s": rep.get("identification_s"),
        "frames": rep.get("frames"), "frames_dropped": rep.get("frames_dropped"), "poses_skipped": rep.get("poses_skipped"),
        "daemon": phases.get("daemon"), "calibration_wall_s": phases.get("calibration_wall_s"),
        "repeatability_wall_s": phases.get("repeatability_wall_s"), "total_wall_s": phases.get("total_wall_s"),
        "quick": phases.get("quick"), "images_hz": phases.get("images_hz"), "seed": phases.get("seed"),
        "log_bytes": phases.get("log_bytes"), "log_images": phases.get("log_images"),
    })
    json.dump(report, open(os.path.join(d, "report.json"), "w"), indent=2)

    axes = ["x (mm)", "y (mm)", "z (mm)", "alpha (deg)", "beta (deg)", "gamma (deg)"]
    t2 = ["| visit | " + " | ".join(axes) + " |", "|---" * 7 + "|"]
    for v in rpt["visits"]:
        t2.append(f"| {v['visit']} | " + " | ".join(f"{x:.4f}" for x in v["mean"]) + " |")
    t2.append("| std. dev. | " + " | ".join(f"{x:.5f}" for x in rep_sd) + " |")
    t2.append("| range | " + " | ".join(f"{x:.5f}" for x in rep_range) + " |")
    t2.append("| expected std. dev. | " + " | ".join(f"{x:.5f}" for x in expected_sd) + " |")
    pct = pct_of
    tamd = "\n".join([
        "| | before (nominal geometry) | after (identified geometry) | improvement |", "|---|---|---|---|"] + [
        f"| {label} | {ta_before[k]:.{n}f} | {ta_after[k]:.{n}f} | {pct(ta_before[k], ta_after[k]):.2f} % |"
        for label, k, n in (("mean dP (mm)", "mean_mm", 4), ("max dP (mm)", "max_mm", 4), ("RMS dP (mm)", "rms_mm", 4),
                            ("mean dPhi (deg)", "mean_deg", 5), ("max dPhi (deg)", "max_deg", 5))])
    t4md = f"""| | before | after | improvement | oracle (true geometry) |
|---|---|---|---|---|
| max dP (mm) | {t4['before_max_mm']:.4f} | {t4['after_max_mm']:.4f} | {pct(t4['before_max_mm'], t4['after_max_mm']):.2f} % | {oracle['stats']['max_mm']:.4f} |
| mean dP (mm) | {t4['before_mean_mm']:.4f} | {t4['after_mean_mm']:.4f} | {t4['improvement_position_pct']:.2f} % | {oracle_mean_mm:.4f} |
| max dPhi (deg) | {t4['before_max_deg']:.4f} | {t4['after_max_deg']:.4f} | {pct(t4['before_max_deg'], t4['after_max_deg']):.2f} % | {oracle['stats']['max_deg']:.4f} |
| mean dPhi (deg) | {t4['before_mean_deg']:.4f} | {t4['after_mean_deg']:.4f} | {t4['improvement_orientation_pct']:.2f} % | {oracle_mean_deg:.4f} |"""
    dm = phases.get("daemon") or {}
    if floor:
        fs = floor["stats"]
        floor_md = (f"**Noise floor predicted from the measurement covariances**: {fs['mean_mm']:.4f} mm mean, "
                    f"{fs['max_mm']:.4f} mm max, {fs['mean_deg']:.5f} deg mean (model {floor['model']}). How: the "
                    "identification's parameter covariance — the measured poses' 6x6 covariances through its whitened "
                    "normal equations with the prior, (A^T A)^-1, the measurements' part inflated by the fit's "
                    f"chi2/dof when above 1 (x {rep.get('covariance_scale', 1.0):.2f} here: the Birge ratio, for the "
                    "error each pose carries that its frames' scatter does not show)"
                    + (", and bb_T_ee's own covariance (Eq. 15: an error of {B} that every measured pose shares, "
                       "carried to {B} by the layout's B_T_bb)" if floor.get("with_frame_covariance") else "")
                    + " — drawn "
                    f"{floor['draws']} times (seeded), each draw's "
                    "parameter error pushed through G = J_Sr^-1 J_Pr (Eq. 12) at every grid pose above; the mean over "
                    "the grid, averaged over the draws (`stewart evaluate --truth ... --covariance report.json`). "
                    f"One calibration's grid mean spreads over the draws from {floor['mean_mm_p10']:.4f} (10 %) to "
                    f"{floor['mean_mm_p90']:.4f} mm (90 %). True after / predicted floor: "
                    f"**{ta_after['mean_mm'] / fs['mean_mm']:.2f}**.")
    else:
        floor_md = "No noise floor: the identification's report has no parameter covariance (no measurement sigmas)."
    if cov_check:
        cov_md = (f"The covariances against the truth: over the {cov_check['n']} captured poses, RMS position error of "
                  f"the measured pose against the pose the simulated rig held (FK of the truth at the legs) "
                  f"{1e3 * cov_check['rms_dP_mm']:.2f} um, predicted by the poses' own covariances "
                  f"{1e3 * cov_check['rms_predicted_mm']:.2f} um: ratio **{cov_check['ratio']:.2f}** (1: the "
                  "covariances are right; the floor above scales with it)."
                  + (" With --realistic the truth is in its kinematic frames, so the frame error of the targets "
                     "(above) dominates this ratio." if realistic else ""))
    else:
        cov_md = ""
    mc = rep.get("model_check") or {}
    mc_line = (f"Model check of the daemon ([K2]): chi2/dof {mc.get('chi2_per_dof', float('nan')):.2f}, p "
               f"{mc.get('p_value', float('nan')):.3g}: {mc.get('note', '')}"
               + (f"; largest systematic: {mc['largest_systematic']}" if mc.get("largest_systematic") else "") + ".")
    if realistic:
        ext = rep.get("extension_params") or {}
        rows = ["| effect | value | why this magnitude |", "|---|---|---|"]
        for k, why in REALISTIC_SOURCES.items():
            rows.append(f"| {k} | {realistic.get(k)} | {why} |")
        realistic_md = f"""
## Effects outside the paper's model (--realistic)

{chr(10).join(rows)}

Not simulated: bad frames (a covered target, motion during exposure, a dropped camera image) — stewart-sim has no such
effect yet, and the demo's bad frames are only those of the live run (pairs dropped while rendering: see Run).

What the calibration absorbed and what it could not:
- actuator scale: identified k_i {', '.join(f'{v * 1e6:+.0f} ppm' for v in ext.values()) if ext else '(model has no k_i)'}
  (truth drawn uniform in +-{realistic['actuator_scale_ppm']} ppm, truth.yaml);
- frame offsets and installation errors: a rigid offset of {{bb}} or {{aa}} is absorbed by the base / platform joint
  parameters (it is in the 42), so Table 4 (against the measured poses) does not see it; the true accuracy above is
  in the truth's kinematic frames and contains it in full — no calibration from these targets can observe it;
- backlash: not in either model; the true accuracy (IK / FK, no backlash) does not contain it, Table 4 and the
  repeatability do.
- {mc_line}
"""
    else:
        realistic_md = f"\n{mc_line}\n"
    paper_md = "\n".join([
        "| procedure | paper §5 | this run |", "|---|---|---|",
        f"| Table 4, mean dP before -> after (held-out poses, against the measured pose) | {PAPER['before_mean_mm']} -> "
        f"{PAPER['after_mean_mm']} mm | {t4['before_mean_mm']:.4f} -> {t4['after_mean_mm']:.4f} mm |",
        f"| Table 4, mean dPhi before -> after | {PAPER['before_mean_deg']} -> {PAPER['after_mean_deg']} deg | "
        f"{t4['before_mean_deg']:.4f} -> {t4['after_mean_deg']:.5f} deg |",
        f"| improvement of the mean dP / dPhi | {pct(PAPER['before_mean_mm'], PAPER['after_mean_mm']):.1f} % / "
        f"{pct(PAPER['before_mean_deg'], PAPER['after_mean_deg']):.1f} % | {t4['improvement_position_pct']:.2f} % / "
        f"{t4['improvement_orientation_pct']:.2f} % |",
        f"| Table 2, repeatability: largest dP / dPhi (Eq. 20) of a visit from the visits' mean | "
        f"{PAPER['repeatability_um']} um / {PAPER['repeatability_arcsec']}\" (15 visits) | {rep_max_um:.2f} um / "
        f"{rep_max_arcsec:.2f}\" ({len(means)} visits, each the mean of {frames} pairs) |",
        f"| ASME B89.4.22 single-point accuracy of the stereo system (30 measurements of one target) | "
        f"{PAPER['asme_um']} um | not measured by the demo (it logs no detections) |",
        f"| true accuracy over the workspace after calibration (no counterpart in the paper) | - | "
        f"{ta_after['mean_mm']:.4f} mm mean, {ta_after['max_mm']:.4f} mm max (kinematic frames); "
        f"{ta_frames['mean_mm']:.4f} mm mean (target frames) |"])
    md = f"""# stewart-calib demo on the simulated rig{' (--quick)' if phases.get('quick') else ''}{' (--realistic)' if realistic else ''}

Seed {phases.get('seed')}; schedule `{os.path.basename(phases['schedule_file'])}` ({len(cal)} calibration + {len(val)} validation
poses); {phases.get('images_hz')} stereo pairs/s of 2 x 2048x1536 GRAY, leg readings at 500 Hz.

## Table 2 — repeatability ({len(means)} visits of t = [62, 57, -6] mm, (-14, 12, 1) deg; each the mean of {frames} pairs)

{chr(10).join(t2)}

Spread over the visits / expected from the per-frame measurement scatter (its std. dev. / sqrt(frames)):
{', '.join(f'{a.split()[0]} {r:.2f}x' for a, r in zip(axes, ratio))}; a rig whose visits differ by that scatter alone
stays under {ratio_bound:.2f}x on every axis but once in {1 / REPEATABILITY_FALSE_ALARM:.0f} runs (F({len(means) - 1}, {within_dof}) quantile,
six axes).

## Table 3 — identified parameters (mm, identified − nominal) against the truth and the prior

{chr(10).join(t3)}

{prior_note}

Largest |identified - true|: {np.abs(param_err).max():.4f} mm; RMS {np.sqrt((param_err ** 2).mean()):.4f} mm;
{rep['iterations']} iterations; cond(J_Sr^-1 J_Pr) stacked = {rep['condition_number']:.4g}.

## Table 4 — accuracy on the {rep['n_validation']} held-out validation poses

{t4md}

After / oracle (mean dP): **{after_over_oracle:.3f}**. Paper §5 (real prototype): mean dP 2.539 -> 0.261 mm
(89.7 %), mean dPhi 0.228 -> 0.022 deg (90.4 %).

## True accuracy over the workspace — judged by the simulator's truth

Table 4 is the paper's figure: the FK of the legs against the *measured* poses of the held-out poses, so it carries
the measurement's own error, and the identified geometry partly absorbs the measurement's systematic offset. This
table is what the platform's owner gets: over {ta_after['n']} poses of a dense workspace grid (box +-50 / +-50 / +-30 mm,
+-10 deg about home), the controller commands X with the legs q = IK_G(X) of a geometry G, and the simulated rig goes
to FK_truth(q); dP, dPhi between X and that pose (Eq. 20). No measurement is involved.

{tamd}

After-calibration true mean dP / Table 4's after mean dP: {ta_after['mean_mm'] / rep['after_mean_mm'] if rep['after_mean_mm'] > 0 else float('nan'):.3f}.
Map of the after-calibration error: workspace_map.png (`true_accuracy.json` has every pose).

In the frames the targets define (a rigid error of {{B}} and of {{A}} fitted over the grid and removed: what target
installation errors and frame offsets do, and what no calibration from these targets can observe): after
**{ta_frames['mean_mm']:.4f} mm mean** ({ta_frames['improvement_position_pct']:.2f} % of the {ta_before['mean_mm']:.4f} mm before;
the nominal geometry in the target frames: {ta_frames['before_mean_mm']:.4f} mm),
{ta_frames['max_mm']:.4f} mm max, {ta_frames['mean_deg']:.5f} deg mean; the fitted
frame error: {{B}} {', '.join(f'{v * 1e3:+.1f}' for v in ta_frames['frame_error']['tau_b_mm'])} um,
{', '.join(f'{v:+.5f}' for v in ta_frames['frame_error']['omega_b_deg'])} deg; {{A}}
{', '.join(f'{v * 1e3:+.1f}' for v in ta_frames['frame_error']['tau_a_mm'])} um.

{floor_md}

{cov_md}
{realistic_md}
## The paper's experiment side by side

Same procedures; the paper's figures are of its real prototype (§5), ours of this run on the simulated rig.

{paper_md}

## Run

- schedule phase (log time): {rep.get('schedule_s', 0):.1f} s; identification: {rep.get('identification_s', 0) * 1000:.1f} ms;
  calibration wall time {phases.get('calibration_wall_s', 0):.1f} s; repeatability {phases.get('repeatability_wall_s', 0):.1f} s;
  total {phases.get('total_wall_s', 0):.1f} s
- pairs seen by the calibration loop: {rep.get('frames')}, dropped by the daemon's queue: {rep.get('frames_dropped')};
  daemon: {dm.get('frames_in')} pairs in, {dm.get('frames_dropped')} dropped, {dm.get('frames_invalid')} not measured;
  poses skipped: {rep.get('poses_skipped')}
- LCM log: run.lcm, {phases.get('log_bytes', 0) / 1e6:.1f} MB ({'with' if phases.get('log_images') else 'without'} the images)

![pose set](fig2_pose_set.png)
![parameters](fig3a_parameters.png)
![convergence](fig3b_convergence.png)
![validation](fig5_validation_errors.png)
![true accuracy](workspace_map.png)
"""
    open(os.path.join(d, "report.md"), "w").write(md)
    print(md.split("\n## Run")[0].split("\n", 2)[2])
    print(f"schedule {rep.get('schedule_s', 0):.1f} s, identification {rep.get('identification_s', 0) * 1000:.1f} ms, "
          f"frames dropped {rep.get('frames_dropped')}, total {phases.get('total_wall_s', 0):.0f} s")
    print(f"wrote {d}/report.md, report.json, fig2_pose_set.png, fig3a_parameters.png, fig3b_convergence.png, "
          f"fig5_validation_errors.png, workspace_map.png, true_accuracy.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
