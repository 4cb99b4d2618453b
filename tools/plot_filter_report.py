#!/usr/bin/env python3
"""Plots of a dynamics-filter report directory (gaitc compile --report DIR), like the paper's figures:

  joints.png    reference vs filtered leg joint trajectories (Figure 7)
  torques.png   torques of the raw retarget and of the filtered gait against +/- Gamma_max (Figures 4, 8)
  zmp.png       the ZMP path of both inside the stance sole (Figure 9)
  friction.png  tangential force against the friction cone mu * F_n
  index.html    the four plots and the report's summary numbers

Usage: .venv/bin/python tools/plot_filter_report.py DIR
"""
import csv
import html
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

# The stance sole (models/bioloid_typea/README.md, the foot collision box).
SOLE_LENGTH_M = 0.101
SOLE_WIDTH_M = 0.061
LEG_JOINTS = ["hip_twist", "hip_lateral", "hip_swing", "knee", "ankle_swing", "ankle_lateral"]


def number(text):
    return math.nan if text in ("null", "") else float(text)


def read_series(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    columns = {name: [] for name in header}
    for row in body:
        for name, value in zip(header, row):
            columns[name].append(value if name == "support" else number(value))
    return columns


def main(directory):
    d = Path(directory)
    report = json.loads((d / "report.json").read_text())
    s = read_series(d / "series.csv")
    t = s["time_s"]
    tau_max = report["torque_max_nm"]

    fig, axes = plt.subplots(2, 3, figsize=(13, 6), sharex=True)
    for ax, joint in zip(axes.flat, LEG_JOINTS):
        name = f"r_{joint}_joint"
        ax.plot(t, [math.degrees(v) for v in s[f"qref_{name}_rad"]], "--", label="reference (retarget)")
        ax.plot(t, [math.degrees(v) for v in s[f"q_{name}_rad"]], label="filtered (table as played)")
        ax.set_title(name)
        ax.set_ylabel("deg")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes.flat[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(d / "joints.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(2, 3, figsize=(13, 6), sharex=True)
    for ax, joint in zip(axes.flat, LEG_JOINTS):
        name = f"r_{joint}_joint"
        ax.plot(t, s[f"rawtau_{name}_nm"], color="tab:red", alpha=0.7, label="raw retarget")
        ax.plot(t, s[f"tau_{name}_nm"], color="tab:blue", label="filtered")
        for sign in (1, -1):
            ax.axhline(sign * tau_max, color="k", linestyle=":", linewidth=1)
        raw_peak = max(abs(v) for v in s[f"rawtau_{name}_nm"] if not math.isnan(v))
        ax.set_ylim(-max(2 * tau_max, 1.1 * raw_peak), max(2 * tau_max, 1.1 * raw_peak))
        ax.set_title(name)
        ax.set_ylabel("N·m")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes.flat[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(d / "torques.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 6))
    hl, hw = SOLE_LENGTH_M / 2 * 1000, SOLE_WIDTH_M / 2 * 1000
    m = report["zmp_margin_mm"]
    ax.plot([-hl, hl, hl, -hl, -hl], [-hw, -hw, hw, hw, -hw], "k-", label="stance sole")
    ax.plot([-hl + m, hl - m, hl - m, -hl + m, -hl + m], [-hw + m, -hw + m, hw - m, hw - m, -hw + m], "k:",
            label=f"margin {m:g} mm")
    ax.plot([v * 1000 for v in s["raw_zmp_x_m"]], [v * 1000 for v in s["raw_zmp_y_m"]], ".", color="tab:red",
            markersize=2, label="raw retarget")
    ax.plot([v * 1000 for v in s["zmp_x_m"]], [v * 1000 for v in s["zmp_y_m"]], ".", color="tab:blue",
            markersize=2, label="filtered")
    ax.set_xlim(-4 * hl, 4 * hl)
    ax.set_ylim(-4 * hl, 4 * hl)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm, stance sole frame)")
    ax.set_ylabel("y (mm)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(d / "zmp.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4))
    mu = report["mu"]
    ax.plot(t, s["tangential_force_n"], label="|F_t| filtered")
    ax.plot(t, [mu * v for v in s["normal_force_n"]], "k--", label="μ F_n filtered")
    ax.plot(t, s["raw_tangential_force_n"], color="tab:red", alpha=0.6, label="|F_t| raw")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("N")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(d / "friction.png", dpi=110)
    plt.close(fig)

    rows = []
    for key in ("max_torque_ratio_all", "min_zmp_margin_mm", "max_friction_ratio", "min_normal_force_n"):
        rows.append(f"<tr><td>{key}</td><td>{report['filtered'][key]}</td><td>{report['raw_retarget'][key]}</td></tr>")
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>dynamics filter report</title></head><body>
<h1>Dynamics filter: {'passed' if report['passed'] else 'FAILED'}</h1>
<p>step {report['step_s']} s (Froude-similar {report['froude_step_s']:.3f} s), {report['variables']} variables,
{report['collocation_points']} collocation points, {report['iterations']} iterations, {report['solve_time_s']:.2f} s</p>
<p>{html.escape(report['failure'])}</p>
<table border="1"><tr><th></th><th>filtered</th><th>raw retarget</th></tr>{''.join(rows)}</table>
<h2>Joints (reference vs filtered)</h2><img src="joints.png">
<h2>Torques against ±Γmax</h2><img src="torques.png">
<h2>ZMP in the stance sole</h2><img src="zmp.png">
<h2>Friction</h2><img src="friction.png">
</body></html>
"""
    (d / "index.html").write_text(page)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
