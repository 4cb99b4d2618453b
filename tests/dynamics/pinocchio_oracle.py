#!/usr/bin/env python3
"""Reference values from Pinocchio (PyPI `pin`) for the gait_dynamics tests.

Writes, for seeded random states of the given URDF with a free-flyer base, Pinocchio's RNEA torques, mass
matrix, sole Jacobians and bias accelerations, centre of mass and its Jacobian; and, for single support on
each foot, the contact-constrained inverse dynamics solved by an independent formulation: one linear system
in (base acceleration, joint torques, contact wrench) built from Pinocchio's M, h, J and Jdot*v.

Output format (text, read by test_dynamics_vs_pinocchio.cpp): a header line `joints <names...>` in
Pinocchio's joint order, then per case a line `case <k>` followed by lines `<key> <n> <v1> ... <vn>`.

Usage: pinocchio_oracle.py URDF OUT.txt
"""
import sys

import numpy as np
import pinocchio as pin

SEED = 20210531          # fixed so failures reproduce
CASES = 20
SOLES = ("r_sole_link", "l_sole_link")
BASE_SPREAD_M = 0.5      # random base position range
RATE_SPREAD = 2.0        # joint and base velocities, rad/s and m/s (normal std)
ACCEL_SPREAD = 10.0      # accelerations, rad/s^2 and m/s^2 (normal std)
STANCE_SOLE_XY_M = (0.12, -0.05)   # where the stance sole stands, to test a non-trivial placement
STANCE_SOLE_YAW_RAD = 0.3


def emit(out, key, array):
    values = np.asarray(array, dtype=float).ravel(order="C")
    out.write(f"{key} {values.size} " + " ".join(f"{x:.17g}" for x in values) + "\n")


def random_joints(model, rng):
    """Joint angles uniformly inside the URDF limits (pinocchio q layout, base left neutral)."""
    q = pin.neutral(model)
    lo, hi = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    q[7:] = lo + (hi - lo) * rng.random(model.nq - 7)
    return q


def contact_reference(model, data, q_joints, qd_joints, qdd_joints, stance):
    """Single-support ID by one 30x30 linear system: M a + h = S^T tau + J^T F and J a + Jdot v = 0."""
    fid = model.getFrameId(stance)
    nv, nj = model.nv, model.nv - 6
    stance_world = pin.SE3(pin.rpy.rpyToMatrix(0, 0, STANCE_SOLE_YAW_RAD),
                           np.array([STANCE_SOLE_XY_M[0], STANCE_SOLE_XY_M[1], 0.0]))
    q = pin.neutral(model)
    q[7:] = q_joints
    pin.framesForwardKinematics(model, data, q)
    base_world = stance_world * data.oMf[fid].inverse()
    q[:7] = pin.SE3ToXYZQUAT(base_world)
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
    v = np.zeros(nv)
    v[6:] = qd_joints
    v[:6] = -np.linalg.solve(J[:, :6], J[:, 6:] @ qd_joints)
    pin.forwardKinematics(model, data, q, v, np.zeros(nv))
    bias = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.nonLinearEffects(model, data, q, v)
    # Unknowns x = [a_u (6), tau (nj), F (6)].
    A = np.zeros((nv + 6, 6 + nj + 6))
    b = np.zeros(nv + 6)
    A[:nv, :6] = M[:, :6]
    A[6:nv, 6:6 + nj] = -np.eye(nj)
    A[:nv, 6 + nj:] = -J.T
    b[:nv] = -(M[:, 6:] @ qdd_joints + h)
    A[nv:, :6] = J[:, :6]
    b[nv:] = -(J[:, 6:] @ qdd_joints + bias)
    x = np.linalg.solve(A, b)
    wrench_at_sole = x[6 + nj:]
    p_sole = data.oMf[fid].translation
    wrench_world = np.concatenate([wrench_at_sole[:3], wrench_at_sole[3:] + np.cross(p_sole, wrench_at_sole[:3])])
    return {
        "base_translation": base_world.translation, "base_rotation": base_world.rotation,
        "base_velocity": v[:6], "base_acceleration": x[:6], "tau": x[6:6 + nj], "wrench_world": wrench_world,
        "stance_translation": stance_world.translation, "stance_rotation": stance_world.rotation,
    }


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: pinocchio_oracle.py URDF OUT.txt")
    urdf_path, out_path = sys.argv[1], sys.argv[2]
    model = pin.buildModelFromUrdf(urdf_path, pin.JointModelFreeFlyer())
    data = model.createData()
    rng = np.random.default_rng(SEED)
    with open(out_path, "w") as out:
        out.write("joints " + " ".join(model.names[2:]) + "\n")  # skip 'universe' and the free flyer
        out.write(f"total_mass 1 {pin.computeTotalMass(model):.17g}\n")
        for k in range(CASES):
            out.write(f"case {k}\n")
            q = random_joints(model, rng)
            q[:3] = BASE_SPREAD_M * (2 * rng.random(3) - 1)
            quat = rng.standard_normal(4)  # a uniformly random orientation, x y z w
            q[3:7] = quat / np.linalg.norm(quat)
            v = RATE_SPREAD * rng.standard_normal(model.nv)
            a = ACCEL_SPREAD * rng.standard_normal(model.nv)
            emit(out, "q", q)
            emit(out, "v", v)
            emit(out, "a", a)
            emit(out, "tau", pin.rnea(model, data, q, v, a))
            M = pin.crba(model, data, q)
            emit(out, "M", np.triu(M) + np.triu(M, 1).T)
            emit(out, "com", pin.centerOfMass(model, data, q))
            emit(out, "Jcom", pin.jacobianCenterOfMass(model, data, q))
            pin.computeJointJacobians(model, data, q)
            pin.framesForwardKinematics(model, data, q)
            for sole in SOLES:
                fid = model.getFrameId(sole)
                emit(out, f"{sole}.translation", data.oMf[fid].translation)
                emit(out, f"{sole}.rotation", data.oMf[fid].rotation)
                emit(out, f"{sole}.J", pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED))
            pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
            for sole in SOLES:
                fid = model.getFrameId(sole)
                emit(out, f"{sole}.Jdot_v",
                     pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector)
            for stance in SOLES:
                ref = contact_reference(model, data, q[7:], v[6:], a[6:], stance)
                for key, value in ref.items():
                    emit(out, f"contact.{stance}.{key}", value)


if __name__ == "__main__":
    main()
