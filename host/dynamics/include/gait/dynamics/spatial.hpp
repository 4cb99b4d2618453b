// Spatial algebra for the rigid-body algorithms: rigid transforms, 6-D motion and force vectors, and
// spatial inertias. Conventions (the same as Pinocchio's, so results compare one to one):
//   * a motion vector is [linear; angular] (m/s or m/s^2; rad/s or rad/s^2), a force vector is
//     [force; moment] (N; N m), both expressed in some frame and taken at that frame's origin;
//   * aMb is frame b's pose in frame a: rotation columns are b's axes in a, translation is b's origin in a.
// Everything is templated on the scalar so that Eigen::AutoDiffScalar gives exact derivatives.
#pragma once

#include <type_traits>

#include <Eigen/Core>
#include <Eigen/Geometry>

// The small spatial operations below run some twenty times per algorithm call; at -O2 GCC leaves many of
// them (and Eigen's 3x3 products inside) as calls, which cost more than the arithmetic (perf: a third of
// rnea's time). Forcing them inline keeps the passes straight-line code.
#define GAIT_DYNAMICS_INLINE EIGEN_ALWAYS_INLINE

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

/// r * x, written out so that it inlines (the same sums, in the same order, as Eigen's product).
template <typename Scalar, typename Vec>
GAIT_DYNAMICS_INLINE Vector3<Scalar> rotate(const Matrix3<Scalar>& r, const Eigen::MatrixBase<Vec>& x) {
  const auto &x0 = x.coeff(0), &x1 = x.coeff(1), &x2 = x.coeff(2);  // references: see cross()
  return Vector3<Scalar>(r(0, 0) * x0 + r(0, 1) * x1 + r(0, 2) * x2, r(1, 0) * x0 + r(1, 1) * x1 + r(1, 2) * x2,
                         r(2, 0) * x0 + r(2, 1) * x1 + r(2, 2) * x2);
}
/// r^T * x, written out likewise.
template <typename Scalar, typename Vec>
GAIT_DYNAMICS_INLINE Vector3<Scalar> rotateTransposed(const Matrix3<Scalar>& r, const Eigen::MatrixBase<Vec>& x) {
  const auto &x0 = x.coeff(0), &x1 = x.coeff(1), &x2 = x.coeff(2);  // references: see cross()
  return Vector3<Scalar>(r(0, 0) * x0 + r(1, 0) * x1 + r(2, 0) * x2, r(0, 1) * x0 + r(1, 1) * x1 + r(2, 1) * x2,
                         r(0, 2) * x0 + r(1, 2) * x1 + r(2, 2) * x2);
}

/// a x b, written out so that it inlines (Eigen's cross on 3-blocks of 6-vectors stays a call at -O2; the
/// same products, in the same order).
template <typename VecA, typename VecB>
GAIT_DYNAMICS_INLINE Vector3<typename VecA::Scalar> cross(const Eigen::MatrixBase<VecA>& a, const Eigen::MatrixBase<VecB>& b) {
  // References, not copies: an automatic-differentiation scalar carries its whole gradient.
  const auto &a0 = a.coeff(0), &a1 = a.coeff(1), &a2 = a.coeff(2);
  const auto &b0 = b.coeff(0), &b1 = b.coeff(1), &b2 = b.coeff(2);
  return Vector3<typename VecA::Scalar>(a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0);
}

/// What is known of a rotation's structure, so that products skip the zeros of an elementary rotation.
/// kAboutX/Y/Z: a rotation about that coordinate axis, with exactly 1 and 0s in that axis's row and column
/// (a revolute joint whose placement has no rotation and whose axis is +-x, +-y or +-z: every joint of
/// the Bioloid); kGeneral: any rotation.
enum class RotationKind : unsigned char { kGeneral, kAboutX, kAboutY, kAboutZ };

/// Calls f(std::integral_constant<RotationKind, kind>()), so that the callee is compiled once per kind.
template <typename F> GAIT_DYNAMICS_INLINE void withRotationKind(RotationKind kind, F&& f) {
  switch (kind) {
    case RotationKind::kAboutX: f(std::integral_constant<RotationKind, RotationKind::kAboutX>()); return;
    case RotationKind::kAboutY: f(std::integral_constant<RotationKind, RotationKind::kAboutY>()); return;
    case RotationKind::kAboutZ: f(std::integral_constant<RotationKind, RotationKind::kAboutZ>()); return;
    case RotationKind::kGeneral: break;
  }
  f(std::integral_constant<RotationKind, RotationKind::kGeneral>());
}

