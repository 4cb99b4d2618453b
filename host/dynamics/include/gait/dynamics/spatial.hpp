// Spatial algebra for the rigid-body algorithms: rigid transforms, 6-D motion and force vectors, and
// spatial inertias. Conventions (the same as Pinocchio's, so results compare one to one):
//   * a motion vector is [linear; angular] (m/s or m/s^2; rad/s or rad/s^2), a force vector is
//     [force; moment] (N; N m), both expressed in some frame and taken at that frame's origin;
//   * aMb is frame b's pose in frame a: rotation columns are b's axes in a, translation is b's origin in a.
// Everything is templated on the scalar so that Eigen::AutoDiffScalar gives exact derivatives.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gait::dynamics {

template <typename Scalar> using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar> using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
template <typename Scalar> using Vector6 = Eigen::Matrix<Scalar, 6, 1>;
template <typename Scalar> using Matrix6 = Eigen::Matrix<Scalar, 6, 6>;
template <typename Scalar> using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
template <typename Scalar> using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <typename Scalar> using Matrix3X = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;
template <typename Scalar> using Matrix6X = Eigen::Matrix<Scalar, 6, Eigen::Dynamic>;

/// The plain value of a scalar: itself for arithmetic types, the value part of an automatic-differentiation
/// scalar. Used only for checks and branch decisions, never in a result.
inline double scalarValue(double x) { return x; }
template <typename Scalar> double scalarValue(const Scalar& x) { return scalarValue(x.value()); }

/// Skew-symmetric matrix: skew(a) * b == a.cross(b).
template <typename Scalar> Matrix3<Scalar> skew(const Vector3<Scalar>& a) {
  Matrix3<Scalar> s;
  s << Scalar(0), -a.z(), a.y(), a.z(), Scalar(0), -a.x(), -a.y(), a.x(), Scalar(0);
  return s;
}

/// Rotation by angle_rad about the unit vector axis: c I + s [u]x + (1 - c) u u^T, entry by entry
/// (differentiable in the angle; no matrix products on the hot path).
template <typename Scalar> Matrix3<Scalar> axisAngleRotation(const Vector3<Scalar>& axis, const Scalar& angle_rad) {
  using std::cos;
  using std::sin;
  const Scalar c = cos(angle_rad), s = sin(angle_rad), t = Scalar(1) - c;
  const Scalar &x = axis.x(), &y = axis.y(), &z = axis.z();
  Matrix3<Scalar> r;
  r << c + t * x * x, t * x * y - s * z, t * x * z + s * y,
       t * x * y + s * z, c + t * y * y, t * y * z - s * x,
       t * x * z - s * y, t * y * z + s * x, c + t * z * z;
  return r;
}

/// A rigid transform aMb.
template <typename Scalar> struct SE3Tpl {
  Matrix3<Scalar> rotation = Matrix3<Scalar>::Identity();
  Vector3<Scalar> translation = Vector3<Scalar>::Zero();

  SE3Tpl() = default;
  SE3Tpl(const Matrix3<Scalar>& r, const Vector3<Scalar>& p) : rotation(r), translation(p) {}

  /// aMb * bMc = aMc.
  SE3Tpl operator*(const SE3Tpl& bMc) const {
    return SE3Tpl(rotation * bMc.rotation, rotation * bMc.translation + translation);
  }
  /// bMa from aMb.
  SE3Tpl inverse() const {
    return SE3Tpl(rotation.transpose(), -(rotation.transpose() * translation));
  }
  /// A point given in b, expressed in a.
  Vector3<Scalar> act(const Vector3<Scalar>& point_b) const { return rotation * point_b + translation; }

  /// Motion given in b (at b's origin) -> the same motion in a (at a's origin).
  Vector6<Scalar> actMotion(const Vector6<Scalar>& m_b) const {
    Vector6<Scalar> m_a;
    m_a.template tail<3>().noalias() = rotation * m_b.template tail<3>();
    m_a.template head<3>().noalias() = rotation * m_b.template head<3>();
    m_a.template head<3>() += translation.cross(m_a.template tail<3>());
    return m_a;
  }
  /// Motion given in a -> the same motion in b.
  Vector6<Scalar> actInvMotion(const Vector6<Scalar>& m_a) const {
    Vector6<Scalar> m_b;
    const Vector3<Scalar> v_at_b = m_a.template head<3>() - translation.cross(m_a.template tail<3>());
    m_b.template head<3>().noalias() = rotation.transpose() * v_at_b;
    m_b.template tail<3>().noalias() = rotation.transpose() * m_a.template tail<3>();
    return m_b;
  }
  /// Force given in b (moment about b's origin) -> the same force in a (moment about a's origin).
  Vector6<Scalar> actForce(const Vector6<Scalar>& f_b) const {
    Vector6<Scalar> f_a;
    f_a.template head<3>().noalias() = rotation * f_b.template head<3>();
    f_a.template tail<3>().noalias() = rotation * f_b.template tail<3>();
    f_a.template tail<3>() += translation.cross(f_a.template head<3>());
    return f_a;
  }
  /// The 6x6 matrix of actForce (its transpose maps motions from a to b).
  Matrix6<Scalar> forceMatrix() const {
    Matrix6<Scalar> x;
    x.template topLeftCorner<3, 3>() = rotation;
    x.template topRightCorner<3, 3>().setZero();
    x.template bottomLeftCorner<3, 3>().noalias() = skew(translation) * rotation;
    x.template bottomRightCorner<3, 3>() = rotation;
    return x;
  }

  template <typename NewScalar> SE3Tpl<NewScalar> cast() const {
    return SE3Tpl<NewScalar>(rotation.template cast<NewScalar>(), translation.template cast<NewScalar>());
  }
};

