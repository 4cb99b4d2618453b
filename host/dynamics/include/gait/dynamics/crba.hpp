// Composite rigid-body algorithm: the joint-space inertia matrix A(q) of the paper's eq (1).
#pragma once

#include <cassert>

#include "gait/dynamics/kinematics.hpp"

namespace gait::dynamics {

/// \param[in] q configuration (dim model.nq).
/// \return A(q), symmetric nv x nv, stored in data.M (both triangles filled). Updates data.Ycrb and the
///         joints' data.liMi; not data.oMi: A(q) is in the base frame, so the base pose does not enter.
template <typename Scalar>
const MatrixX<Scalar>& crba(const ModelTpl<Scalar>& model, DataTpl<Scalar>& data, const VectorX<Scalar>& q) {
  assert(q.size() == model.nq && "q has the wrong size");
  const int n = static_cast<int>(model.bodies.size());
  for (int i = 1; i < n; ++i) data.liMi[i] = jointLocalPlacement(model.bodies[i], q[model.bodies[i].idx_q]);
  for (int i = 0; i < n; ++i) data.Ycrb[i] = model.bodies[i].inertia;
  // Subtree inertias, leaves first, each expressed in its own body frame.
  for (int i = n - 1; i > 0; --i) {
    InertiaTpl<Scalar>& parent = data.Ycrb[model.bodies[i].parent];
    withRotationKind(model.bodies[i].rotation_kind, [&](auto kind) {
      parent = parent + data.Ycrb[i].template transformed<decltype(kind)::value>(data.liMi[i]);
    });
  }
  data.M.setZero();
  for (int i = n - 1; i > 0; --i) {
    // F: the force the subtree of i needs per unit rate of joint i, carried down to the root.
    const BodyTpl<Scalar>& body = model.bodies[i];
    Vector6<Scalar> unit_rate;
    unit_rate << Scalar(0), Scalar(0), Scalar(0), body.axis;
    Vector6<Scalar> force = data.Ycrb[i] * unit_rate;
    data.M(body.idx_v, body.idx_v) = body.axis.dot(force.template tail<3>());
    int j = i;
    const auto carry_to_parent = [&](int child) {
      withRotationKind(model.bodies[child].rotation_kind, [&](auto kind) {
        force = data.liMi[child].template actForce<decltype(kind)::value>(force);
      });
    };
    while (model.bodies[j].parent > 0) {
      carry_to_parent(j);
      j = model.bodies[j].parent;
      const int col = model.bodies[j].idx_v;
      data.M(col, body.idx_v) = model.bodies[j].axis.dot(force.template tail<3>());
      data.M(body.idx_v, col) = data.M(col, body.idx_v);
    }
    carry_to_parent(j);  // into the base frame
    data.M.template block<6, 1>(0, body.idx_v) = force;
    data.M.template block<1, 6>(body.idx_v, 0) = force.transpose();
  }
  data.M.template topLeftCorner<6, 6>() = data.Ycrb[0].matrix();
  return data.M;
}

}  // namespace gait::dynamics