namespace detail {
/// The fixed axis of an elementary rotation, and the two it turns (axis, b, c cyclic: x y z, y z x, z x y).
template <RotationKind K> constexpr int kFixedAxis = K == RotationKind::kAboutX ? 0 : K == RotationKind::kAboutY ? 1 : 2;
template <RotationKind K> constexpr int kTurnedB = (kFixedAxis<K> + 1) % 3;
template <RotationKind K> constexpr int kTurnedC = (kFixedAxis<K> + 2) % 3;
}  // namespace detail

namespace detail {
/// r * x, or r^T * x if Transposed, for a rotation of kind K: for an elementary one only the 2x2 block
/// that turns (entry (i, j) of r^T read as r(j, i); the same products, in the same order).
template <RotationKind K, bool Transposed, typename Scalar, typename Vec>
GAIT_DYNAMICS_INLINE Vector3<Scalar> rotateKind(const Matrix3<Scalar>& r, const Eigen::MatrixBase<Vec>& x) {
  if constexpr (K == RotationKind::kGeneral) {
    if constexpr (Transposed) return gait::dynamics::rotateTransposed(r, x);
    else return gait::dynamics::rotate(r, x);
  } else {
    constexpr int a = kFixedAxis<K>, b = kTurnedB<K>, c = kTurnedC<K>;
    const auto entry = [&r](int i, int j) -> const Scalar& { return Transposed ? r(j, i) : r(i, j); };
    Vector3<Scalar> y;
    y[a] = x[a];
    y[b] = entry(b, b) * x[b] + entry(b, c) * x[c];
    y[c] = entry(c, b) * x[b] + entry(c, c) * x[c];
    return y;
  }
}
}  // namespace detail

/// r * x for a rotation of kind K.
template <RotationKind K, typename Scalar, typename Vec>
GAIT_DYNAMICS_INLINE Vector3<Scalar> rotate(const Matrix3<Scalar>& r, const Eigen::MatrixBase<Vec>& x) {
  return detail::rotateKind<K, false>(r, x);
}
/// r^T * x for a rotation of kind K.
template <RotationKind K, typename Scalar, typename Vec>
GAIT_DYNAMICS_INLINE Vector3<Scalar> rotateTransposed(const Matrix3<Scalar>& r, const Eigen::MatrixBase<Vec>& x) {
  return detail::rotateKind<K, true>(r, x);
}
namespace detail {
/// l * r, or l * r^T if Transposed, for a rotation r of kind K (l any): for an elementary r only the two
/// columns it turns (entry (i, j) of r^T read as r(j, i); the same products, in the same order).
template <RotationKind K, bool Transposed, typename Scalar>
GAIT_DYNAMICS_INLINE Matrix3<Scalar> composeKind(const Matrix3<Scalar>& l, const Matrix3<Scalar>& r) {
  Matrix3<Scalar> lr;
  if constexpr (K == RotationKind::kGeneral) {
    if constexpr (Transposed) lr.noalias() = l.lazyProduct(r.transpose());
    else lr.noalias() = l.lazyProduct(r);
  } else {
    constexpr int a = kFixedAxis<K>, b = kTurnedB<K>, c = kTurnedC<K>;
    const auto entry = [&r](int i, int j) -> const Scalar& { return Transposed ? r(j, i) : r(i, j); };
    lr.col(a) = l.col(a);
    lr.col(b) = l.col(b) * entry(b, b) + l.col(c) * entry(c, b);
    lr.col(c) = l.col(b) * entry(b, c) + l.col(c) * entry(c, c);
  }
  return lr;
}
}  // namespace detail

/// l * r for a rotation r of kind K (l any).
template <RotationKind K, typename Scalar>
GAIT_DYNAMICS_INLINE Matrix3<Scalar> composeRotation(const Matrix3<Scalar>& l, const Matrix3<Scalar>& r) {
  return detail::composeKind<K, false>(l, r);
}
/// l * r^T for a rotation r of kind K (l any).
template <RotationKind K, typename Scalar>
GAIT_DYNAMICS_INLINE Matrix3<Scalar> composeRotationTransposed(const Matrix3<Scalar>& l, const Matrix3<Scalar>& r) {
  return detail::composeKind<K, true>(l, r);
}

/// Skew-symmetric matrix: skew(a) * b == a.cross(b).
template <typename Scalar> GAIT_DYNAMICS_INLINE Matrix3<Scalar> skew(const Vector3<Scalar>& a) {
  Matrix3<Scalar> s;
  s << Scalar(0), -a.z(), a.y(), a.z(), Scalar(0), -a.x(), -a.y(), a.x(), Scalar(0);
  return s;
}

