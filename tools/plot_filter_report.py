#!/usr/bin/env python3
"""Plots of a dynamics-filter report directory (gaitc compile writes DIR = TABLE.report/ or --report DIR
and runs this script itself), like the paper's figures:

  joints.png    reference vs filtered leg joint trajectories (Figure 7)
  torques.png   torques of the raw retarget and of the filtered gait against +/- Gamma_max (Figures 4, 8)
  zmp.png       the ZMP path of both inside the stance sole (Figure 9)
  friction.png  tangential force against the friction cone mu * F_n
  torso.png     the torso's pitch and roll against the ground, filtered and raw: how upright the gait looks
  index.html    the five plots and the report's summary numbers

Every file is written whole or not at all (a temporary file beside it, renamed over it), so an
interrupted run leaves no half-written plot. The report of an infeasible run (passed: false) is plotted
too; when the optimiser failed, its filtered columns are empty and only the raw retarget is drawn.

Usage: .venv/bin/python tools/plot_filter_report.py DIR
Exit status: 0 done, 1 an error, 3 this Python has no matplotlib (gaitc then says the plots were skipped).
"""
import csv
import html
import io
import json
import math
import sys
from pathlib import Path

from gaittools.files import write_atomic  # tools/ is the script's own folder, first on sys.path

EXIT_NO_MATPLOTLIB = 3  # gaitc (host/gaitc/src/filter_report.cpp) reads this as "plots skipped"

try:
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt
except ImportError as error:
    print(f"plot_filter_report.py: {sys.executable} cannot import matplotlib: {error}", file=sys.stderr)
    sys.exit(EXIT_NO_MATPLOTLIB)

# The stance sole (models/bioloid_typea/README.md, the foot collision box).
SOLE_LENGTH_M = 0.101
SOLE_WIDTH_M = 0.061
LEG_JOINTS = ["hip_twist", "hip_lateral", "hip_swing", "knee", "ankle_swing", "ankle_lateral"]


def number(text):
    return math.nan if text in ("null", "") else float(text)


def save(fig, path):
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    write_atomic(path, buffer.getvalue())


def finite(values):
    return [v for v in values if not math.isnan(v)]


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
    save(fig, d / "joints.png")

    fig, axes = plt.subplots(2, 3, figsize=(13, 6), sharex=True)
    for ax, joint in zip(axes.flat, LEG_JOINTS):
        name = f"r_{joint}_joint"
        ax.plot(t, s[f"rawtau_{name}_nm"], color="tab:red", alpha=0.7, label="raw retarget")
        ax.plot(t, s[f"tau_{name}_nm"], color="tab:blue", label="filtered")
        for sign in (1, -1):
            ax.axhline(sign * tau_max, color="k", linestyle=":", linewidth=1)
        raw_peak = max((abs(v) for v in finite(s[f"rawtau_{name}_nm"])), default=0.0)
        ax.set_ylim(-max(2 * tau_max, 1.1 * raw_peak), max(2 * tau_max, 1.1 * raw_peak))
        ax.set_title(name)
        ax.set_ylabel("N·m")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes.flat[0].legend(fontsize=8)
    fig.tight_layout()
    save(fig, d / "torques.png")

    fig, ax = plt.subplots(figsize=(6, 6))
    hl, hw = SOLE_LENGTH_M / 2 * 1000, SOLE_WIDTH_M / 2 * 1000
    m = report["zmp_margin_mm"]
    ax.plot([-hl, hl, hl, -hl, -hl], [-hw, -hw, hw, hw, -hw], "k-", label="stance sole")
    ax.plot([-hl + m, hl - m, hl - m, -hl + m, -hl + m], [-hw + m, -hw + m, hw - m, hw - m, -hw + m], "k:",
            label=f"margin {m:g} mm")
    # With double-support phases the support polygon is the hull of both soles: draw the trailing sole
    # where each phase found it (series.csv gives its centre and yaw in the leading sole's frame).
    label = "trailing sole (double support)"
    previous = None
    for k, support in enumerate(s["support"]):
        if support == "double" and previous != "double" and math.isfinite(s["trailing_x_m"][k]):
            cx, cy, yaw = s["trailing_x_m"][k] * 1000, s["trailing_y_m"][k] * 1000, s["trailing_yaw_rad"][k]
            corners = [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw), (-hl, -hw)]
            xs = [cx + math.cos(yaw) * u - math.sin(yaw) * v for u, v in corners]
            ys = [cy + math.sin(yaw) * u + math.cos(yaw) * v for u, v in corners]
            ax.plot(xs, ys, "--", color="0.5", label=label)
            label = None
        previous = support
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
    save(fig, d / "zmp.png")

    fig, ax = plt.subplots(figsize=(9, 4))
    mu = report["mu"]
    ax.plot(t, s["tangential_force_n"], label="|F_t| filtered")
    ax.plot(t, [mu * v for v in s["normal_force_n"]], "k--", label="μ F_n filtered")
    ax.plot(t, s["raw_tangential_force_n"], color="tab:red", alpha=0.6, label="|F_t| raw")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("N")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, d / "friction.png")

    fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    for ax, key, name in ((axes[0], "torso_pitch_rad", "pitch (deg, + forward)"), (axes[1], "torso_roll_rad", "roll (deg, + right)")):
        ax.plot(t, [math.degrees(v) for v in s[key]], label="filtered")
        ax.plot(t, [math.degrees(v) for v in s["raw_" + key]], color="tab:red", alpha=0.6, label="raw")
        ax.axhline(0.0, color="k", linewidth=0.5)
        ax.set_ylabel(name)
        ax.legend(fontsize=8)
    axes[1].set_xlabel("t (s)")
    fig.tight_layout()
    save(fig, d / "torso.png")

    rows = []
    filtered = report["filtered"] or {}  # null when the optimiser failed and no table was checked
    for key in ("max_torque_ratio_all", "min_zmp_margin_mm", "max_friction_ratio", "min_normal_force_n"):
        rows.append(f"<tr><td>{key}</td><td>{filtered.get(key, '—')}</td><td>{report['raw_retarget'][key]}</td></tr>")
    table = f"table crc32 {report['table_crc32']}" if report.get("table_crc32") else "no table written"
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>dynamics filter report</title></head><body>
<h1>Dynamics filter: {'passed' if report['passed'] else 'FAILED'}</h1>
<p>step {report['step_s']} s (Froude-similar {report['froude_step_s']:.3f} s), {report['variables']} variables,
{report['collocation_points']} collocation points, {report['iterations']} iterations, {report['solve_time_s']:.2f} s</p>
<p>{table}; support: {html.escape(report.get('support', ''))}</p>
<pre>{html.escape(report['failure'])}</pre>
<table border="1"><tr><th></th><th>filtered</th><th>raw retarget</th></tr>{''.join(rows)}</table>
<h2>Joints (reference vs filtered)</h2><img src="joints.png">
<h2>Torques against ±Γmax</h2><img src="torques.png">
<h2>ZMP in the stance sole</h2><img src="zmp.png">
<h2>Friction</h2><img src="friction.png">
<h2>Torso attitude</h2><img src="torso.png">
</body></html>
"""
    write_atomic(d / "index.html", page.encode("utf-8"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
