#!/usr/bin/env python3
"""Derive the <inertial> blocks of bioloid_typea.urdf from Table 2 of Bravo & Rengifo (2021).

Table 2 gives, per body, the inertia tensor about the origin of the body's Khalil-Dombre joint frame, the
first moment m*c in that frame, and the mass. This script maps each row into the URDF link frame (origin at
the joint, axes parallel to the torso frame at q = 0: x forward, y left, z up) with a signed axis permutation
per row, applies the parallel-axis theorem to get the inertia about the centre of mass, and checks that
the result is physical. Every mapping is explained in README.md ("Mass properties"); this file is the
executable form of that table, and tests/model/test_bioloid_model.py checks that the URDF carries exactly what it prints.

Run:  python3 models/bioloid_typea/derive_inertials.py        (prints one <inertial> per link)
"""
import math
import sys

# AX-12A mass (ROBOTIS e-manual, docs/en/dxl/ax/ax-12a.md).
AX12A_MASS_KG = 0.0546
# Robot mass from the paper's own specification (§2: "35 cm de altura y 1.95 kg").
ROBOT_MASS_KG = 1.95

# Table 2 rows: Ixx Ixy Ixz Iyy Iyz Izz (kg m^2, about the joint-frame origin), MX MY MZ (kg m), M (kg).
TABLE2 = {
    0: (0.00113, -6.01e-06, -1.62e-05, 0.00105, 0.0002, 0.00109, 0.000695, -0.00417, 0.0132, 0.7),
    7: (7.4e-06, 0, 5.5e-10, 4.43e-06, 0, 4.26e-06, 0, 0, -0.000166, 0.0108),
    8: (7.4e-06, 0, -5.5e-10, 4.43e-06, 0, 4.26e-06, 0, 0, -0.000166, 0.0108),
    9: (1.13e-05, 4.37e-06, -9.18e-07, 9.65e-05, 1.23e-07, 9.54e-05, -6.3e-05, 0.00218, -0.00521, 0.137),
    10: (0.00026, -1.07e-06, -8.13e-05, 0.00029, 1.45e-06, 4.21e-05, 0.00206, -0.00219, 0.00219, 0.137),
    11: (1.39e-05, -3.07e-06, 0, 8.68e-05, 0, 7.84e-05, 0.00138, -3.77e-05, 0, 0.0312),
    12: (1.39e-05, 3.07e-06, 0, 8.68e-05, 0, 7.84e-05, 0.00138, 3.77e-05, 0, 0.0312),
    13: (1.37e-05, -1.09e-06, 1.92e-06, 5.43e-05, -2.12e-07, 4.79e-05, 0.000627, -8.74e-05, 0.00011, 0.0865),
    14: (1.36e-05, 1.09e-06, 9.59e-07, 5.42e-05, 1.25e-07, 4.79e-05, 0.000627, 8.74e-05, 0.00011, 0.0865),
    15: (0.000279, 8.48e-05, 1.07e-06, 4.21e-05, 1.55e-06, 0.00309, -0.00206, -0.00219, -6.3e-05, 0.137),
    16: (8.91e-05, -5.92e-05, 1.98e-06, 0.000108, -1.09e-07, 0.000184, -0.00206, 0.00219, -6.3e-05, 0.137),
    17: (4.12e-05, -5.16e-06, 5.31e-06, 5.91e-05, -1.42e-06, 3.7e-05, 0.000958, -0.00017, 0.00017, 0.0374),
    18: (4.11e-05, 5.09e-06, 5.31e-06, 5.91e-05, 1.39e-06, 3.69e-05, 0.000958, 0.000168, 0.000175, 0.0374),
}

# Unit vectors of the leg segments at q = 0, from the zero-pose geometry (reference notes §3.2).
THIGH_M = (-0.0145, 0.0, -0.075)   # hip pitch -> knee
SHANK_M = (0.0145, 0.0, -0.071)    # knee -> ankle pitch


def unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return tuple(x / n for x in v)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def frame(x_axis, z_axis):
    """Columns = the Khalil-Dombre x, y, z axes expressed in the URDF link frame (right-handed)."""
    x = unit(x_axis)
    z = unit(z_axis)
    y = cross(z, x)
    return [[x[i], y[i], z[i]] for i in range(3)]


EX, EY, EZ = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
NEG = lambda v: tuple(-c for c in v)  # noqa: E731

