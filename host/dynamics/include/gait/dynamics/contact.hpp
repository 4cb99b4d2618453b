// Contact-constrained inverse dynamics of a biped on flat ground (the paper's eqs 5-15): given the actuated
// joints' q_b, qd_b, qdd_b and the support mode, the stance feet are held fixed on the ground (z = 0), which
// fixes the floating base's pose, velocity and acceleration; the dynamics then give the joint torques and
// the ground reaction wrench on each foot, from which the ZMP and the friction ratio follow.
//
// Single support on foot s (eqs 6-11): J_s a + Jdot_s v = 0 gives the base acceleration (eq 9),
//   a_u = -J_su^-1 (J_sb qdd_b + Jdot_s v); the base rows of eq (5) give the wrench, F_s = J_su^-T (A a + H)_u,
//   and the joint rows the torques, tau = (A a + H)_b - J_sb^T F_s, which equals eq (11), M^T (A a + H).
//   Computed without forming J_s: a foot that neither moves nor accelerates is a fixed base, so one
//   Newton-Euler pass on the tree re-rooted at the stance foot gives all of it at once. Its forward pass
//   carries the (zero) foot motion up the stance leg to the torso, which is eq (9) solved joint by joint;
//   the force its backward pass leaves at the root is F_s, and the joint torques are those of eq (11).
// Double support: 12 constraints. The base pose follows the right sole; the base velocity and acceleration are
//   the least-squares solution of both feet's constraints, and a state whose left foot is off the ground or
//   moving is rejected. The wrench split is the one that minimises |tau|^2 subject to the base rows of
//   eq (5). If that split pulls on a foot (negative normal force), that foot is unloaded and the other carries
//   the whole wrench (the single-support solution on it).
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "gait/dynamics/kinematics.hpp"
#include "gait/dynamics/rnea.hpp"

