#!/usr/bin/env python3
"""Plots of a dynamics-filter report directory (gaitc compile writes DIR = TABLE.report/ or --report DIR
and runs this script itself), like the paper's figures:

  joints.png    reference vs filtered leg joint trajectories (Figure 7)
  torques.png   torques of the raw retarget and of the filtered gait against +/- Gamma_max (Figures 4, 8)
  zmp.png       the ZMP path of both inside the stance sole (Figure 9)
  friction.png  tangential force against the friction cone mu * F_n
  torso.png     the torso's pitch and roll against the ground, filtered and raw: how upright the gait looks

and, when the compile ran the physics check of its table (report.json's physics_check, check_series.csv,
check_frames.csv):

  zmp_check.png      the ZMP measured from the floor's contact forces in the simulated walk next to the
                     planned one (the filter's, at the same time of the stride): x and y over time in the
                     planned stance sole's frame, and both paths on the floor with the soles where they stood
  torques_check.png  each leg joint's torque in the physics next to the filter's planned torque, against
                     the 1.5 N·m stall torque and the 0.3 N·m (1/5 of stall) ROBOTIS rates for steady loads
  walk.gif           the simulated walk as a stick figure from the side and from the front

  index.html    the plots and the report's summary numbers (and the check's verdict)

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
import os
import sys
import tempfile
from pathlib import Path

from gaittools.files import write_atomic  # tools/ is the script's own folder, first on sys.path

EXIT_NO_MATPLOTLIB = 3  # gaitc (host/gaitc/src/filter_report.cpp) reads this as "plots skipped"

try:
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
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


def sole_outline(x, y, yaw, scale=1000.0):
    """The sole's rectangle on the floor, centred at (x, y) and turned by yaw, in mm."""
    hl, hw = SOLE_LENGTH_M / 2, SOLE_WIDTH_M / 2
    corners = [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw), (-hl, -hw)]
    xs = [scale * (x + math.cos(yaw) * u - math.sin(yaw) * v) for u, v in corners]
    ys = [scale * (y + math.sin(yaw) * u + math.cos(yaw) * v) for u, v in corners]
    return xs, ys


def mark_walk(ax, check):
    """The walk's start, and the fall if there is one, on a time axis."""
    ax.axvline(0.0, color="0.6", linewidth=0.8)
    if check["fell"]:
        ax.axvline(check["fall_time_s"], color="tab:red", linewidth=0.8, linestyle="--")