/// Rotation by angle_rad about the unit vector axis: c I + s [u]x + (1 - c) u u^T, entry by entry
/// (differentiable in the angle; no matrix products on the hot path).
template <typename Scalar>
GAIT_DYNAMICS_INLINE Matrix3<Scalar> axisAngleRotation(const Vector3<Scalar>& axis, const Scalar& angle_rad) {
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
  GAIT_DYNAMICS_INLINE SE3Tpl operator*(const SE3Tpl& bMc) const {
    SE3Tpl aMc;
    aMc.rotation.noalias() = rotation.lazyProduct(bMc.rotation);
    aMc.translation = rotate(rotation, bMc.translation) + translation;
    return aMc;
  }
  /// bMa from aMb.
  GAIT_DYNAMICS_INLINE SE3Tpl inverse() const {
    return SE3Tpl(rotation.transpose(), -rotateTransposed(rotation, translation));
  }
  /// A point given in b, expressed in a.
  GAIT_DYNAMICS_INLINE Vector3<Scalar> act(const Vector3<Scalar>& point_b) const {
    return rotate(rotation, point_b) + translation;
  }

  /// aMb * bMc for a bMc whose rotation is of kind K.
  template <RotationKind K> GAIT_DYNAMICS_INLINE SE3Tpl compose(const SE3Tpl& bMc) const {
    return SE3Tpl(composeRotation<K>(rotation, bMc.rotation), rotate(rotation, bMc.translation) + translation);
  }
  /// aMc * cMb^-1 = aMb for a cMb whose rotation is of kind K.
  template <RotationKind K> GAIT_DYNAMICS_INLINE SE3Tpl composeInverse(const SE3Tpl& cMb) const {
    SE3Tpl aMb;
    aMb.rotation = composeRotationTransposed<K>(rotation, cMb.rotation);
    aMb.translation = translation - rotate(aMb.rotation, cMb.translation);
    return aMb;
  }

  /// Motion given in b (at b's origin) -> the same motion in a (at a's origin). K: the kind of rotation.
  template <RotationKind K = RotationKind::kGeneral>
  GAIT_DYNAMICS_INLINE Vector6<Scalar> actMotion(const Vector6<Scalar>& m_b) const {
    Vector6<Scalar> m_a;
    m_a.template tail<3>() = rotate<K>(rotation, m_b.template tail<3>());
    m_a.template head<3>() = rotate<K>(rotation, m_b.template head<3>());
    m_a.template head<3>() += cross(translation, m_a.template tail<3>());
    return m_a;
  }
  /// Motion given in a -> the same motion in b.
  template <RotationKind K = RotationKind::kGeneral>
  GAIT_DYNAMICS_INLINE Vector6<Scalar> actInvMotion(const Vector6<Scalar>& m_a) const {
    Vector6<Scalar> m_b;
    const Vector3<Scalar> v_at_b = m_a.template head<3>() - cross(translation, m_a.template tail<3>());
    m_b.template head<3>() = rotateTransposed<K>(rotation, v_at_b);
    m_b.template tail<3>() = rotateTransposed<K>(rotation, m_a.template tail<3>());
    return m_b;
  }
  /// Force given in b (moment about b's origin) -> the same force in a (moment about a's origin).
  template <RotationKind K = RotationKind::kGeneral>
  GAIT_DYNAMICS_INLINE Vector6<Scalar> actForce(const Vector6<Scalar>& f_b) const {
    Vector6<Scalar> f_a;
    f_a.template head<3>() = rotate<K>(rotation, f_b.template head<3>());
    f_a.template tail<3>() = rotate<K>(rotation, f_b.template tail<3>());
    f_a.template tail<3>() += cross(translation, f_a.template head<3>());
    return f_a;
  }
  /// Force given in a (moment about a's origin) -> the same force in b (moment about b's origin).
  template <RotationKind K = RotationKind::kGeneral>
  GAIT_DYNAMICS_INLINE Vector6<Scalar> actInvForce(const Vector6<Scalar>& f_a) const {
    Vector6<Scalar> f_b;
    const Vector3<Scalar> moment_at_b = f_a.template tail<3>() - cross(translation, f_a.template head<3>());
    f_b.template head<3>() = rotateTransposed<K>(rotation, f_a.template head<3>());
    f_b.template tail<3>() = rotateTransposed<K>(rotation, moment_at_b);
    return f_b;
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
template <typename Scalar> GAIT_DYNAMICS_INLINE Vector6<Scalar> motionCross(const Vector6<Scalar>& v, const Vector6<Scalar>& m) {
  Vector6<Scalar> r;
  r.template head<3>() = cross(v.template tail<3>(), m.template head<3>()) + cross(v.template head<3>(), m.template tail<3>());
  r.template tail<3>() = cross(v.template tail<3>(), m.template tail<3>());
  return r;
}

/// Spatial cross product of a motion with a force: v x* f.
template <typename Scalar> GAIT_DYNAMICS_INLINE Vector6<Scalar> forceCross(const Vector6<Scalar>& v, const Vector6<Scalar>& f) {
  Vector6<Scalar> r;
  r.template head<3>() = cross(v.template tail<3>(), f.template head<3>());
  r.template tail<3>() = cross(v.template tail<3>(), f.template tail<3>()) + cross(v.template head<3>(), f.template head<3>());
  return r;
}

/// m += [0; axis · rate], the motion of a revolute joint (axis in the body frame). For an elementary
/// rotation (K ≠ kGeneral, axis = ±e_a) only entry a of the angular part changes: the products with the
/// axis's zeros are skipped, the values are the same.
template <RotationKind K, typename Scalar>
GAIT_DYNAMICS_INLINE void addJointMotion(Vector6<Scalar>& m, const Vector3<Scalar>& axis, const Scalar& rate) {
  if constexpr (K == RotationKind::kGeneral) {
    m.template tail<3>() += axis * rate;
  } else {
    constexpr int a = detail::kFixedAxis<K>;
    m[3 + a] += axis[a] * rate;
  }
}

/// v x [0; axis · rate]: the spatial cross product with a revolute joint's motion, for an elementary
/// rotation as the permutation it is (x × r e_a has entries x[c] r at b and −x[b] r at c).
template <RotationKind K, typename Scalar>
GAIT_DYNAMICS_INLINE Vector6<Scalar> crossJointMotion(const Vector6<Scalar>& v, const Vector3<Scalar>& axis,
                                                      const Scalar& rate) {
  if constexpr (K == RotationKind::kGeneral) {
    Vector6<Scalar> joint_motion;
    joint_motion.template head<3>().setZero();
    joint_motion.template tail<3>() = axis * rate;
    return motionCross(v, joint_motion);
  } else {
    constexpr int a = detail::kFixedAxis<K>, b = detail::kTurnedB<K>, c = detail::kTurnedC<K>;
    const Scalar signed_rate = axis[a] * rate;
    Vector6<Scalar> r;
    r[a] = Scalar(0);
    r[b] = v[c] * signed_rate;
    r[c] = -(v[b] * signed_rate);
    r[3 + a] = Scalar(0);
    r[3 + b] = v[3 + c] * signed_rate;
    r[3 + c] = -(v[3 + b] * signed_rate);
    return r;
  }
}

/// Spatial inertia of a rigid body in some frame: mass, centre of mass, rotational inertia about the COM.
template <typename Scalar> struct InertiaTpl {
  Scalar mass_kg = Scalar(0);
  Vector3<Scalar> com_m = Vector3<Scalar>::Zero();
  Matrix3<Scalar> inertia_com_kg_m2 = Matrix3<Scalar>::Zero();

  /// Momentum (force vector) of a body moving with spatial velocity v.
  GAIT_DYNAMICS_INLINE Vector6<Scalar> operator*(const Vector6<Scalar>& v) const {
    Vector6<Scalar> h;
    h.template head<3>() = mass_kg * (v.template head<3>() - cross(com_m, v.template tail<3>()));
    h.template tail<3>() = rotate(inertia_com_kg_m2, v.template tail<3>());  // a symmetric 3x3 times a vector
    h.template tail<3>() += cross(com_m, h.template head<3>());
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
    // Parallel-axis theorem: I_about_new_com = I_com - m skew(d)^2 = I_com + m ((d . d) I - d d^T).
    sum.inertia_com_kg_m2 = inertia_com_kg_m2 + other.inertia_com_kg_m2;
    sum.inertia_com_kg_m2.noalias() -= mass_kg * d1 * d1.transpose() + other.mass_kg * d2 * d2.transpose();
    sum.inertia_com_kg_m2.diagonal().array() += mass_kg * d1.squaredNorm() + other.mass_kg * d2.squaredNorm();
    return sum;
  }
  /// This inertia (given in b) expressed in a, given aMb whose rotation is of kind K.
  template <RotationKind K = RotationKind::kGeneral>
  GAIT_DYNAMICS_INLINE InertiaTpl transformed(const SE3Tpl<Scalar>& aMb) const {
    InertiaTpl r;
    r.mass_kg = mass_kg;
    r.com_m = aMb.act(com_m);
    // R I R^T = R (R I)^T, I being symmetric: two passes of R over three columns.
    Matrix3<Scalar> rotated;
    for (int k = 0; k < 3; ++k) rotated.row(k) = rotate<K>(aMb.rotation, inertia_com_kg_m2.col(k)).transpose();
    for (int k = 0; k < 3; ++k) r.inertia_com_kg_m2.col(k) = rotate<K>(aMb.rotation, rotated.col(k));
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