# Per link: (Table 2 row used, KD frame in the URDF link frame, inertia source). The KD frames were chosen
# so that each centre of mass lands inside that link's hardware (the reference URDF's collision boxes) and
# so that left is the mirror image of right; README.md gives the reasoning row by row.
#   'table' = the row's own inertia (parallel-axis shifted); 'box' = a uniform box of the row's mass with the
#   listed size, used where the row's inertia is not physical or not consistent with its mirror row.
HIP_BLOCK_BOX_M = (0.0721, 0.040, 0.051)   # reference URDF collision box of the 2-servo hip/ankle block
LINKS = {
    # The ankle block rows 15/16 are consistent mirror images; the hip block is the same assembly upside
    # down, so rows 9/10 (which disagree with each other) are replaced by rows 15/16 flipped in z.
    "r_hip_twist_link": (7, frame(EX, EZ), "table"),
    "l_hip_twist_link": (8, frame(EX, EZ), "table"),
    "r_hip_lateral_link": (15, frame(EX, EY), "box"),
    "l_hip_lateral_link": (16, frame(EX, NEG(EY)), "box"),
    "r_upper_leg_link": (11, frame(THIGH_M, EY), "table"),
    "l_upper_leg_link": (12, frame(THIGH_M, NEG(EY)), "table"),
    "r_lower_leg_link": (13, frame(SHANK_M, EY), "table"),
    "l_lower_leg_link": (14, frame(SHANK_M, NEG(EY)), "table"),
    "r_ankle_swing_link": (15, frame(EX, EY), "box"),
    "l_ankle_swing_link": (16, frame(EX, NEG(EY)), "box"),
    "r_ankle_lateral_link": (17, frame(NEG(EZ), EX), "table"),
    "l_ankle_lateral_link": (18, frame(NEG(EZ), EX), "table"),
}
# Rows whose first moment is flipped in z after mapping (the hip block is the ankle block upside down).
FLIP_Z = {"r_hip_lateral_link", "l_hip_lateral_link"}

# Arms: Table 2 row 0 lumps torso, head and arms; the arm links get the two AX-12A each arm carries plus an
# estimated forearm, and the torso keeps the rest of row 0 (README "Upper body"). Each body sits at the
# centre of the matching reference-URDF collision box, re-posed from that URDF's T-pose to arms hanging.
# Right arm, link frame (origin at the joint): (mass_kg, com_m, box size for a uniform-box inertia).
AX12A_CASE_M = (0.032, 0.040, 0.050)   # AX-12A case 32 x 50 x 40 mm, long side along the hanging arm
FOREARM_MASS_KG = 0.020                # hand plate and frames, no servo: an estimate, not a measurement
ARM_BODIES = {
    "shoulder_swing_link": (AX12A_MASS_KG, (0.0, -0.0375, -0.006), AX12A_CASE_M),  # ID3/4 body
    "upper_arm_link": (AX12A_MASS_KG, (0.0, 0.0, -0.0555), AX12A_CASE_M),           # ID5/6 body
    "lower_arm_link": (FOREARM_MASS_KG, (0.0, 0.0, -0.035), (0.033, 0.044, 0.075)),
}


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def box_inertia(mass_kg, size_m):
    x, y, z = size_m
    return [[mass_kg * (y * y + z * z) / 12, 0, 0], [0, mass_kg * (x * x + z * z) / 12, 0],
            [0, 0, mass_kg * (x * x + y * y) / 12]]


def com_inertia_from_origin(i_origin, mass_kg, com_m):
    """Parallel-axis theorem: inertia about the COM from the inertia about the frame origin."""
    c2 = sum(c * c for c in com_m)
    return [[i_origin[i][j] - mass_kg * ((c2 if i == j else 0.0) - com_m[i] * com_m[j]) for j in range(3)]
            for i in range(3)]


def is_physical(inertia):
    """Positive definite with the triangle inequality on the principal moments (a real rigid body)."""
    a, b, c = inertia[0][0], inertia[1][1], inertia[2][2]
    d1 = a
    d2 = a * b - inertia[0][1] ** 2
    d3 = (a * (b * c - inertia[1][2] ** 2) - inertia[0][1] * (inertia[0][1] * c - inertia[1][2] * inertia[0][2])
          + inertia[0][2] * (inertia[0][1] * inertia[1][2] - b * inertia[0][2]))
    return d1 > 0 and d2 > 0 and d3 > 0 and a + b >= c and b + c >= a and a + c >= b


def table_tensor(row):
    ixx, ixy, ixz, iyy, iyz, izz = TABLE2[row][:6]
    return [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]


