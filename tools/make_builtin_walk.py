#!/usr/bin/env python3
"""Generate models/reference_walk/builtin_walk.csv, gaitc's built-in reference walk.

The built-in walk is one stride of a left-right symmetric human walk, stored as a few Fourier harmonics
per leg joint angle. It is fitted here to OpenSim's example walking trial (the Gait2354 inverse kinematics
subject01_walk1_ik.mot); the stride period and the phase origin come from the trial's force plates
(subject01_walk1_grf.mot). Only the coefficients are committed; the recording stays in ../shared.

The IK window (0.4-1.6 s) holds slightly less than one stride (1.2 s of 1.235 s), so the legs are fitted
jointly: in a symmetric walk the left leg does what the right leg did half a stride earlier, so the
right-leg angles at t and the left-leg angles at t - T/2 are samples of one periodic curve, and together
they cover the whole stride.

Run from the repository root, beside ../shared:

    .venv/bin/python tools/make_builtin_walk.py

The output is deterministic (no dates, no absolute paths), so a rerun on the same data reproduces the
committed file byte for byte; ctest checks that.
"""

from __future__ import annotations

import argparse
import hashlib
import math
import sys
from dataclasses import dataclass
from pathlib import Path

from gaittools.files import write_atomic  # tools/ is the script's own folder, first on sys.path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_IK = REPO_ROOT.parent / "shared" / "data" / "opensim" / "subject01_walk1_ik.mot"
DEFAULT_GRF = REPO_ROOT.parent / "shared" / "data" / "opensim" / "subject01_walk1_grf.mot"
DEFAULT_OUTPUT = REPO_ROOT / "models" / "reference_walk" / "builtin_walk.csv"

# Harmonics per coordinate; the same count as gaitc's stride extraction (host/motion stride.hpp). Six
# resolve about 1/12 stride; on this trial the knee residual falls from 1.6 deg (4) to 1.2 deg (6) and
# stays there with more.
HARMONICS = 6
# Foot contact: a plate's vertical force above this (the threshold of the reference notes, which put the
# right heel strikes at 0.618 and 1.853 s).
CONTACT_THRESHOLD_N = 20.0
# A coordinate whose range on each side is below this is locked in the IK model (rounding noise only).
LOCKED_RANGE_DEG = 0.01
# Leg coordinates of the Gait2354 model that gaitc retargets, without the _r/_l suffix.
LEG_COORDINATES = ("hip_flexion", "hip_adduction", "hip_rotation", "knee_angle", "ankle_angle", "subtalar_angle")
# subject01_walk1_grf.xml applies the unprefixed plate to calcn_r and the "1_" plate to calcn_l; y is up.
RIGHT_VERTICAL_FORCE = "ground_force_vy"
LEFT_VERTICAL_FORCE = "1_ground_force_vy"
# Decimal places written: 1e-6 deg and 1e-6 s are far below the fit residual and the GRF sampling.
ANGLE_DECIMALS = 6
TIME_DECIMALS = 6


class InputError(Exception):
    """Bad input file: the message names the file and the problem."""

    def __init__(self, path: Path, problem: str):
        super().__init__(f"{path}: {problem}")


@dataclass
class Mot:
    path: Path
    columns: dict[str, np.ndarray]
    in_degrees: bool

    @property
    def time_s(self) -> np.ndarray:
        return self.columns["time"]

    def column(self, name: str) -> np.ndarray:
        if name not in self.columns:
            raise InputError(self.path, f"no column '{name}'")
        return self.columns[name]


def read_mot(path: Path) -> Mot:
    """Reads an OpenSim .mot file: key=value header up to 'endheader', column names, rows of numbers."""
    try:
        lines = path.read_text().splitlines()
    except OSError as error:
        raise InputError(path, f"cannot read: {error.strerror}") from None
    header: dict[str, str] = {}
    for index, line in enumerate(lines):
        if line.strip() == "endheader":
            break
        if "=" in line:
            key, value = line.split("=", 1)
            header[key.strip()] = value.strip()
    else:
        raise InputError(path, "no 'endheader' line: not an OpenSim .mot file")
    for key in ("nRows", "nColumns", "inDegrees"):
        if key not in header:
            raise InputError(path, f"header has no {key}= line")
    names = lines[index + 1].split()
    rows = [line.split() for line in lines[index + 2 :] if line.strip()]
    if len(names) != int(header["nColumns"]) or len(rows) != int(header["nRows"]):
        raise InputError(path, f"expected {header['nRows']} rows of {header['nColumns']} columns")
    for row_index, row in enumerate(rows):
        if len(row) != len(names):
            raise InputError(path, f"line {index + 3 + row_index}: expected {len(names)} columns, found {len(row)}")
    data = np.array(rows, dtype=float)
    if not np.all(np.isfinite(data)):
        raise InputError(path, "holds a value that is not a finite number")
    if not np.all(np.diff(data[:, 0]) > 0):
        raise InputError(path, "time does not increase strictly")
    return Mot(path, {name: data[:, c] for c, name in enumerate(names)}, header["inDegrees"] == "yes")