namespace gait::dynamics {

enum class Support { kRight, kLeft, kDouble };

/// "right", "left", "double".
const char* supportName(Support support);
/// Parses "right", "left" or "double"; throws std::invalid_argument naming the bad value.
Support parseSupport(const std::string& text);

/// A model with the two sole (contact) frames identified. The actuated joints are bodies 1..n in model
/// order: q_b[k] is the joint of bodies[k + 1].
template <typename Scalar> struct BipedTpl {
  ModelTpl<Scalar> model;
  int right_sole = -1;  ///< frame index of the right sole (contact frame: bottom centre, z up)
  int left_sole = -1;

  int joint_count() const { return model.nv - 6; }
  template <typename NewScalar> BipedTpl<NewScalar> cast() const {
    return BipedTpl<NewScalar>{model.template cast<NewScalar>(), right_sole, left_sole};
  }
};
using Biped = BipedTpl<double>;

/// Tolerances for "this foot is on the ground and does not move".
struct ContactTolerances {
  double ground_height_m = 1e-3;          ///< |z| of a stance sole
  double ground_tilt_rad = 1e-2;          ///< angle between a stance sole's z axis and the vertical
  double foot_velocity = 1e-3;            ///< m/s and rad/s, norm of a stance sole's twist
  double foot_acceleration = 1e-2;        ///< m/s^2 and rad/s^2, norm of a stance sole's acceleration
  /// No check at all: for callers that hold the feet by constraints of their own (an optimiser's
  /// iterates may violate them on the way; a played trajectory may drift between its constraint points).
  static ContactTolerances unchecked() {
    const double any = std::numeric_limits<double>::infinity();
    return {any, any, any, any};
  }
};

/// Ground reaction on one foot.
template <typename Scalar> struct FootContactTpl {
  bool in_contact = false;  ///< false: swing foot (or unloaded in double support), wrench zero
  /// [force (N); moment (N m) about the world origin], world axes: what the ground does to the foot.
  Vector6<Scalar> wrench_world = Vector6<Scalar>::Zero();
  Scalar normal_force_n = Scalar(0);
  /// |tangential force| / normal force; 0 without contact, +infinity if the normal force is not positive.
  Scalar friction_ratio = Scalar(0);
  /// Centre of pressure on the ground (z = 0); NaN unless the normal force is positive.
  Vector3<Scalar> cop_world_m = Vector3<Scalar>::Zero();
};

template <typename Scalar> struct ContactSolutionTpl {
  SE3Tpl<Scalar> base_pose;                                     ///< torso in the world
  Vector6<Scalar> base_velocity = Vector6<Scalar>::Zero();      ///< [linear; angular], base frame
  Vector6<Scalar> base_acceleration = Vector6<Scalar>::Zero();  ///< spatial, base frame (model's v layout)
  VectorX<Scalar> tau_nm;                                       ///< joint torques, model order (dim nj)
  FootContactTpl<Scalar> right, left;
  /// Zero-moment point on the ground (z = 0); NaN if the total normal force is not positive.
  Vector3<Scalar> zmp_world_m = Vector3<Scalar>::Zero();
};

/// Scratch for contactInverseDynamics; sized once from the model.
template <typename Scalar> struct ContactDataTpl {
  explicit ContactDataTpl(const ModelTpl<Scalar>& model)
      : data(model),
        q(neutralConfiguration(model)),
        v(VectorX<Scalar>::Zero(model.nv)),
        a(VectorX<Scalar>::Zero(model.nv)),
        J_right(Matrix6X<Scalar>::Zero(6, model.nv)),
        J_left(Matrix6X<Scalar>::Zero(6, model.nv)),
        H(MatrixX<Scalar>::Zero(model.nv - 6, 12)),
        on_stance_path(model.bodies.size(), 0) {
    solution.tau_nm = VectorX<Scalar>::Zero(model.nv - 6);
    stance_path.reserve(model.bodies.size());  // filled per call without allocating
  }
  DataTpl<Scalar> data;  ///< after a call: oMi (world), liMi, v and a (body frames, gravity included in a)
  VectorX<Scalar> q, v, a;  ///< the full state of the last call: base pose and motion, then the joints
  Matrix6X<Scalar> J_right, J_left;  ///< sole Jacobians, double support
  MatrixX<Scalar> H;  ///< [J_rb^T J_lb^T], double support
  std::vector<int> stance_path;       ///< single support: bodies from the stance foot up to the torso
  std::vector<char> on_stance_path;   ///< per body: 1 if it is on stance_path
  ContactSolutionTpl<Scalar> solution;
};

using ContactData = ContactDataTpl<double>;
using ContactSolution = ContactSolutionTpl<double>;

namespace detail {

inline void requireSize(long got, long want, const char* what) {
  if (got != want)
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(got) + " entries, expected " +
                                std::to_string(want));
}

template <typename Scalar>
void requireFinite(const ModelTpl<Scalar>& model, const VectorX<Scalar>& x, const char* what) {
  for (int k = 0; k < x.size(); ++k)
    if (!std::isfinite(scalarValue(x[k])))
      throw std::invalid_argument(std::string(what) + " of joint '" + model.bodies[k + 1].joint_name +
                                  "' is not finite");
}

/// Throws unless the sole placement lies flat on the ground plane z = 0.
template <typename Scalar>
void requireOnGround(const SE3Tpl<Scalar>& sole, const ContactTolerances& tol, const char* which) {
  const double height_m = scalarValue(sole.translation.z());
  const double cos_tilt = scalarValue(sole.rotation(2, 2));
  const bool finite = std::isfinite(height_m) && std::isfinite(cos_tilt);
  if (!finite || std::abs(height_m) > tol.ground_height_m || cos_tilt < std::cos(tol.ground_tilt_rad))
    throw std::invalid_argument(std::string("the ") + which + " sole is not flat on the ground (height " +
                                std::to_string(height_m) + " m, tilt " +
                                std::to_string(std::acos(std::min(1.0, std::max(-1.0, cos_tilt)))) + " rad)");
}

/// Fills a foot's contact report from the wrench at its sole origin (world axes).
template <typename Scalar>
void reportFoot(FootContactTpl<Scalar>& foot, const Vector6<Scalar>& wrench_at_sole, const Vector3<Scalar>& sole_world) {
  using std::sqrt;
  const Scalar infinity(std::numeric_limits<double>::infinity());
  const Scalar nan(std::numeric_limits<double>::quiet_NaN());
  foot.in_contact = true;
  foot.wrench_world.template head<3>() = wrench_at_sole.template head<3>();
  foot.wrench_world.template tail<3>() =
      wrench_at_sole.template tail<3>() + sole_world.cross(wrench_at_sole.template head<3>());
  const Vector6<Scalar>& w = foot.wrench_world;
  foot.normal_force_n = w[2];
  const bool pushing = scalarValue(w[2]) > 0.0;
  foot.friction_ratio = pushing ? Scalar(sqrt(w[0] * w[0] + w[1] * w[1]) / w[2]) : infinity;
  foot.cop_world_m = pushing ? Vector3<Scalar>(-w[4] / w[2], w[3] / w[2], Scalar(0)) : Vector3<Scalar>(nan, nan, nan);
}

template <typename Scalar> void reportNoContact(FootContactTpl<Scalar>& foot) {
  foot.in_contact = false;
  foot.wrench_world.setZero();
  foot.normal_force_n = Scalar(0);
  foot.friction_ratio = Scalar(0);
  foot.cop_world_m.setZero();
}

template <typename Scalar> void reportZmp(ContactSolutionTpl<Scalar>& s) {
  const Vector6<Scalar> total = s.right.wrench_world + s.left.wrench_world;
  const Scalar nan(std::numeric_limits<double>::quiet_NaN());
  // On z = 0 the horizontal moment about the ZMP vanishes: m_x - y f_z = 0, m_y + x f_z = 0.
  s.zmp_world_m = scalarValue(total[2]) > 0.0 ? Vector3<Scalar>(-total[4] / total[2], total[3] / total[2], Scalar(0))
                                             : Vector3<Scalar>(nan, nan, nan);
}

/// Single support: Newton-Euler on the tree re-rooted at the stance foot, which is a fixed base (it neither
/// moves nor accelerates). Path bodies (stance foot up to the torso) run against their joints: body p is
/// reached from its original child c across c's joint, v_p = pXc (v_c - S_c qd_c),
/// a_p = pXc (a_c - S_c qdd_c - v_c x S_c qd_c); every other body runs as in rnea. The backward pass leaves
/// at the root the wrench the ground exerts on the foot, and a path joint's torque is what c exerts on p's
/// side, negated. Writes cd.data (oMi, liMi, v, a, f), cd.q, cd.v, cd.a, and s.base_pose, s.base_velocity,
/// s.base_acceleration, s.tau_nm; returns the stance wrench at the sole origin in world axes.
template <typename Scalar>
Vector6<Scalar> singleSupportNewtonEuler(const BipedTpl<Scalar>& biped, ContactDataTpl<Scalar>& cd, int stance_frame,
                                         const SE3Tpl<Scalar>& stance_sole_in_world, const VectorX<Scalar>& q_b,
                                         const VectorX<Scalar>& qd_b, const VectorX<Scalar>& qdd_b) {
  const ModelTpl<Scalar>& model = biped.model;
  DataTpl<Scalar>& data = cd.data;
  ContactSolutionTpl<Scalar>& s = cd.solution;
  const int n = static_cast<int>(model.bodies.size());
  const FrameTpl<Scalar>& sole = model.frames[stance_frame];
  // Joint q_b[k] moves bodies[k + 1]; a revolute body's first q and v indices are 7 + k and 6 + k.
  const auto joint_of = [](const BodyTpl<Scalar>& body) { return body.idx_v - 6; };

  cd.stance_path.clear();
  for (int i = sole.body; i >= 0; i = model.bodies[i].parent) {
    cd.stance_path.push_back(i);
    cd.on_stance_path[i] = 1;
  }
  for (int i = 1; i < n; ++i) data.liMi[i] = jointLocalPlacement(model.bodies[i], q_b[joint_of(model.bodies[i])]);

  // Root: the stance foot, placed so that its sole is where the caller put it; gravity enters as an upward
  // acceleration of the ground.
  const int root = sole.body;
  data.oMi[root] = stance_sole_in_world * sole.placement.inverse();
  data.v[root].setZero();
  data.a[root].template head<3>().noalias() = -(data.oMi[root].rotation.transpose() * model.gravity_m_s2);
  data.a[root].template tail<3>().setZero();
  data.f[root] = model.bodies[root].inertia * data.a[root];  // no velocity product: the foot is still
  const auto body_force = [&](int i) {
    const InertiaTpl<Scalar>& inertia = model.bodies[i].inertia;
    data.f[i] = inertia * data.a[i] + forceCross(data.v[i], Vector6<Scalar>(inertia * data.v[i]));
  };
  // Up the stance leg, against each joint.
  for (std::size_t k = 1; k < cd.stance_path.size(); ++k) {
    const int c = cd.stance_path[k - 1], p = cd.stance_path[k];
    const BodyTpl<Scalar>& joint = model.bodies[c];
    const int j = joint_of(joint);
    withRotationKind(joint.rotation_kind, [&](auto kind) {
      constexpr RotationKind K = decltype(kind)::value;
      Vector6<Scalar> joint_acceleration = crossJointMotion<K>(data.v[c], joint.axis, qd_b[j]);
      addJointMotion<K>(joint_acceleration, joint.axis, qdd_b[j]);
      Vector6<Scalar> v_c = data.v[c];  // less the joint's motion: p's velocity in c's frame
      addJointMotion<K>(v_c, joint.axis, Scalar(-qd_b[j]));
      data.v[p] = data.liMi[c].template actMotion<K>(v_c);
      data.a[p] = data.liMi[c].template actMotion<K>(Vector6<Scalar>(data.a[c] - joint_acceleration));
      data.oMi[p] = data.oMi[c].template composeInverse<K>(data.liMi[c]);
    });
    body_force(p);
  }
  // The rest of the tree, parents before children as in rnea.
  for (int i = 1; i < n; ++i) {
    if (cd.on_stance_path[i]) continue;
    const BodyTpl<Scalar>& body = model.bodies[i];
    const int j = joint_of(body);
    withRotationKind(body.rotation_kind, [&](auto kind) {
      constexpr RotationKind K = decltype(kind)::value;
      jointMotionStep<K>(model, data, static_cast<std::size_t>(i), qd_b[j], qdd_b[j]);
      data.oMi[i] = data.oMi[body.parent].template compose<K>(data.liMi[i]);
    });
    body_force(i);
  }
  // Backward: the off-path subtrees into their parents, then down the stance leg to the foot.
  for (int i = n - 1; i > 0; --i) {
    if (cd.on_stance_path[i]) continue;
    const BodyTpl<Scalar>& body = model.bodies[i];
    s.tau_nm[joint_of(body)] = body.axis.dot(data.f[i].template tail<3>());
    withRotationKind(body.rotation_kind, [&](auto kind) {
      data.f[body.parent] += data.liMi[i].template actForce<decltype(kind)::value>(data.f[i]);
    });
  }
  for (std::size_t k = cd.stance_path.size() - 1; k > 0; --k) {
    const int c = cd.stance_path[k - 1], p = cd.stance_path[k];
    const BodyTpl<Scalar>& joint = model.bodies[c];
    Vector6<Scalar> f_from_c;  // what c exerts on p's side, in c's frame
    withRotationKind(joint.rotation_kind, [&](auto kind) {
      f_from_c = data.liMi[c].template actInvForce<decltype(kind)::value>(data.f[p]);
    });
    s.tau_nm[joint_of(joint)] = -joint.axis.dot(f_from_c.template tail<3>());
    data.f[c] += f_from_c;
  }
  for (int i : cd.stance_path) cd.on_stance_path[i] = 0;

  // The torso's state: the base of the model's v layout.
  s.base_pose = data.oMi[0];
  data.liMi[0] = data.oMi[0];
  s.base_velocity = data.v[0];
  s.base_acceleration = data.a[0];
  s.base_acceleration.template head<3>().noalias() += data.oMi[0].rotation.transpose() * model.gravity_m_s2;
  const Eigen::Quaternion<Scalar> base_quat(s.base_pose.rotation);
  cd.q.template head<3>() = s.base_pose.translation;
  cd.q.template segment<4>(3) << base_quat.x(), base_quat.y(), base_quat.z(), base_quat.w();
  cd.q.tail(q_b.size()) = q_b;
  cd.v.template head<6>() = s.base_velocity;
  cd.v.tail(qd_b.size()) = qd_b;
  cd.a.template head<6>() = s.base_acceleration;
  cd.a.tail(qdd_b.size()) = qdd_b;

  // The ground's wrench on the foot, carried from the foot's frame to the sole origin, in world axes.
  const Vector6<Scalar> wrench_sole = sole.placement.actInvForce(data.f[root]);
  Vector6<Scalar> wrench_world_axes;
  wrench_world_axes.template head<3>().noalias() = stance_sole_in_world.rotation * wrench_sole.template head<3>();
  wrench_world_axes.template tail<3>().noalias() = stance_sole_in_world.rotation * wrench_sole.template tail<3>();
  return wrench_world_axes;
}

}  // namespace detail