def derive():
    """Returns {link: (mass_kg, com_m, inertia_about_com)} for every massive link."""
    out = {}
    for link, (row, r_kd, source) in LINKS.items():
        mass_kg = TABLE2[row][9]
        first_moment = TABLE2[row][6:9]
        com = [sum(r_kd[i][k] * first_moment[k] for k in range(3)) / mass_kg for i in range(3)]
        if link in FLIP_Z:
            com[2] = -com[2]
        if source == "table":
            i_origin = matmul(matmul(r_kd, table_tensor(row)), transpose(r_kd))
            inertia = com_inertia_from_origin(i_origin, mass_kg, com)
        else:
            inertia = box_inertia(mass_kg, HIP_BLOCK_BOX_M)
        if not is_physical(inertia):
            sys.exit(f"derive_inertials.py: Table 2 row {row} gives a non-physical inertia for {link}")
        out[link] = (mass_kg, com, inertia)

    arm_mass_kg = 0.0
    arm_first_moment = [0.0, 0.0, 0.0]
    for side, mirror_sign in (("r", 1.0), ("l", -1.0)):
        for name, (mass_kg, com, box_m) in ARM_BODIES.items():
            # The tables are written for the right arm (y negative = outward); the left is its mirror image.
            com_side = [com[0], mirror_sign * com[1], com[2]]
            out[f"{side}_{name}"] = (mass_kg, com_side, box_inertia(mass_kg, box_m))
            arm_mass_kg += mass_kg
            arm_first_moment = [a + mass_kg * p for a, p in
                                zip(arm_first_moment, torso_position_of(side, name, com_side))]

    # Torso: row 0 minus the arm servos, plus the mass Table 2 lacks (see README), placed at row 0's COM.
    row0 = TABLE2[0]
    row0_mass_kg = row0[9]
    row0_com = [o + m / row0_mass_kg for o, m in zip(ROW0_ORIGIN_IN_TORSO_M, row0[6:9])]
    legs_mass_kg = sum(v[0] for k, v in out.items() if k in LINKS)
    missing_mass_kg = ROBOT_MASS_KG - row0_mass_kg - legs_mass_kg
    torso_mass_kg = row0_mass_kg - arm_mass_kg + missing_mass_kg
    torso_com = [(row0_mass_kg * c0 - a + missing_mass_kg * c0) / torso_mass_kg
                 for c0, a in zip(row0_com, arm_first_moment)]
    # Row 0's inertia about the row-0 COM, scaled by mass to carry the added electronics (same shape).
    i0_com = com_inertia_from_origin(table_tensor(0), row0_mass_kg, [m / row0_mass_kg for m in row0[6:9]])
    torso_inertia = [[v * torso_mass_kg / row0_mass_kg for v in r] for r in i0_com]
    if not is_physical(torso_inertia):
        sys.exit("derive_inertials.py: Table 2 row 0 gives a non-physical torso inertia")
    out["torso_link"] = (torso_mass_kg, torso_com, torso_inertia)
    return out, missing_mass_kg


# Table 2 does not say where its frame 0 sits; we put it on the mid-plane at the hip-yaw height (the base of
# both leg chains, joints 7/8), axes as the torso's. README "Upper body" gives the reasons.
ROW0_ORIGIN_IN_TORSO_M = (0.0, 0.0, -0.0655)

# Joint origins of the arm chain in the torso frame at q = 0 (must match the URDF), for the arm first moment.
SHOULDER_SWING_ORIGIN_M = (0.0, -0.032, 0.0)
SHOULDER_LATERAL_OFFSET_M = (0.0, -0.044, -0.014)
ELBOW_OFFSET_M = (0.0, 0.0, -0.0675)


def torso_position_of(side, name, com_link):
    sign = 1.0 if side == "r" else -1.0
    base = [SHOULDER_SWING_ORIGIN_M[0], sign * SHOULDER_SWING_ORIGIN_M[1], SHOULDER_SWING_ORIGIN_M[2]]
    offsets = {"shoulder_swing_link": (), "upper_arm_link": (SHOULDER_LATERAL_OFFSET_M,),
               "lower_arm_link": (SHOULDER_LATERAL_OFFSET_M, ELBOW_OFFSET_M)}[name]
    for o in offsets:
        base = [base[0] + o[0], base[1] + sign * o[1], base[2] + o[2]]
    return [b + c for b, c in zip(base, com_link)]


def fmt(x):
    return f"{x:.6g}" if abs(x) >= 1e-12 else "0"


def main():
    links, missing_mass_kg = derive()
    total_kg = sum(v[0] for v in links.values())
    for link in sorted(links):
        mass_kg, com, i = links[link]
        print(f"<!-- {link} -->")
        print(f'<inertial><origin xyz="{fmt(com[0])} {fmt(com[1])} {fmt(com[2])}" rpy="0 0 0"/>'
              f'<mass value="{fmt(mass_kg)}"/>')
        print(f'  <inertia ixx="{fmt(i[0][0])}" ixy="{fmt(i[0][1])}" ixz="{fmt(i[0][2])}" '
              f'iyy="{fmt(i[1][1])}" iyz="{fmt(i[1][2])}" izz="{fmt(i[2][2])}"/></inertial>')
    print(f"<!-- mass Table 2 lacks, added to the torso: {missing_mass_kg:.4f} kg; total {total_kg:.4f} kg -->")


if __name__ == "__main__":
    main()
