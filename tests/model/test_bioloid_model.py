#!/usr/bin/env python3
"""Checks of models/bioloid_typea: the URDF's mass properties and geometry, and servo_map.csv.

Standard library only, so it runs before any virtual environment exists. Run directly or through ctest:
    python3 tests/model/test_bioloid_model.py [-v]      (BIOLOID_MODEL_DIR overrides the model folder)
"""
import csv
import math
import os
import sys
import unittest
import xml.etree.ElementTree as ET

MODEL_DIR = os.path.abspath(os.environ.get("BIOLOID_MODEL_DIR",
                                           os.path.join(os.path.dirname(__file__), "..", "..", "models", "bioloid_typea")))
sys.path.insert(0, MODEL_DIR)
import derive_inertials  # noqa: E402  (the documented Table 2 mapping, beside the URDF)

URDF_PATH = os.path.join(MODEL_DIR, "bioloid_typea.urdf")
SERVO_MAP_PATH = os.path.join(MODEL_DIR, "servo_map.csv")

# The robot's specified mass (paper §2) and the tolerance of the URDF's 6-significant-digit numbers.
ROBOT_MASS_KG = 1.95
PRINTED_REL_TOL = 1e-5
LENGTH_TOL_M = 1e-9

# AX-12A position encoding: 1024 units over 300 degrees, centre 512 (ROBOTIS e-manual).
SERVO_MIN_UNITS, SERVO_MAX_UNITS, SERVO_CENTRE_UNITS = 0, 1023, 512
UNITS_PER_RAD = 1023 / math.radians(300)
AX12A_STALL_TORQUE_NM = 1.5

# Zero-pose points in the torso frame, reference notes §3.2 (right side; the left is the mirror image).
ZERO_POSE_POINTS_M = {
    "r_hip_twist_link": (0.0, -0.0385, -0.0655),
    "r_hip_lateral_link": (0.0, -0.0385, -0.1155),
    "r_upper_leg_link": (0.0, -0.0385, -0.1155),
    "r_lower_leg_link": (-0.0145, -0.0385, -0.1905),
    "r_ankle_swing_link": (0.0, -0.0385, -0.2615),
    "r_ankle_lateral_link": (0.0, -0.0385, -0.2615),
    "r_sole_link": (0.0, -0.0385, -0.2937),
}
# Foot plate seen from above (reference notes §3.2): 101 mm long, 61 mm wide.
FOOT_LENGTH_M, FOOT_WIDTH_M = 0.101, 0.061

# Stock RoboPlus 'Init' pose of the Premium Type A, IDs 1..18 (tician/opencm-1.5 bio_prm_legs_soccertypea_en.mtn,
# quoted in the reference notes cm530-and-dynamixel.md §4.1): a crouch, knees well bent.
INIT_POSE_UNITS = (235, 788, 279, 744, 462, 561, 358, 666, 507, 516, 301, 722, 170, 853, 687, 336, 507, 516)
# Smallest knee flexion that makes the Init pose a crouch rather than a straight leg.
INIT_MIN_KNEE_FLEXION_RAD = math.radians(45)
# Left/right asymmetry the stock pose tolerates (servo trim), in servo units.
INIT_MIRROR_TOL_UNITS = 10


def load_urdf():
    return ET.parse(URDF_PATH).getroot()


def load_servo_map():
    with open(SERVO_MAP_PATH, newline="") as f:
        rows = list(csv.DictReader(line for line in f if not line.lstrip().startswith("#")))
    return rows


def revolute_joints(root):
    return {j.get("name"): j for j in root.findall("joint") if j.get("type") == "revolute"}


def vec(text):
    return tuple(float(x) for x in text.split())


def zero_pose_positions(root):
    """Link-frame origins at q = 0. Every joint has rpy = 0 (checked below), so origins simply add up."""
    parent_of = {j.find("child").get("link"): j for j in root.findall("joint")}
    cache = {}

    def position(link):
        if link not in cache:
            j = parent_of.get(link)
            if j is None:
                cache[link] = (0.0, 0.0, 0.0)
            else:
                p = position(j.find("parent").get("link"))
                o = vec(j.find("origin").get("xyz"))
                cache[link] = tuple(a + b for a, b in zip(p, o))
        return cache[link]

    return {link.get("name"): position(link.get("name")) for link in root.findall("link")}