/// Contact-constrained inverse dynamics.
/// \param[in] stance_sole_in_world placement of the stance sole (double support: the right sole); it must be
///            flat on the ground z = 0.
/// \param[in] q_b, qd_b, qdd_b actuated joint angles (rad), rates (rad/s), accelerations (rad/s^2), dim nj.
/// \return the solution, stored in cd.solution. Throws std::invalid_argument for wrong sizes, non-finite
///         values, or a state the support mode contradicts (a stance foot off the ground or moving).
template <typename Scalar>
const ContactSolutionTpl<Scalar>& contactInverseDynamics(const BipedTpl<Scalar>& biped, ContactDataTpl<Scalar>& cd,
                                                         Support support, const SE3Tpl<Scalar>& stance_sole_in_world,
                                                         const VectorX<Scalar>& q_b, const VectorX<Scalar>& qd_b,
                                                         const VectorX<Scalar>& qdd_b,
                                                         const ContactTolerances& tol = ContactTolerances()) {
  const ModelTpl<Scalar>& model = biped.model;
  DataTpl<Scalar>& data = cd.data;
  ContactSolutionTpl<Scalar>& s = cd.solution;
  const int nj = biped.joint_count();
  detail::requireSize(q_b.size(), nj, "q_b");
  detail::requireSize(qd_b.size(), nj, "qd_b");
  detail::requireSize(qdd_b.size(), nj, "qdd_b");
  detail::requireFinite(model, q_b, "the angle");
  detail::requireFinite(model, qd_b, "the rate");
  detail::requireFinite(model, qdd_b, "the acceleration");
  detail::requireOnGround(stance_sole_in_world, tol, support == Support::kLeft ? "left" : "right");

  const bool right_is_reference = support != Support::kLeft;
  const int stance = right_is_reference ? biped.right_sole : biped.left_sole;
  const int other = right_is_reference ? biped.left_sole : biped.right_sole;
  FootContactTpl<Scalar>& stance_foot = right_is_reference ? s.right : s.left;
  FootContactTpl<Scalar>& other_foot = right_is_reference ? s.left : s.right;

  if (support != Support::kDouble) {
    const Vector6<Scalar> wrench_stance =
        detail::singleSupportNewtonEuler(biped, cd, stance, stance_sole_in_world, q_b, qd_b, qdd_b);
    detail::reportFoot(stance_foot, wrench_stance, stance_sole_in_world.translation);
    detail::reportNoContact(other_foot);
    detail::reportZmp(s);
    return s;
  }

  // Double support. Base pose: the right sole's placement relative to the torso, with the sole where the
  // caller put it.
  cd.q.template head<7>() << Scalar(0), Scalar(0), Scalar(0), Scalar(0), Scalar(0), Scalar(0), Scalar(1);
  cd.q.tail(nj) = q_b;
  forwardKinematics(model, data, cd.q);
  const SE3Tpl<Scalar> base_M_stance = framePlacement(model, data, stance);
  s.base_pose = stance_sole_in_world * base_M_stance.inverse();
  for (auto& placement : data.oMi) placement = s.base_pose * placement;
  data.liMi[0] = data.oMi[0];
  const Eigen::Quaternion<Scalar> base_quat(s.base_pose.rotation);
  cd.q.template head<3>() = s.base_pose.translation;
  cd.q.template segment<4>(3) << base_quat.x(), base_quat.y(), base_quat.z(), base_quat.w();

  const SE3Tpl<Scalar> other_sole = framePlacement(model, data, other);
  Matrix6X<Scalar>& J_stance = right_is_reference ? cd.J_right : cd.J_left;
  Matrix6X<Scalar>& J_other = right_is_reference ? cd.J_left : cd.J_right;
  frameJacobianWorldAligned(model, data, stance, J_stance);
  const Eigen::PartialPivLU<Matrix6<Scalar>> stance_lu(Matrix6<Scalar>(J_stance.template leftCols<6>()));

  cd.v.tail(nj) = qd_b;
  cd.a.template head<6>().setZero();
  cd.a.tail(nj) = qdd_b;
  {
    detail::requireOnGround(other_sole, tol, "left");
    frameJacobianWorldAligned(model, data, other, J_other);
    const Matrix6<Scalar> normal = J_stance.template leftCols<6>().transpose() * J_stance.template leftCols<6>() +
                                   J_other.template leftCols<6>().transpose() * J_other.template leftCols<6>();
    const Eigen::PartialPivLU<Matrix6<Scalar>> normal_lu(normal);
    Vector6<Scalar> stance_rhs, other_rhs;
    stance_rhs.noalias() = J_stance.rightCols(nj) * qd_b;
    other_rhs.noalias() = J_other.rightCols(nj) * qd_b;
    cd.v.template head<6>() = -normal_lu.solve(Vector6<Scalar>(J_stance.template leftCols<6>().transpose() * stance_rhs +
                                                               J_other.template leftCols<6>().transpose() * other_rhs));
    motionPass(model, data, cd.v, cd.a);
    const Vector6<Scalar> stance_bias = frameClassicalAccelerationWorldAligned(model, data, stance);
    const Vector6<Scalar> other_bias = frameClassicalAccelerationWorldAligned(model, data, other);
    cd.a.template head<6>() = -normal_lu.solve(Vector6<Scalar>(J_stance.template leftCols<6>().transpose() * stance_bias +
                                                               J_other.template leftCols<6>().transpose() * other_bias));
    // Both feet must stay put: residual velocity and acceleration of each sole.
    const Vector6<Scalar> v_stance = J_stance.template leftCols<6>() * cd.v.template head<6>() + stance_rhs;
    const Vector6<Scalar> v_other = J_other.template leftCols<6>() * cd.v.template head<6>() + other_rhs;
    const Vector6<Scalar> a_stance = J_stance.template leftCols<6>() * cd.a.template head<6>() + stance_bias;
    const Vector6<Scalar> a_other = J_other.template leftCols<6>() * cd.a.template head<6>() + other_bias;
    const double v_res = std::max(scalarValue(v_stance.norm()), scalarValue(v_other.norm()));
    const double a_res = std::max(scalarValue(a_stance.norm()), scalarValue(a_other.norm()));
    if (v_res > tol.foot_velocity || a_res > tol.foot_acceleration)
      throw std::invalid_argument("the feet move in double support (sole velocity " + std::to_string(v_res) +
                                  ", acceleration " + std::to_string(a_res) + "): the joint motion does not keep both feet on the ground");
  }

  // Eq (5): generalized forces of the constrained motion; the contact wrenches must supply the base rows.
  const VectorX<Scalar>& tau_full = detail::rneaFromPlacements(model, data, cd.v, cd.a);
  s.base_velocity = cd.v.template head<6>();
  s.base_acceleration = cd.a.template head<6>();

  Vector6<Scalar> wrench_stance = Vector6<Scalar>::Zero();
  Vector6<Scalar> wrench_other = Vector6<Scalar>::Zero();
  const auto single = [&](const Eigen::PartialPivLU<Matrix6<Scalar>>& lu) {
    return Vector6<Scalar>(lu.transpose().solve(Vector6<Scalar>(tau_full.template head<6>())));
  };
  bool stance_loaded = true;
  bool other_loaded = false;
  {
    // min |tau_b - H F|^2 subject to G F = tau_u, G = [J_ru^T J_lu^T], H = [J_rb^T J_lb^T]: the KKT system.
    cd.H.leftCols(6) = J_stance.rightCols(nj).transpose();
    cd.H.rightCols(6) = J_other.rightCols(nj).transpose();
    Eigen::Matrix<Scalar, 18, 18> kkt = Eigen::Matrix<Scalar, 18, 18>::Zero();
    kkt.template topLeftCorner<12, 12>().noalias() = cd.H.transpose() * cd.H;
    kkt.template block<6, 6>(12, 0) = J_stance.template leftCols<6>().transpose();
    kkt.template block<6, 6>(12, 6) = J_other.template leftCols<6>().transpose();
    kkt.template topRightCorner<12, 6>() = kkt.template bottomLeftCorner<6, 12>().transpose();
    Eigen::Matrix<Scalar, 18, 1> rhs;
    rhs.template head<12>().noalias() = cd.H.transpose() * tau_full.tail(nj);
    rhs.template tail<6>() = tau_full.template head<6>();
    const Eigen::Matrix<Scalar, 18, 1> x = Eigen::PartialPivLU<Eigen::Matrix<Scalar, 18, 18>>(kkt).solve(rhs);
    wrench_stance = x.template head<6>();
    wrench_other = x.template segment<6>(6);
    other_loaded = true;
    // A foot cannot pull on the ground: unload the one the split pulls hardest, the other carries it all.
    const double fz_stance = scalarValue(wrench_stance[2]);
    const double fz_other = scalarValue(wrench_other[2]);
    if (fz_stance < 0.0 || fz_other < 0.0) {
      if (fz_other <= fz_stance) {
        other_loaded = false;
        wrench_other.setZero();
        wrench_stance = single(stance_lu);
      } else {
        stance_loaded = false;
        wrench_stance.setZero();
        wrench_other = single(Eigen::PartialPivLU<Matrix6<Scalar>>(Matrix6<Scalar>(J_other.template leftCols<6>())));
      }
    }
  }

  s.tau_nm = tau_full.tail(nj);
  s.tau_nm.noalias() -= J_stance.rightCols(nj).transpose() * wrench_stance;
  s.tau_nm.noalias() -= J_other.rightCols(nj).transpose() * wrench_other;
  if (stance_loaded) {
    detail::reportFoot(stance_foot, wrench_stance, stance_sole_in_world.translation);
  } else {
    detail::reportNoContact(stance_foot);
  }
  if (other_loaded) {
    detail::reportFoot(other_foot, wrench_other, other_sole.translation);
  } else {
    detail::reportNoContact(other_foot);
  }
  detail::reportZmp(s);
  return s;
}

}  // namespace gait::dynamics