def sha256_of(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def rising_crossings_s(time_s: np.ndarray, force_n: np.ndarray, threshold_n: float) -> np.ndarray:
    """Times where force rises through threshold, interpolated linearly between samples."""
    above = force_n > threshold_n
    after = np.nonzero(above[1:] & ~above[:-1])[0] + 1
    before = after - 1
    fraction = (threshold_n - force_n[before]) / (force_n[after] - force_n[before])
    return time_s[before] + fraction * (time_s[after] - time_s[before])


@dataclass
class Stride:
    period_s: float
    right_strikes_s: np.ndarray
    left_strikes_s: np.ndarray
    phase0_s: float  # the right heel strike inside the IK window


def stride_from_grf(grf: Mot, ik_time_s: np.ndarray) -> Stride:
    right = rising_crossings_s(grf.time_s, grf.column(RIGHT_VERTICAL_FORCE), CONTACT_THRESHOLD_N)
    left = rising_crossings_s(grf.time_s, grf.column(LEFT_VERTICAL_FORCE), CONTACT_THRESHOLD_N)
    if len(right) < 2:
        raise InputError(grf.path, f"fewer than two right heel strikes ({RIGHT_VERTICAL_FORCE} > {CONTACT_THRESHOLD_N} N)")
    inside = right[(right >= ik_time_s[0]) & (right <= ik_time_s[-1])]
    if len(inside) == 0:
        raise InputError(grf.path, "no right heel strike inside the IK time window")
    return Stride(float(np.mean(np.diff(right))), right, left, float(inside[0]))


def design_matrix(time_s: np.ndarray, period_s: float, phase0_s: float) -> np.ndarray:
    """Rows: right samples at phase 2 pi (t - t0)/T, then left samples at 2 pi (t - t0 - T/2)/T.
    Columns: 1, cos phi, sin phi, cos 2 phi, sin 2 phi, ..."""
    blocks = []
    for delay_s in (0.0, period_s / 2.0):
        phase = 2.0 * math.pi * (time_s - phase0_s - delay_s) / period_s
        columns = [np.ones_like(phase)]
        for k in range(1, HARMONICS + 1):
            columns += [np.cos(k * phase), np.sin(k * phase)]
        blocks.append(np.column_stack(columns))
    return np.vstack(blocks)


@dataclass
class CoordinateFit:
    name: str
    locked: bool
    coefficients_deg: np.ndarray  # a0, a1, b1, ..., aH, bH
    rms_residual_deg: float
    locked_values_deg: tuple[float, float] = (0.0, 0.0)  # right, left (locked coordinates only)


def fit_coordinate(ik: Mot, name: str, period_s: float, phase0_s: float) -> CoordinateFit:
    scale = 1.0 if ik.in_degrees else 180.0 / math.pi
    right = ik.column(f"{name}_r") * scale
    left = ik.column(f"{name}_l") * scale
    if np.ptp(right) < LOCKED_RANGE_DEG and np.ptp(left) < LOCKED_RANGE_DEG:
        # The IK held it constant: the subject's calibrated posture, not motion. gaitc holds it at 0.
        rms = max(float(np.std(right)), float(np.std(left)))
        return CoordinateFit(name, True, np.zeros(1 + 2 * HARMONICS), rms, (float(right.mean()), float(left.mean())))
    design = design_matrix(ik.time_s, period_s, phase0_s)
    target = np.concatenate([right, left])
    coefficients, *_ = np.linalg.lstsq(design, target, rcond=None)
    residual = design @ coefficients - target
    return CoordinateFit(name, False, coefficients, float(np.sqrt(np.mean(residual**2))))


def fixed(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}"
    return "0" if float(text) == 0.0 else text  # no "-0.000000"


def render(ik: Mot, grf: Mot, stride: Stride, fits: list[CoordinateFit]) -> str:
    rate_hz = (len(ik.time_s) - 1) / (ik.time_s[-1] - ik.time_s[0])
    left_after = stride.left_strikes_s[stride.left_strikes_s > stride.phase0_s]
    lines = [
        "# Built-in reference walk of gaitc: one stride of a left-right symmetric human walk, as Fourier",
        "# harmonics per leg joint angle. Generated by tools/make_builtin_walk.py; do not edit, rerun it",
        "# (models/reference_walk/README.md).",
        "#",
        f"# Recording: {ik.path.name}, the Gait2354 inverse kinematics of OpenSim's example walking trial",
        "#   (opensim-org/opensim-models, Pipelines/Gait2354_Simbody), "
        f"{len(ik.time_s)} frames at {rate_hz:.1f} Hz, t = {ik.time_s[0]:.3f}..{ik.time_s[-1]:.3f} s.",
        f"#   sha256 {sha256_of(ik.path)}",
        f"# Stride: from {grf.path.name} (sha256 {sha256_of(grf.path)}):",
        f"#   right heel strikes ({RIGHT_VERTICAL_FORCE} rising through {CONTACT_THRESHOLD_N:g} N) at "
        + ", ".join(f"{t:.4f}" for t in stride.right_strikes_s)
        + f" s, so the stride period is {stride.period_s:.4f} s;",
    ]
    if len(left_after) > 0:
        lines.append(
            f"#   the next left heel strike, {left_after[0]:.4f} s, comes "
            f"{(left_after[0] - stride.phase0_s) / stride.period_s:.3f} of a stride after the right one."
        )
    lines += [
        "# Model: right leg q(t) = a0 + sum_k a_k cos(2 pi k t / T) + b_k sin(2 pi k t / T), t from the right",
        "#   heel strike; left leg q(t - T/2). Both legs fitted together by linear least squares, "
        f"{HARMONICS} harmonics, degrees.",
        "# RMS fit residual (both legs, all samples): "
        + ", ".join(f"{f.name} {f.rms_residual_deg:.3f} deg" for f in fits if not f.locked)
        + ".",
    ]
    for f in fits:
        if f.locked:
            lines += [
                f"# {f.name} is locked in the IK (constant {f.locked_values_deg[0]:.3f} deg right, "
                f"{f.locked_values_deg[1]:.3f} deg left: the subject's",
                "#   calibrated posture, not motion), so the cycle holds it at 0, the robot's zero pose.",
            ]
    lines += [
        "# Credit: OpenSim, Delp et al. 2007 (IEEE Trans. Biomed. Eng. 54(11):1940-1950), and the authors of the",
        "#   Gait2354 model. The OpenSim models are CC BY 3.0; the example data states no licence of its own.",
        "source,OpenSim example walk subject01_walk1 (Gait2354 IK; OpenSim - Delp et al. 2007)",
        f"period_s,{fixed(stride.period_s, TIME_DECIMALS)}",
        f"harmonics,{HARMONICS}",
        f"source_rate_hz,{fixed(rate_hz, TIME_DECIMALS)}",
        f"phase0_source_time_s,{fixed(stride.phase0_s, TIME_DECIMALS)}",
        f"phase0_event,right heel strike ({RIGHT_VERTICAL_FORCE} rising through {CONTACT_THRESHOLD_N:g} N)",
        "coordinate,fit,rms_residual_deg,a0_deg,"
        + ",".join(f"a{k}_deg,b{k}_deg" for k in range(1, HARMONICS + 1)),
    ]
    for f in fits:
        values = [fixed(c, ANGLE_DECIMALS) for c in f.coefficients_deg]
        lines.append(
            ",".join([f.name, "locked" if f.locked else "fitted", fixed(f.rms_residual_deg, ANGLE_DECIMALS)] + values)
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ik", type=Path, default=DEFAULT_IK, help="OpenSim IK .mot (default: %(default)s)")
    parser.add_argument("--grf", type=Path, default=DEFAULT_GRF, help="OpenSim GRF .mot (default: %(default)s)")
    parser.add_argument("-o", "--output", type=Path, default=DEFAULT_OUTPUT, help="output (default: %(default)s)")
    args = parser.parse_args(argv)
    try:
        ik = read_mot(args.ik)
        grf = read_mot(args.grf)
        stride = stride_from_grf(grf, ik.time_s)
        fits = [fit_coordinate(ik, name, stride.period_s, stride.phase0_s) for name in LEG_COORDINATES]
        args.output.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(args.output, render(ik, grf, stride, fits).encode("utf-8"))
    except InputError as error:
        print(f"make_builtin_walk.py: error: {error}", file=sys.stderr)
        return 1
    print(
        f"make_builtin_walk.py: wrote {args.output}: stride {stride.period_s:.4f} s, {HARMONICS} harmonics, "
        "RMS residual " + ", ".join(f"{f.name} {f.rms_residual_deg:.2f}" for f in fits if not f.locked) + " deg",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
