// Centre of mass of the whole robot and its Jacobian, in the world frame.
#pragma once

#include <cassert>

#include "gait/dynamics/kinematics.hpp"

namespace gait::dynamics {

/// Centre of mass in the world for configuration q, stored in data.com_m. Also fills the subtree masses
/// and first moments that centerOfMassJacobian uses.
template <typename Scalar>
const Vector3<Scalar>& centerOfMass(const ModelTpl<Scalar>& model, DataTpl<Scalar>& data, const VectorX<Scalar>& q) {
  forwardKinematics(model, data, q);
  const int n = static_cast<int>(model.bodies.size());
  for (int i = 0; i < n; ++i) {
    const InertiaTpl<Scalar>& inertia = model.bodies[i].inertia;
    data.subtree_mass_kg[i] = inertia.mass_kg;
    data.subtree_first_moment_kg_m[i] = inertia.mass_kg * data.oMi[i].act(inertia.com_m);
  }
  for (int i = n - 1; i > 0; --i) {
    const int parent = model.bodies[i].parent;
    data.subtree_mass_kg[parent] += data.subtree_mass_kg[i];
    data.subtree_first_moment_kg_m[parent] += data.subtree_first_moment_kg_m[i];
  }
  data.com_m = data.subtree_first_moment_kg_m[0] / data.subtree_mass_kg[0];
  return data.com_m;
}

/// The centre of mass (m) and its velocity (m/s) in the world, from the placements data.oMi and the body
/// velocities data.v (body frame, linear part first) that a dynamics pass left: no kinematics of its own,
/// so it costs one sum over the bodies after contactInverseDynamics.
template <typename Scalar>
void centerOfMassState(const ModelTpl<Scalar>& model, const DataTpl<Scalar>& data, Vector3<Scalar>& com_m,
                       Vector3<Scalar>& com_velocity_m_s) {
  Scalar mass_kg(0);
  Vector3<Scalar> moment = Vector3<Scalar>::Zero(), momentum = Vector3<Scalar>::Zero();
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    const InertiaTpl<Scalar>& inertia = model.bodies[i].inertia;
    const Vector6<Scalar>& v = data.v[i];
    mass_kg += inertia.mass_kg;
    moment += inertia.mass_kg * data.oMi[i].act(inertia.com_m);
    const Vector3<Scalar> point_velocity = v.template head<3>() + cross(Vector3<Scalar>(v.template tail<3>()), inertia.com_m);
    momentum += inertia.mass_kg * (data.oMi[i].rotation * point_velocity);
  }
  com_m = moment / mass_kg;
  com_velocity_m_s = momentum / mass_kg;
}

/// World Jacobian of the centre of mass (3 x nv), stored in data.Jcom; data.com_m is updated too.
template <typename Scalar>
const Matrix3X<Scalar>& centerOfMassJacobian(const ModelTpl<Scalar>& model, DataTpl<Scalar>& data,
                                             const VectorX<Scalar>& q) {
  centerOfMass(model, data, q);
  const Scalar total_mass_kg = data.subtree_mass_kg[0];
  for (std::size_t i = 1; i < model.bodies.size(); ++i) {
    // Joint i swings its subtree's mass centre about its axis.
    const Vector3<Scalar> axis_world = data.oMi[i].rotation * model.bodies[i].axis;
    const Vector3<Scalar> subtree_com = data.subtree_first_moment_kg_m[i] / data.subtree_mass_kg[i];
    data.Jcom.col(model.bodies[i].idx_v) =
        (data.subtree_mass_kg[i] / total_mass_kg) * axis_world.cross(subtree_com - data.oMi[i].translation);
  }
  const Matrix3<Scalar>& base_rotation = data.oMi[0].rotation;
  data.Jcom.template leftCols<3>() = base_rotation;
  data.Jcom.template middleCols<3>(3).noalias() =
      -skew(Vector3<Scalar>(data.com_m - data.oMi[0].translation)) * base_rotation;
  return data.Jcom;
}

}  // namespace gait::dynamics