def mirror(p):
    return (p[0], -p[1], p[2])


class UrdfMassProperties(unittest.TestCase):
    def setUp(self):
        self.root = load_urdf()

    # Protects the documented total: Table 2 plus the added electronics mass is the robot's 1.95 kg.
    def test_total_mass_is_the_robot_specification(self):
        total_kg = sum(float(i.find("mass").get("value")) for i in self.root.iter("inertial"))
        self.assertAlmostEqual(total_kg, ROBOT_MASS_KG, delta=ROBOT_MASS_KG * PRINTED_REL_TOL)

    # Protects provenance: every <inertial> is exactly what derive_inertials.py derives from Table 2.
    def test_inertials_match_their_derivation(self):
        derived, _ = derive_inertials.derive()
        links = {l.get("name"): l for l in self.root.findall("link")}
        massive = {name for name, l in links.items() if l.find("inertial") is not None}
        self.assertEqual(massive, set(derived))
        for name, (mass_kg, com_m, inertia) in derived.items():
            inertial = links[name].find("inertial")
            self.assertAlmostEqual(float(inertial.find("mass").get("value")), mass_kg, delta=mass_kg * PRINTED_REL_TOL)
            for got, want in zip(vec(inertial.find("origin").get("xyz")), com_m):
                self.assertAlmostEqual(got, want, delta=abs(want) * PRINTED_REL_TOL + LENGTH_TOL_M, msg=name)
            tensor = inertial.find("inertia")
            for key, (r, c) in (("ixx", (0, 0)), ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyy", (1, 1)), ("iyz", (1, 2)),
                                ("izz", (2, 2))):
                want = inertia[r][c]
                self.assertAlmostEqual(float(tensor.get(key)), want, delta=abs(want) * PRINTED_REL_TOL + 1e-15,
                                       msg=f"{name} {key}")

    # Protects physical realism: each link inertia is positive definite and obeys the triangle inequality.
    def test_every_inertia_is_physical(self):
        for link in self.root.findall("link"):
            inertial = link.find("inertial")
            if inertial is None:
                continue
            t = inertial.find("inertia")
            i = [[float(t.get("ixx")), float(t.get("ixy")), float(t.get("ixz"))],
                 [float(t.get("ixy")), float(t.get("iyy")), float(t.get("iyz"))],
                 [float(t.get("ixz")), float(t.get("iyz")), float(t.get("izz"))]]
            self.assertTrue(derive_inertials.is_physical(i), link.get("name"))

    # Protects the paper's actuator bound: every joint is limited to the AX-12A's stall torque.
    def test_effort_limit_is_ax12a_stall_torque(self):
        for name, j in revolute_joints(self.root).items():
            self.assertEqual(float(j.find("limit").get("effort")), AX12A_STALL_TORQUE_NM, name)


class UrdfGeometry(unittest.TestCase):
    def setUp(self):
        self.root = load_urdf()
        self.positions = zero_pose_positions(self.root)

    # Protects the frame convention the zero-pose FK below relies on: joint frames parallel to the torso.
    def test_every_joint_frame_is_torso_aligned(self):
        for j in self.root.findall("joint"):
            self.assertEqual(vec(j.find("origin").get("rpy")), (0.0, 0.0, 0.0), j.get("name"))

    # Protects the kinematics: the zero pose reproduces the reference notes' §3.2 table on both sides.
    def test_zero_pose_matches_reference_table(self):
        for link, want in ZERO_POSE_POINTS_M.items():
            for side_link, side_want in ((link, want), ("l_" + link[2:], mirror(want))):
                for got, w in zip(self.positions[side_link], side_want):
                    self.assertAlmostEqual(got, w, delta=LENGTH_TOL_M, msg=side_link)

    # Protects the documented sign convention: pitch axes +y both sides, roll/yaw axes mirrored.
    def test_axes_follow_the_mirror_symmetric_convention(self):
        joints = revolute_joints(self.root)
        for name, j in joints.items():
            if not name.startswith("r_"):
                continue
            right = vec(j.find("axis").get("xyz"))
            left = vec(joints["l_" + name[2:]].find("axis").get("xyz"))
            self.assertEqual(left, (-right[0], right[1], -right[2]), name)

    # Protects the contact geometry: each sole frame is the bottom centre of a 101 x 61 mm foot box.
    def test_sole_frame_is_bottom_centre_of_foot_box(self):
        links = {l.get("name"): l for l in self.root.findall("link")}
        for side in ("r", "l"):
            box = links[f"{side}_foot_link"].find("collision")
            size = vec(box.find("geometry/box").get("size"))
            centre = [a + b for a, b in zip(self.positions[f"{side}_foot_link"], vec(box.find("origin").get("xyz")))]
            self.assertEqual(size[:2], (FOOT_LENGTH_M, FOOT_WIDTH_M))
            sole = self.positions[f"{side}_sole_link"]
            self.assertAlmostEqual(sole[0], centre[0], delta=LENGTH_TOL_M)
            self.assertAlmostEqual(sole[1], centre[1], delta=LENGTH_TOL_M)
            self.assertAlmostEqual(sole[2], centre[2] - size[2] / 2, delta=LENGTH_TOL_M)


