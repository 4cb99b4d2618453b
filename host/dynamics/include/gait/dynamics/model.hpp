// The immutable description of a floating-base kinematic tree (host/robot builds it once from the URDF),
// and the scratch Data every algorithm writes into. Algorithms take (const Model&, Data&, inputs...) and return a reference
// into Data; Data is sized in its constructor, so calls allocate nothing.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "gait/dynamics/spatial.hpp"

namespace gait::dynamics {

enum class JointType { kFreeFlyer, kRevolute };

/// One moving body: a joint and every URDF link rigidly attached to its child (fixed joints are merged).
template <typename Scalar> struct BodyTpl {
  std::string joint_name;            ///< URDF joint name; "root_joint" for the floating base
  std::string link_name;             ///< the URDF link the joint moves
  int parent = -1;                   ///< index of the parent body; -1 for the floating base (body 0)
  JointType type = JointType::kRevolute;
  SE3Tpl<Scalar> joint_placement;    ///< the joint frame in the parent body's frame (parent_M_joint)
  bool placement_is_translation = false;  ///< joint_placement.rotation is exactly identity (skip a product)
  Vector3<Scalar> axis = Vector3<Scalar>::UnitZ();  ///< unit rotation axis in the joint frame (revolute)
  /// kAboutX/Y/Z if the body's placement in its parent turns about that coordinate axis only
  /// (placement_is_translation and an axis of +-x, +-y or +-z), so the passes can skip the zeros.
  RotationKind rotation_kind = RotationKind::kGeneral;
  InertiaTpl<Scalar> inertia;        ///< of the body and its fixed links, in the body (joint) frame
  int idx_q = 0;                     ///< first index in q
  int idx_v = 0;                     ///< first index in v (and in tau, rows/columns of M)
  int nv = 1;                        ///< velocity dimension: 6 for the floating base, 1 for a revolute joint
  // URDF limits, for callers that enforce them (not used by the algorithms).
  double lower_rad = 0.0, upper_rad = 0.0, effort_nm = 0.0, velocity_rad_s = 0.0;
};

/// A named frame fixed to a body: every URDF link has one (its origin and axes).
template <typename Scalar> struct FrameTpl {
  std::string name;
  int body = 0;
  SE3Tpl<Scalar> placement;  ///< the frame in its body's frame (body_M_frame)
};

/// Floating-base tree. q = [base position (3), base orientation quaternion x y z w (4), joint angles];
/// v = [base linear, base angular velocity in the base frame (6), joint rates]: Pinocchio's free-flyer layout.
template <typename Scalar> struct ModelTpl {
  std::vector<BodyTpl<Scalar>> bodies;   ///< parents before children; body 0 is the floating base
  std::vector<FrameTpl<Scalar>> frames;  ///< one per URDF link
  int nq = 7;
  int nv = 6;
  Vector3<Scalar> gravity_m_s2 = Vector3<Scalar>(Scalar(0), Scalar(0), Scalar(-9.81));
  std::string source;                    ///< the URDF path, for messages

  int joint_count() const { return static_cast<int>(bodies.size()) - 1; }  ///< revolute joints
  double total_mass() const {
    double m = 0.0;
    for (const auto& b : bodies) m += scalarValue(b.inertia.mass_kg);
    return m;
  }
  /// Index of the body moved by the named joint, or -1.
  int body_index(const std::string& joint_name) const {
    for (std::size_t i = 0; i < bodies.size(); ++i)
      if (bodies[i].joint_name == joint_name) return static_cast<int>(i);
    return -1;
  }
  /// Index of the named frame (URDF link), or -1.
  int frame_index(const std::string& link_name) const {
    for (std::size_t i = 0; i < frames.size(); ++i)
      if (frames[i].name == link_name) return static_cast<int>(i);
    return -1;
  }

  /// The same model with another scalar type (e.g. Eigen::AutoDiffScalar for exact derivatives).
  template <typename NewScalar> ModelTpl<NewScalar> cast() const {
    ModelTpl<NewScalar> m;
    m.nq = nq;
    m.nv = nv;
    m.source = source;
    m.gravity_m_s2 = gravity_m_s2.template cast<NewScalar>();
    m.bodies.reserve(bodies.size());
    for (const auto& b : bodies) {
      BodyTpl<NewScalar> nb;
      nb.joint_name = b.joint_name;
      nb.link_name = b.link_name;
      nb.parent = b.parent;
      nb.type = b.type;
      nb.joint_placement = b.joint_placement.template cast<NewScalar>();
      nb.placement_is_translation = b.placement_is_translation;
      nb.rotation_kind = b.rotation_kind;
      nb.axis = b.axis.template cast<NewScalar>();
      nb.inertia = b.inertia.template cast<NewScalar>();
      nb.idx_q = b.idx_q;
      nb.idx_v = b.idx_v;
      nb.nv = b.nv;
      nb.lower_rad = b.lower_rad;
      nb.upper_rad = b.upper_rad;
      nb.effort_nm = b.effort_nm;
      nb.velocity_rad_s = b.velocity_rad_s;
      m.bodies.push_back(nb);
    }
    m.frames.reserve(frames.size());
    for (const auto& f : frames) m.frames.push_back({f.name, f.body, f.placement.template cast<NewScalar>()});
    return m;
  }
};

/// Per-call scratch and results. One Data per thread; reuse it across calls.
template <typename Scalar> struct DataTpl {
  explicit DataTpl(const ModelTpl<Scalar>& model)
      : liMi(model.bodies.size()),
        oMi(model.bodies.size()),
        oMf(model.frames.size()),
        v(model.bodies.size(), Vector6<Scalar>::Zero()),
        a(model.bodies.size(), Vector6<Scalar>::Zero()),
        f(model.bodies.size(), Vector6<Scalar>::Zero()),
        Ycrb(model.bodies.size()),
        subtree_mass_kg(model.bodies.size(), Scalar(0)),
        subtree_first_moment_kg_m(model.bodies.size(), Vector3<Scalar>::Zero()),
        tau(VectorX<Scalar>::Zero(model.nv)),
        M(MatrixX<Scalar>::Zero(model.nv, model.nv)),
        com_m(Vector3<Scalar>::Zero()),
        Jcom(Matrix3X<Scalar>::Zero(3, model.nv)) {}

  std::vector<SE3Tpl<Scalar>> liMi;      ///< body i in its parent body (the base: in the world)
  std::vector<SE3Tpl<Scalar>> oMi;       ///< body i in the world
  std::vector<SE3Tpl<Scalar>> oMf;       ///< frame in the world (after updateFramePlacements)
  std::vector<Vector6<Scalar>> v;        ///< body spatial velocity, body frame
  std::vector<Vector6<Scalar>> a;        ///< body spatial acceleration, body frame (rnea: gravity included)
  std::vector<Vector6<Scalar>> f;        ///< body force transmitted by its joint, body frame
  std::vector<InertiaTpl<Scalar>> Ycrb;  ///< composite rigid-body inertia of the subtree, body frame
  std::vector<Scalar> subtree_mass_kg;
  std::vector<Vector3<Scalar>> subtree_first_moment_kg_m;  ///< sum of m * com over the subtree, world
  VectorX<Scalar> tau;                   ///< rnea result: A(q) a + H(q, v), dim nv
  MatrixX<Scalar> M;                     ///< crba result: A(q), dim nv x nv
  Vector3<Scalar> com_m;                 ///< centre of mass, world
  Matrix3X<Scalar> Jcom;                 ///< centre-of-mass Jacobian, world, 3 x nv
};

using Model = ModelTpl<double>;
using Data = DataTpl<double>;

/// Placement of a revolute body in its parent for joint angle q_rad: joint_placement * Rot(axis, q_rad).
template <typename Scalar>
GAIT_DYNAMICS_INLINE SE3Tpl<Scalar> jointLocalPlacement(const BodyTpl<Scalar>& body, const Scalar& q_rad) {
  if (body.rotation_kind != RotationKind::kGeneral) {
    // An elementary rotation, built with exact 1s and 0s (the general formula's c + (1 - c) can be off by
    // one rounding); the axis's sign (+1 or -1) turns it either way.
    using std::cos;
    using std::sin;
    const int a = static_cast<int>(body.rotation_kind) - static_cast<int>(RotationKind::kAboutX);
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const Scalar cos_q = cos(q_rad), sin_q = body.axis[a] * sin(q_rad);
    SE3Tpl<Scalar> placement;  // identity rotation
    placement.rotation(b, b) = cos_q;
    placement.rotation(c, c) = cos_q;
    placement.rotation(c, b) = sin_q;
    placement.rotation(b, c) = -sin_q;
    placement.translation = body.joint_placement.translation;
    return placement;
  }
  const Matrix3<Scalar> joint_rotation = axisAngleRotation(body.axis, q_rad);
  if (body.placement_is_translation) return SE3Tpl<Scalar>(joint_rotation, body.joint_placement.translation);
  return SE3Tpl<Scalar>(body.joint_placement.rotation.lazyProduct(joint_rotation), body.joint_placement.translation);
}

/// The neutral configuration: base at the origin with identity orientation, joints at 0.
template <typename Scalar> VectorX<Scalar> neutralConfiguration(const ModelTpl<Scalar>& model) {
  VectorX<Scalar> q = VectorX<Scalar>::Zero(model.nq);
  q[6] = Scalar(1);
  return q;
}

}  // namespace gait::dynamics