/// Spatial cross product of motions: v x m.
template <typename Scalar> Vector6<Scalar> motionCross(const Vector6<Scalar>& v, const Vector6<Scalar>& m) {
  Vector6<Scalar> r;
  r.template head<3>() = v.template tail<3>().cross(m.template head<3>()) + v.template head<3>().cross(m.template tail<3>());
  r.template tail<3>() = v.template tail<3>().cross(m.template tail<3>());
  return r;
}

/// Spatial cross product of a motion with a force: v x* f.
template <typename Scalar> Vector6<Scalar> forceCross(const Vector6<Scalar>& v, const Vector6<Scalar>& f) {
  Vector6<Scalar> r;
  r.template head<3>() = v.template tail<3>().cross(f.template head<3>());
  r.template tail<3>() = v.template tail<3>().cross(f.template tail<3>()) + v.template head<3>().cross(f.template head<3>());
  return r;
}

/// Spatial inertia of a rigid body in some frame: mass, centre of mass, rotational inertia about the COM.
template <typename Scalar> struct InertiaTpl {
  Scalar mass_kg = Scalar(0);
  Vector3<Scalar> com_m = Vector3<Scalar>::Zero();
  Matrix3<Scalar> inertia_com_kg_m2 = Matrix3<Scalar>::Zero();

  /// Momentum (force vector) of a body moving with spatial velocity v.
  Vector6<Scalar> operator*(const Vector6<Scalar>& v) const {
    Vector6<Scalar> h;
    h.template head<3>() = mass_kg * (v.template head<3>() - com_m.cross(v.template tail<3>()));
    h.template tail<3>().noalias() = inertia_com_kg_m2 * v.template tail<3>();
    h.template tail<3>() += com_m.cross(h.template head<3>());
    return h;
  }
  /// The 6x6 matrix of operator*.
  Matrix6<Scalar> matrix() const {
    Matrix6<Scalar> y;
    const Matrix3<Scalar> c = skew(com_m);
    y.template topLeftCorner<3, 3>() = mass_kg * Matrix3<Scalar>::Identity();
    y.template topRightCorner<3, 3>() = -mass_kg * c;
    y.template bottomLeftCorner<3, 3>() = mass_kg * c;
    y.template bottomRightCorner<3, 3>() = inertia_com_kg_m2 - mass_kg * (c * c);
    return y;
  }
  /// Sum of two inertias given in the same frame.
  InertiaTpl operator+(const InertiaTpl& other) const {
    InertiaTpl sum;
    sum.mass_kg = mass_kg + other.mass_kg;
    if (scalarValue(sum.mass_kg) <= 0.0) return sum;
    sum.com_m = (mass_kg * com_m + other.mass_kg * other.com_m) / sum.mass_kg;
    const Vector3<Scalar> d1 = com_m - sum.com_m;
    const Vector3<Scalar> d2 = other.com_m - sum.com_m;
    // Parallel-axis theorem: I_about_new_com = I_com - m * skew(d)^2.
    sum.inertia_com_kg_m2 = inertia_com_kg_m2 - mass_kg * (skew(d1) * skew(d1)) + other.inertia_com_kg_m2 -
                            other.mass_kg * (skew(d2) * skew(d2));
    return sum;
  }
  /// This inertia (given in b) expressed in a, given aMb.
  InertiaTpl transformed(const SE3Tpl<Scalar>& aMb) const {
    InertiaTpl r;
    r.mass_kg = mass_kg;
    r.com_m = aMb.act(com_m);
    r.inertia_com_kg_m2 = aMb.rotation * inertia_com_kg_m2 * aMb.rotation.transpose();
    return r;
  }

  template <typename NewScalar> InertiaTpl<NewScalar> cast() const {
    InertiaTpl<NewScalar> r;
    r.mass_kg = NewScalar(mass_kg);
    r.com_m = com_m.template cast<NewScalar>();
    r.inertia_com_kg_m2 = inertia_com_kg_m2.template cast<NewScalar>();
    return r;
  }
};

using SE3 = SE3Tpl<double>;
using Inertia = InertiaTpl<double>;

}  // namespace gait::dynamics