class ServoMap(unittest.TestCase):
    def setUp(self):
        self.rows = load_servo_map()
        self.joints = revolute_joints(load_urdf())

    # Protects the bus wiring: IDs 1..18 each appear exactly once.
    def test_ids_1_to_18_each_once(self):
        self.assertEqual(sorted(int(r["dxl_id"]) for r in self.rows), list(range(1, 19)))

    # Protects the name contract with the URDF: every revolute joint is mapped once, and only those.
    def test_names_are_exactly_the_urdf_revolute_joints(self):
        names = [r["urdf_joint"] for r in self.rows]
        self.assertEqual(len(names), len(set(names)))
        self.assertEqual(set(names), set(self.joints))

    # Protects the ROBOTIS convention (odd = right, even = left) and the mirror mounting (opposite directions).
    def test_odd_right_even_left_and_mirrored_directions(self):
        by_name = {r["urdf_joint"]: r for r in self.rows}
        for name, r in by_name.items():
            self.assertIn(int(r["direction"]), (-1, 1), name)
            self.assertEqual(name.startswith("r_"), int(r["dxl_id"]) % 2 == 1, name)
            if name.startswith("r_"):
                left = by_name["l_" + name[2:]]
                self.assertEqual(int(left["dxl_id"]), int(r["dxl_id"]) + 1, name)
                self.assertEqual(int(left["direction"]), -int(r["direction"]), name)

    # Protects the servo travel: each URDF joint range maps inside the AX-12A's 0..1023 units.
    def test_joint_limits_fit_inside_servo_travel(self):
        for r in self.rows:
            limit = self.joints[r["urdf_joint"]].find("limit")
            for q_rad in (float(limit.get("lower")), float(limit.get("upper"))):
                units = SERVO_CENTRE_UNITS + int(r["direction"]) * q_rad * UNITS_PER_RAD + int(r["zero_offset_units"])
                self.assertGreaterEqual(units, SERVO_MIN_UNITS - 0.5, r["urdf_joint"])
                self.assertLessEqual(units, SERVO_MAX_UNITS + 0.5, r["urdf_joint"])

    # Protects the pitch directions: the stock Init crouch maps to hip flexion, knee flexion, ankle dorsiflexion.
    def test_stock_init_pose_maps_to_a_symmetric_crouch(self):
        q = {}
        for r in self.rows:
            units = INIT_POSE_UNITS[int(r["dxl_id"]) - 1]
            q[r["urdf_joint"]] = (units - SERVO_CENTRE_UNITS - int(r["zero_offset_units"])) / (
                int(r["direction"]) * UNITS_PER_RAD)
        for side in ("r", "l"):
            self.assertGreater(q[f"{side}_knee_joint"], INIT_MIN_KNEE_FLEXION_RAD)
            self.assertLess(q[f"{side}_hip_swing_joint"], 0.0)      # negative hip pitch = thigh forward
            self.assertLess(q[f"{side}_ankle_swing_joint"], 0.0)    # negative ankle pitch = toes up
            self.assertAlmostEqual(q[f"{side}_hip_twist_joint"], 0.0, delta=1.0 / UNITS_PER_RAD)  # feet straight
        for name in q:
            if name.startswith("r_"):
                self.assertAlmostEqual(q[name], q["l_" + name[2:]], delta=INIT_MIRROR_TOL_UNITS / UNITS_PER_RAD,
                                       msg=name)


if __name__ == "__main__":
    unittest.main()
