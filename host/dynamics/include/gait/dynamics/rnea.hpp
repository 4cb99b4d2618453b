// Recursive Newton-Euler: the generalized forces A(q) a + H(q, v) of the paper's eq (1), gravity included.
// For the floating base the first 6 entries are the wrench the base would need, in the base frame.
#pragma once

#include <cassert>

#include "gait/dynamics/kinematics.hpp"

namespace gait::dynamics {

namespace detail {

/// The Newton-Euler passes on the body placements already in data.liMi (data.liMi[0] = the base pose).
template <typename Scalar>
const VectorX<Scalar>& rneaFromPlacements(const ModelTpl<Scalar>& model, DataTpl<Scalar>& data, const VectorX<Scalar>& v,
                                          const VectorX<Scalar>& a) {
  // Forward pass: velocities and accelerations; gravity enters as an upward acceleration of the base.
  data.v[0] = v.template head<6>();
  data.a[0] = a.template head<6>();
  data.a[0].template head<3>().noalias() -= data.liMi[0].rotation.transpose() * model.gravity_m_s2;
  data.f[0] = model.bodies[0].inertia * data.a[0] + forceCross(data.v[0], Vector6<Scalar>(model.bodies[0].inertia * data.v[0]));
  const std::size_t n = model.bodies.size();
  // The motion pass of kinematics.hpp (motionPass), fused with the forces so that RNEA walks the tree once.
  for (std::size_t i = 1; i < n; ++i) {
    const BodyTpl<Scalar>& body = model.bodies[i];
    withRotationKind(body.rotation_kind, [&](auto kind) {
      jointMotionStep<decltype(kind)::value>(model, data, i, v[body.idx_v], a[body.idx_v]);
    });
    data.f[i] = body.inertia * data.a[i] + forceCross(data.v[i], Vector6<Scalar>(body.inertia * data.v[i]));
  }
  // Backward pass: each joint takes its subtree's force; the joint torque is its axis component.
  for (std::size_t i = n - 1; i > 0; --i) {
    const BodyTpl<Scalar>& body = model.bodies[i];
    data.tau[body.idx_v] = body.axis.dot(data.f[i].template tail<3>());
    withRotationKind(body.rotation_kind, [&](auto kind) {
      data.f[body.parent] += data.liMi[i].template actForce<decltype(kind)::value>(data.f[i]);
    });
  }
  data.tau.template head<6>() = data.f[0];
  return data.tau;
}

}  // namespace detail

/// \param[in] q configuration (dim model.nq), v velocity (dim model.nv), a acceleration (dim model.nv).
/// \return A(q) a + H(q, v), stored in data.tau. Updates data.liMi, data.v, data.a (gravity included) and
///         data.f; not data.oMi.
template <typename Scalar>
const VectorX<Scalar>& rnea(const ModelTpl<Scalar>& model, DataTpl<Scalar>& data, const VectorX<Scalar>& q,
                            const VectorX<Scalar>& v, const VectorX<Scalar>& a) {
  assert(q.size() == model.nq && v.size() == model.nv && a.size() == model.nv && "q, v or a has the wrong size");
  data.liMi[0] = SE3Tpl<Scalar>(baseRotation(q), q.template head<3>());
  for (std::size_t i = 1; i < model.bodies.size(); ++i)
    data.liMi[i] = jointLocalPlacement(model.bodies[i], q[model.bodies[i].idx_q]);
  return detail::rneaFromPlacements(model, data, v, a);
}

}  // namespace gait::dynamics