def plot_zmp_check(d, check, c):
    """zmp_check.png: measured vs planned ZMP over time (stance sole frame) and on the floor (world)."""
    fig = plt.figure(figsize=(13, 6))
    grid = fig.add_gridspec(2, 2, width_ratios=(1.3, 1))
    t = c["t_s"]
    hl, hw = SOLE_LENGTH_M / 2 * 1000, SOLE_WIDTH_M / 2 * 1000
    for row, (axis, half, name) in enumerate((("x", hl, "x (mm, forward)"), ("y", hw, "y (mm, left)"))):
        ax = fig.add_subplot(grid[row, 0])
        ax.plot(t, [v * 1000 for v in c[f"planned_zmp_sole_{axis}_m"]], "--", color="tab:blue", label="planned (filter)")
        ax.plot(t, [v * 1000 for v in c[f"zmp_sole_{axis}_m"]], color="tab:orange", label="measured (physics)")
        for sign in (1, -1):
            ax.axhline(sign * half, color="k", linestyle=":", linewidth=1)
        mark_walk(ax, check)
        ax.set_ylim(-3 * half, 3 * half)
        ax.set_ylabel(name)
        if row == 0:
            ax.set_title("ZMP in the planned stance sole's frame (dotted: its edges)")
            ax.legend(fontsize=8)
    ax.set_xlabel("t (s, 0 = the walk starts)")

    ax = fig.add_subplot(grid[:, 1])
    # Each sole where it stood when it took weight: wherever the planned support changes, and at the start.
    drawn = {"right": False, "left": False}
    previous = None
    for k, support in enumerate(c["support"]):
        if support != previous and support in ("right", "left"):
            side = support[0]
            x, y, yaw = c[f"{side}_sole_x_m"][k], c[f"{side}_sole_y_m"][k], c[f"{side}_sole_yaw_rad"][k]
            xs, ys = sole_outline(x, y, yaw)
            ax.plot(xs, ys, color="tab:red" if side == "r" else "tab:green", linewidth=1,
                    label=None if drawn[support] else f"{support} sole at its planned stance")
            drawn[support] = True
        previous = support
    if not any(drawn.values()):  # fell before the walk: the soles where the run ended
        for side, colour in (("r", "tab:red"), ("l", "tab:green")):
            xs, ys = sole_outline(c[f"{side}_sole_x_m"][-1], c[f"{side}_sole_y_m"][-1], c[f"{side}_sole_yaw_rad"][-1])
            ax.plot(xs, ys, color=colour, linewidth=1, label=f"{side} sole at the end")
    ax.plot([v * 1000 for v in c["planned_zmp_x_m"]], [v * 1000 for v in c["planned_zmp_y_m"]], ".", markersize=2,
            color="tab:blue", label="planned ZMP (on the sole as it stood)")
    ax.plot([v * 1000 for v in c["zmp_x_m"]], [v * 1000 for v in c["zmp_y_m"]], ".", markersize=2, color="tab:orange",
            label="measured ZMP")
    ax.plot([v * 1000 for v in c["com_x_m"]], [v * 1000 for v in c["com_y_m"]], color="0.5", linewidth=0.8,
            label="centre of mass")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm, world)")
    ax.set_ylabel("y (mm, world)")
    ax.set_title("on the floor")
    ax.legend(fontsize=7)
    fig.suptitle(check["summary"], fontsize=9)
    fig.tight_layout()
    save(fig, d / "zmp_check.png")


def plot_torques_check(d, check, c):
    """torques_check.png: each leg joint's torque in the physics vs the planned one, with the limits."""
    fig, axes = plt.subplots(2, len(LEG_JOINTS), figsize=(16, 6), sharex=True)
    t = c["t_s"]
    stall, steady = check["stall_torque_nm"], check["steady_torque_nm"]
    peaks = {j["joint"]: j["peak_torque_nm"] for j in check["joints"]}
    for row, side in enumerate(("r", "l")):
        for ax, joint in zip(axes[row], LEG_JOINTS):
            name = f"{side}_{joint}_joint"
            ax.plot(t, c[f"planned_tau_{name}_nm"], "--", color="tab:blue", label="planned (filter)")
            ax.plot(t, c[f"tau_{name}_nm"], color="tab:orange", linewidth=0.8, label="physics")
            for sign in (1, -1):
                ax.axhline(sign * stall, color="k", linestyle=":", linewidth=1, label="stall 1.5 N·m" if sign > 0 else None)
                ax.axhline(sign * steady, color="tab:green", linestyle=":", linewidth=1,
                           label="steady load 0.3 N·m (1/5 stall)" if sign > 0 else None)
            mark_walk(ax, check)
            ax.set_ylim(-1.2 * stall, 1.2 * stall)
            ax.set_title(f"{name} (peak {peaks.get(name, math.nan):.2f})", fontsize=8)
        axes[row][0].set_ylabel("N·m")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes[0][0].legend(fontsize=7)
    fig.suptitle(check["summary"], fontsize=9)
    fig.tight_layout()
    save(fig, d / "torques_check.png")


