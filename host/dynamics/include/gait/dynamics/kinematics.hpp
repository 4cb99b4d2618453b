// Forward kinematics, frame placements, frame Jacobians and frame bias accelerations (J-dot times v).
// "World-aligned" quantities of a frame are taken at the frame's origin and expressed in world axes: the
// velocity of a foot sole with respect to the ground, as in the paper's eqs (3)-(4).
#pragma once

#include <cassert>

#include "gait/dynamics/model.hpp"

namespace gait::dynamics {

/// Rotation of the base quaternion (x, y, z, w) stored at q[3..6]; the quaternion must be unit.
template <typename Scalar> Matrix3<Scalar> baseRotation(const VectorX<Scalar>& q) {
  const Eigen::Quaternion<Scalar> quat(q[6], q[3], q[4], q[5]);
  return quat.toRotationMatrix();
}

/// Body placements for configuration q (dim model.nq): data.liMi, data.oMi.
template <typename Scalar>
void forwardKinematics(const ModelTpl<Scalar>& model, DataTpl<Scalar>& data, const VectorX<Scalar>& q) {
  assert(q.size() == model.nq && "q has the wrong size");
  data.liMi[0] = SE3Tpl<Scalar>(baseRotation(q), q.template head<3>());
  data.oMi[0] = data.liMi[0];
  for (std::size_t i = 1; i < model.bodies.size(); ++i) {
    const BodyTpl<Scalar>& body = model.bodies[i];
    data.liMi[i] = jointLocalPlacement(body, q[body.idx_q]);
    withRotationKind(body.rotation_kind, [&](auto kind) {
      data.oMi[i] = data.oMi[body.parent].template compose<decltype(kind)::value>(data.liMi[i]);
    });
  }
}

namespace detail {
/// One body's step of the forward motion pass: its velocity and acceleration (body frame) from its
/// parent's, across its revolute joint at rate qd and acceleration qdd. K: the kind of the body's
/// placement rotation (withRotationKind).
template <RotationKind K, typename Scalar>
GAIT_DYNAMICS_INLINE void jointMotionStep(const ModelTpl<Scalar>& model, DataTpl<Scalar>& data, std::size_t i,
                                          const Scalar& qd, const Scalar& qdd) {
  const BodyTpl<Scalar>& body = model.bodies[i];
  data.v[i] = data.liMi[i].template actInvMotion<K>(data.v[body.parent]);
  addJointMotion<K>(data.v[i], body.axis, qd);
  data.a[i] = data.liMi[i].template actInvMotion<K>(data.a[body.parent]) + crossJointMotion<K>(data.v[i], body.axis, qd);
  addJointMotion<K>(data.a[i], body.axis, qdd);
}
}  // namespace detail

/// Body velocities data.v and body accelerations data.a (no gravity) for (v, a), on the placements
/// already in data (a forwardKinematics of q before).
template <typename Scalar>
void motionPass(const ModelTpl<Scalar>& model, DataTpl<Scalar>& data, const VectorX<Scalar>& v,
                const VectorX<Scalar>& a) {
  assert(v.size() == model.nv && a.size() == model.nv && "v or a has the wrong size");
  data.v[0] = v.template head<6>();
  data.a[0] = a.template head<6>();
  for (std::size_t i = 1; i < model.bodies.size(); ++i) {
    const BodyTpl<Scalar>& body = model.bodies[i];
    withRotationKind(body.rotation_kind, [&](auto kind) {
      detail::jointMotionStep<decltype(kind)::value>(model, data, i, v[body.idx_v], a[body.idx_v]);
    });
  }
}

/// Placements, body velocities data.v and body accelerations data.a (no gravity) for (q, v, a).
template <typename Scalar>
void forwardKinematics(const ModelTpl<Scalar>& model, DataTpl<Scalar>& data, const VectorX<Scalar>& q,
                       const VectorX<Scalar>& v, const VectorX<Scalar>& a) {
  forwardKinematics(model, data, q);
  motionPass(model, data, v, a);
}

/// Frame placements data.oMf from the body placements of the last forwardKinematics.
template <typename Scalar> void updateFramePlacements(const ModelTpl<Scalar>& model, DataTpl<Scalar>& data) {
  for (std::size_t k = 0; k < model.frames.size(); ++k)
    data.oMf[k] = data.oMi[model.frames[k].body] * model.frames[k].placement;
}

/// Placement of one frame in the world from the body placements of the last forwardKinematics.
template <typename Scalar>
SE3Tpl<Scalar> framePlacement(const ModelTpl<Scalar>& model, const DataTpl<Scalar>& data, int frame) {
  return data.oMi[model.frames[frame].body] * model.frames[frame].placement;
}

/// World-aligned Jacobian of a frame (6 x nv, [linear; angular] of the frame origin) at the placements of
/// the last forwardKinematics, written into J (which must be 6 x model.nv).
template <typename Scalar, typename Derived>
void frameJacobianWorldAligned(const ModelTpl<Scalar>& model, const DataTpl<Scalar>& data, int frame,
                               const Eigen::MatrixBase<Derived>& J_out) {
  Eigen::MatrixBase<Derived>& J = const_cast<Eigen::MatrixBase<Derived>&>(J_out);
  assert(J.rows() == 6 && J.cols() == model.nv && "J must be 6 x nv");
  J.setZero();
  const Vector3<Scalar> p_frame = framePlacement(model, data, frame).translation;
  for (int i = model.frames[frame].body; i > 0; i = model.bodies[i].parent) {
    const Vector3<Scalar> axis_world = data.oMi[i].rotation * model.bodies[i].axis;
    const int col = model.bodies[i].idx_v;
    J.template block<3, 1>(0, col) = axis_world.cross(p_frame - data.oMi[i].translation);
    J.template block<3, 1>(3, col) = axis_world;
  }
  // Base twist [v; w] in the base frame moves the frame origin by R v + (R w) x (p_frame - p_base).
  const Matrix3<Scalar>& base_rotation = data.oMi[0].rotation;
  J.template block<3, 3>(0, 0) = base_rotation;
  J.template block<3, 3>(0, 3).noalias() = -skew(Vector3<Scalar>(p_frame - data.oMi[0].translation)) * base_rotation;
  J.template block<3, 3>(3, 0).setZero();
  J.template block<3, 3>(3, 3) = base_rotation;
}

/// World-aligned velocity [linear; angular] of a frame origin, after forwardKinematics(q, v, a).
template <typename Scalar>
Vector6<Scalar> frameVelocityWorldAligned(const ModelTpl<Scalar>& model, const DataTpl<Scalar>& data, int frame) {
  const FrameTpl<Scalar>& fr = model.frames[frame];
  const Vector6<Scalar> v_frame = fr.placement.actInvMotion(data.v[fr.body]);
  const Matrix3<Scalar> rotation = data.oMi[fr.body].rotation * fr.placement.rotation;
  Vector6<Scalar> r;
  r.template head<3>() = rotation * v_frame.template head<3>();
  r.template tail<3>() = rotation * v_frame.template tail<3>();
  return r;
}

/// World-aligned classical acceleration [linear; angular] of a frame origin after forwardKinematics(q, v, a).
/// With a = 0 this is the bias J-dot(q, v) v of the frame (R17 of the paper, eq 6).
template <typename Scalar>
Vector6<Scalar> frameClassicalAccelerationWorldAligned(const ModelTpl<Scalar>& model, const DataTpl<Scalar>& data,
                                                       int frame) {
  const FrameTpl<Scalar>& fr = model.frames[frame];
  const Vector6<Scalar> v_frame = fr.placement.actInvMotion(data.v[fr.body]);
  const Vector6<Scalar> a_frame = fr.placement.actInvMotion(data.a[fr.body]);
  const Matrix3<Scalar> rotation = data.oMi[fr.body].rotation * fr.placement.rotation;
  // Spatial to classical: the origin's acceleration adds w x v.
  const Vector3<Scalar> linear = a_frame.template head<3>() + v_frame.template tail<3>().cross(v_frame.template head<3>());
  Vector6<Scalar> r;
  r.template head<3>() = rotation * linear;
  r.template tail<3>() = rotation * a_frame.template tail<3>();
  return r;
}

}  // namespace gait::dynamics