def animate_walk(d, check, frames_csv):
    """walk.gif: the stick figure of check_frames.csv from the side (x-z) and the front (y-z)."""
    f = read_series(frames_csv)
    names, parents = check["figure_points"], check["figure_parents"]
    t = f["t_s"]
    x = [f[f"{n}_x_m"] for n in names]
    y = [f[f"{n}_y_m"] for n in names]
    z = [f[f"{n}_z_m"] for n in names]
    segments = [(k, p) for k, p in enumerate(parents) if p >= 0]
    colour = ["tab:red" if names[k].startswith("r_") else "tab:green" if names[k].startswith("l_") else "k"
              for k, _ in segments]
    fig, (side, front) = plt.subplots(1, 2, figsize=(8, 4))
    span = 0.2 + max(max(v) - min(v) for v in ([c for p in x for c in p], [c for p in y for c in p]))
    top = max(max(p) for p in z) + 0.05
    for ax, horizontal, title in ((side, x, "side (x forward)"), (front, y, "front (y left)")):
        flat = [c for p in horizontal for c in p]
        middle = 0.5 * (min(flat) + max(flat))
        ax.set_xlim(middle - span / 2, middle + span / 2)
        ax.set_ylim(-0.02, top)
        ax.set_aspect("equal")
        ax.axhline(0.0, color="0.4", linewidth=1)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("m")
    lines = {ax: [ax.plot([], [], color=col, linewidth=2)[0] for col in colour] for ax in (side, front)}
    label = fig.suptitle("")

    def draw(i):
        for ax, horizontal in ((side, x), (front, y)):
            for line, (k, p) in zip(lines[ax], segments):
                line.set_data([horizontal[k][i], horizontal[p][i]], [z[k][i], z[p][i]])
        phase = "READY (to the first key)" if t[i] < 0 else "walking"
        label.set_text(f"t = {t[i]:.2f} s, {phase}: {check['summary']}")
        label.set_fontsize(8)
        return []

    animation = FuncAnimation(fig, draw, frames=len(t), blit=False)
    fd, temp = tempfile.mkstemp(dir=d, prefix=".walk.gif.", suffix=".gif")  # Pillow picks GIF by the suffix
    os.close(fd)
    try:
        animation.save(temp, writer=PillowWriter(fps=check["frame_rate_hz"]), dpi=80)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temp, 0o666 & ~umask)  # mkstemp makes it private; the report is an ordinary file
        os.replace(temp, d / "walk.gif")
    except BaseException:
        os.unlink(temp)
        raise
    plt.close(fig)


def check_html(check):
    """The physics check's section of index.html."""
    if check is None:
        return "<h2>Physics check</h2><p>not run (--no-check, or no table was written)</p>"
    rows = "".join(f"<tr><td>{html.escape(j['joint'])}</td><td>{j['dxl_id']}</td><td>{j['peak_torque_nm']:.3f}</td>"
                   f"<td>{j['max_tracking_units']:.1f}</td><td>{j['rms_tracking_units']:.1f}</td></tr>"
                   for j in check["joints"])
    return f"""<h2>Physics check (open loop, Bullet, AX-12A servo model): {html.escape(check['summary'])}</h2>
<p>{check['strides_completed']:.0f} of {check['strides_planned']} strides, {1000 * check['forward_m']:.1f} mm forward,
{1000 * check['lateral_m']:.1f} mm left, heading drift {check['heading_drift_deg']:.1f}°, {check['steps']} foot landings,
largest slip {1000 * check['max_slip_m']:.1f} mm, {check['simulated_s']:.2f} s simulated</p>
<h3>Measured ZMP vs planned</h3><img src="zmp_check.png">
<h3>Leg torques in the physics vs planned, against stall and steady load</h3><img src="torques_check.png">
<h3>The simulated walk</h3><img src="walk.gif">
<table border="1"><tr><th>joint</th><th>id</th><th>peak N·m</th><th>max error (units)</th><th>rms error (units)</th></tr>{rows}</table>
"""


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

    check = report.get("physics_check")
    if check is not None:
        c = read_series(d / check["series"])
        plot_zmp_check(d, check, c)
        plot_torques_check(d, check, c)
        animate_walk(d, check, d / check["frames"])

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
{check_html(check)}
</body></html>
"""
    write_atomic(d / "index.html", page.encode("utf-8"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
