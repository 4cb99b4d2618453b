#include "gait/physics/world.hpp"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "gait/dynamics/center_of_mass.hpp"
#include "gait/dynamics/crba.hpp"
#include "gait/dynamics/kinematics.hpp"

static_assert(sizeof(btScalar) == sizeof(double), "the physics check needs Bullet in double precision");

namespace gait::physics {
namespace {

constexpr double kMicrosecondsPerSecond = 1e6;
// Rounded box edges (Bullet's collision margin): small against the 9 mm sole, large enough for the
// box–box detector to stay robust.
constexpr double kBoxMarginM = 0.0005;
// The floor: a static box whose top face is the plane z = 0, large enough for any walk.
constexpr double kFloorHalfExtentM = 50.0;
constexpr double kFloorHalfThicknessM = 0.5;
// Collision groups: the robot's boxes touch the floor only.
constexpr int kFloorGroup = 1;
constexpr int kRobotGroup = 2;

btVector3 bt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d eigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btMatrix3x3 bt(const Eigen::Matrix3d& m) {
  return {m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1), m(2, 2)};
}
Eigen::Matrix3d eigen(const btMatrix3x3& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m[r][c];
  return out;
}
btTransform bt(const dynamics::SE3& placement) { return btTransform(bt(placement.rotation), bt(placement.translation)); }
dynamics::SE3 se3(const btTransform& t) { return {eigen(t.getBasis()), eigen(t.getOrigin())}; }

// A body's principal inertial frame in its own (joint) frame: Bullet wants a diagonal inertia about the
// centre of mass.
struct Principal {
  btTransform body_from_inertial;
  btVector3 diagonal;
};

Principal principal_frame(const dynamics::Inertia& inertia) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia.inertia_com_kg_m2);
  Eigen::Matrix3d axes = solver.eigenvectors();
  if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
  // A massless body (none on the Bioloid) still needs a positive inertia for Bullet's articulated solve.
  constexpr double kMinInertia = 1e-9;
  const Eigen::Vector3d d = solver.eigenvalues().cwiseMax(kMinInertia);
  return {btTransform(bt(axes), bt(inertia.com_m)), bt(d)};
}

// Bullet files a joint constraint under the simulation island of its link's own collider and drops it
// when the link has none (most of the Bioloid's links carry no box); every link of one multibody is in
// the base's island, so the constraints here name that one.
int base_island(const btMultiBody* body) {
  const btMultiBodyLinkCollider* collider = body->getBaseCollider();
  return collider != nullptr ? collider->getIslandTag() : -1;
}

// A mechanical stop of a joint (the URDF limits), filed under the base's island.
class StopConstraint final : public btMultiBodyJointLimitConstraint {
 public:
  StopConstraint(btMultiBody* body, int link, double lower_rad, double upper_rad)
      : btMultiBodyJointLimitConstraint(body, link, lower_rad, upper_rad) {}
  int getIslandIdA() const override { return base_island(m_bodyA); }
  int getIslandIdB() const override { return base_island(m_bodyB); }

  // A stop far from the joint costs solver work for nothing: its rows are made only when the joint could
  // reach it within the step (with a margin), which changes no motion.
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override {
    constexpr double kMarginRad = 0.02;
    const double q = m_bodyA->getJointPos(m_linkA);
    const double reach = std::abs(m_bodyA->getJointVel(m_linkA)) * info.m_timeStep + kMarginRad;
    if (q - m_lowerBound > reach && m_upperBound - q > reach) return;
    btMultiBodyJointLimitConstraint::createConstraintRows(rows, data, info);
  }
};

// The joint drive, solved with the contacts: one row on the joint's velocity whose impulse is
// damping × step × (target − velocity at the end of the step) — a soft constraint with compliance
// 1 / (damping × step), so the servo's torque–speed line is integrated implicitly.
//
// The row's velocity response to a unit impulse (M⁻¹ Jᵀ, J the joint's unit row) is the joint's column
// of the inverse mass matrix, which World::step computes for all joints at once before the solve
// (DriveResponse); Bullet's own route (fillMultiBodyConstraint) runs an articulated-body pass per row,
// the largest single cost of a step. The row is filled here as fillMultiBodyConstraint fills a
// one-body row without a position error.
class DriveConstraint final : public btMultiBodyJointMotor {
 public:
  DriveConstraint(btMultiBody* body, int link, const Eigen::MatrixXd& response)
      : btMultiBodyJointMotor(body, link, 0, 0.0, 0.0), response_(response) {
    finalizeMultiDof();
  }

  JointDrive drive;

  int getIslandIdA() const override { return base_island(m_bodyA); }
  int getIslandIdB() const override { return base_island(m_bodyB); }

  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override {
    if (!drive.engaged || drive.damping_nm_s_per_rad <= 0.0) return;
    const int dofs = m_bodyA->getNumDofs() + 6;
    const int dof = 6 + m_bodyA->getLink(m_linkA).m_dofOffset;
    const double* column = response_.col(dof).data();
    const double response = column[dof];  // J M^-1 J^T
    if (response <= 0.0) return;  // a joint the solver cannot move (never on a tree)

    btMultiBodySolverConstraint& row = rows.expandNonInitializing();
    row.m_multiBodyA = m_bodyA;
    row.m_multiBodyB = nullptr;
    row.m_linkA = m_linkA;
    row.m_linkB = -1;
    row.m_solverBodyIdA = row.m_solverBodyIdB = data.m_fixedBodyId;
    row.m_deltaVelAindex = m_bodyA->getCompanionId();
    if (row.m_deltaVelAindex < 0) {
      row.m_deltaVelAindex = data.m_deltaVelocities.size();
      m_bodyA->setCompanionId(row.m_deltaVelAindex);
      data.m_deltaVelocities.resize(data.m_deltaVelocities.size() + dofs);
    }
    row.m_jacAindex = data.m_jacobians.size();
    data.m_jacobians.resize(data.m_jacobians.size() + dofs);
    data.m_deltaVelocitiesUnitImpulse.resize(data.m_deltaVelocitiesUnitImpulse.size() + dofs);
    for (int i = 0; i < dofs; ++i) {
      data.m_jacobians[row.m_jacAindex + i] = i == dof ? 1.0 : 0.0;
      data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex + i] = column[i];
    }
    const btVector3 zero(0, 0, 0);
    row.m_relpos1CrossNormal = row.m_contactNormal1 = row.m_angularComponentA = zero;
    row.m_relpos2CrossNormal = row.m_contactNormal2 = row.m_angularComponentB = zero;
    row.m_friction = 0.0;
    row.m_appliedImpulse = 0.0;
    row.m_appliedPushImpulse = 0.0;
    row.m_rhsPenetration = 0.0;
    row.m_orgConstraint = this;
    row.m_orgDofIndex = 0;

    const double step_s = info.m_timeStep;
    const double velocity = m_bodyA->getVelocityVector()[dof];
    const double compliance = 1.0 / (drive.damping_nm_s_per_rad * step_s);
    const double inverse = 1.0 / (response + compliance);
    row.m_jacDiagABInv = inverse;
    row.m_rhs = (drive.target_velocity_rad_s - velocity) * inverse;
    row.m_cfm = compliance * inverse;
    row.m_lowerLimit = drive.min_torque_nm * step_s;
    row.m_upperLimit = drive.max_torque_nm * step_s;
  }

 private:
  const Eigen::MatrixXd& response_;
};

// The velocity response of the multibody to a unit generalised impulse, in Bullet's velocity
// coordinates (base angular velocity in the world, base centre-of-mass velocity in the world, joint
// rates): Bullet's inverse mass matrix. Computed from the description's mass matrix (dynamics::crba, in
// the base frame at the base origin), which is Bullet's in other coordinates: with v_bullet = T v_ours
// (and so f_ours = Tᵀ f_bullet), M_bullet⁻¹ = T M_ours⁻¹ Tᵀ. A joint's column (Tᵀ e_j = e_j) is a drive
// row's response; a contact row's response is M_bullet⁻¹ Jᵀ.
struct MassResponse {
  Eigen::LLT<Eigen::MatrixXd> factor;
  Eigen::MatrixXd ours;     // M_ours⁻¹
  Eigen::MatrixXd bullet;   // M_bullet⁻¹

  explicit MassResponse(int nv) : factor(nv), ours(nv, nv), bullet(nv, nv) {}

  void update(const dynamics::Model& model, dynamics::Data& data, const Eigen::VectorXd& q,
              const Eigen::Matrix3d& base_rotation, const Eigen::Vector3d& base_com) {
    factor.compute(dynamics::crba(model, data, q));
    ours.setIdentity();
    factor.solveInPlace(ours);
    // T on the left of every column of M_ours⁻¹, then (M_ours⁻¹ symmetric) on the left of every column
    // of the transpose: T M_ours⁻¹ Tᵀ.
    const auto to_bullet = [&](Eigen::MatrixXd& m) {
      for (Eigen::Index j = 0; j < m.cols(); ++j) {
        const Eigen::Vector3d linear = m.col(j).head<3>();
        const Eigen::Vector3d angular = m.col(j).segment<3>(3);
        m.col(j).head<3>() = base_rotation * angular;
        m.col(j).segment<3>(3) = base_rotation * (linear + angular.cross(base_com));
      }
    };
    bullet = ours;
    to_bullet(bullet);
    bullet.transposeInPlace();
    to_bullet(bullet);
  }
};

// Bullet's multibody solver with the contact rows' velocity response to a unit impulse (M⁻¹ Jᵀ) taken
// from MassResponse instead of one articulated-body pass per row (calcAccelerationDeltasMultiDof, the
// largest cost of a step with both feet down). Everything else of a row is Bullet's: its Jacobian
// (fillContactJacobianMultiDof), and the row filled as Bullet 3.24's convertMultiBodyContact and
// setupMultiBodyContactConstraint fill it for what this world uses — a multibody box on the static floor,
// no per-point CFM/ERP, stiffness or friction anchors, no rolling or spinning friction, no anisotropic
// friction, friction directions from btPlaneSpace1 (no caching). A manifold with anything else goes to
// Bullet's own conversion. With check_ set, every converted manifold is also converted by Bullet and the
// two row sets compared (check_error_); Bullet's copy is then discarded.
class ContactSolver final : public btMultiBodyConstraintSolver {
 public:
  explicit ContactSolver(const Eigen::MatrixXd& response) : response_(response) {}

  bool check_ = false;
  double check_error_ = 0.0;
  int check_rows_ = 0;

 protected:
  void convertContacts(btPersistentManifold** manifolds, int count, const btContactSolverInfo& info) override {
    for (int i = 0; i < count; ++i) {
      btPersistentManifold* manifold = manifolds[i];
      if (!ours_can_convert(*manifold, info)) {
        if (btMultiBodyLinkCollider::upcast(manifold->getBody0()) == nullptr &&
            btMultiBodyLinkCollider::upcast(manifold->getBody1()) == nullptr)
          convertContact(manifold, info);
        else
          convertMultiBodyContact(manifold, info);
        continue;
      }
      if (!check_) {
        convert(*manifold, info);
        continue;
      }
      const int normals = m_multiBodyNormalContactConstraints.size();
      const int frictions = m_multiBodyFrictionContactConstraints.size();
      convert(*manifold, info);
      compare_with_bullet(manifold, info, normals, frictions);
    }
    // The joint constraints (drives, stops) and their warm start, as Bullet converts them.
    btMultiBodyConstraintSolver::convertContacts(manifolds, 0, info);
  }

 private:
  static bool is_static_floor(const btSolverBody& body) {
    const btRigidBody* rb = body.m_originalBody;
    return rb == nullptr || (rb->getInvMass() == 0.0 && rb->getLinearVelocity().isZero() &&
                             rb->getAngularVelocity().isZero() && rb->getTotalForce().isZero() &&
                             rb->getTotalTorque().isZero());
  }

  bool ours_can_convert(const btPersistentManifold& manifold, const btContactSolverInfo& info) const {
    const auto* a = btMultiBodyLinkCollider::upcast(manifold.getBody0());
    const auto* b = btMultiBodyLinkCollider::upcast(manifold.getBody1());
    if ((a == nullptr) == (b == nullptr)) return false;  // exactly one multibody side
    const btCollisionObject* other = a != nullptr ? manifold.getBody1() : manifold.getBody0();
    const btRigidBody* rb = btRigidBody::upcast(other);
    if (rb == nullptr || rb->getInvMass() != 0.0 || !rb->getLinearVelocity().isZero() ||
        !rb->getAngularVelocity().isZero())
      return false;
    if (manifold.getBody0()->hasAnisotropicFriction(btCollisionObject::CF_ANISOTROPIC_FRICTION) ||
        manifold.getBody1()->hasAnisotropicFriction(btCollisionObject::CF_ANISOTROPIC_FRICTION))
      return false;
    if (info.m_solverMode & SOLVER_ENABLE_FRICTION_DIRECTION_CACHING) return false;
    constexpr int kUnhandled = BT_CONTACT_FLAG_HAS_CONTACT_CFM | BT_CONTACT_FLAG_HAS_CONTACT_ERP |
                               BT_CONTACT_FLAG_CONTACT_STIFFNESS_DAMPING | BT_CONTACT_FLAG_FRICTION_ANCHOR;
    for (int p = 0; p < manifold.getNumContacts(); ++p) {
      const btManifoldPoint& cp = manifold.getContactPoint(p);
      if ((cp.m_contactPointFlags & kUnhandled) != 0 || cp.m_combinedRollingFriction > 0 ||
          cp.m_combinedSpinningFriction > 0)
        return false;
    }
    return true;
  }

  // One manifold's rows, in Bullet's order: per point within the processing threshold a normal row, then
  // its friction rows along btPlaneSpace1's directions.
  void convert(btPersistentManifold& manifold, const btContactSolverInfo& info) {
    auto* object0 = const_cast<btCollisionObject*>(manifold.getBody0());
    auto* object1 = const_cast<btCollisionObject*>(manifold.getBody1());
    const auto* collider0 = btMultiBodyLinkCollider::upcast(object0);
    const auto* collider1 = btMultiBodyLinkCollider::upcast(object1);
    const int solver_body0 = collider0 != nullptr ? -1 : getOrInitSolverBody(*object0, info.m_timeStep);
    const int solver_body1 = collider1 != nullptr ? -1 : getOrInitSolverBody(*object1, info.m_timeStep);
    // The floor's solver body contributes nothing to a row (no inverse mass, no velocity); otherwise
    // Bullet's own conversion.
    if ((solver_body0 >= 0 && !is_static_floor(m_tmpSolverBodyPool[solver_body0])) ||
        (solver_body1 >= 0 && !is_static_floor(m_tmpSolverBodyPool[solver_body1]))) {
      convertMultiBodyContact(&manifold, info);
      return;
    }
    const auto start_row = [&](btMultiBodySolverConstraint& row, btManifoldPoint& cp) {
      row.m_orgConstraint = nullptr;
      row.m_orgDofIndex = -1;
      row.m_solverBodyIdA = solver_body0;
      row.m_solverBodyIdB = solver_body1;
      row.m_multiBodyA = collider0 != nullptr ? collider0->m_multiBody : nullptr;
      if (collider0 != nullptr) row.m_linkA = collider0->m_link;
      row.m_multiBodyB = collider1 != nullptr ? collider1->m_multiBody : nullptr;
      if (collider1 != nullptr) row.m_linkB = collider1->m_link;
      row.m_originalContactPoint = &cp;
    };
    const bool two_directions = (info.m_solverMode & SOLVER_USE_2_FRICTION_DIRECTIONS) != 0;
    for (int p = 0; p < manifold.getNumContacts(); ++p) {
      btManifoldPoint& cp = manifold.getContactPoint(p);
      if (cp.getDistance() > manifold.getContactProcessingThreshold()) {
        cp.m_appliedImpulse = 0;  // no warm start from a point out of reach
        cp.m_prevRHS = 0;
        continue;
      }
      const int normal_index = m_multiBodyNormalContactConstraints.size();
      btMultiBodySolverConstraint& normal = m_multiBodyNormalContactConstraints.expandNonInitializing();
      start_row(normal, cp);
      fill_row(normal, cp.m_normalWorldOnB, cp, info, false);
      normal.m_frictionIndex = m_multiBodyFrictionContactConstraints.size();

      btPlaneSpace1(cp.m_normalWorldOnB, cp.m_lateralFrictionDir1, cp.m_lateralFrictionDir2);
      cp.m_lateralFrictionDir1.normalize();
      cp.m_lateralFrictionDir2.normalize();
      for (int d = 0; d < (two_directions ? 2 : 1); ++d) {
        btMultiBodySolverConstraint& friction = m_multiBodyFrictionContactConstraints.expandNonInitializing();
        friction.m_frictionIndex = normal_index;
        start_row(friction, cp);
        fill_row(friction, d == 0 ? cp.m_lateralFrictionDir1 : cp.m_lateralFrictionDir2, cp, info, true);
      }
      if (two_directions && (info.m_solverMode & SOLVER_DISABLE_VELOCITY_DEPENDENT_FRICTION_DIRECTION))
        cp.m_contactPointFlags |= BT_CONTACT_FLAG_LATERAL_FRICTION_INITIALIZED;
    }
  }

  // The multibody side of a row: its slot in the solver's arrays, Bullet's Jacobian, our response.
  // Returns the offset of the row's Jacobian.
  int fill_multibody_side(btMultiBody* body, int link, const btVector3& point, const btVector3& direction,
                          int& delta_velocity_index) {
    const int dofs = body->getNumDofs() + 6;
    delta_velocity_index = body->getCompanionId();
    if (delta_velocity_index < 0) {
      delta_velocity_index = m_data.m_deltaVelocities.size();
      body->setCompanionId(delta_velocity_index);
      m_data.m_deltaVelocities.resize(m_data.m_deltaVelocities.size() + dofs);
    }
    const int jac = m_data.m_jacobians.size();
    m_data.m_jacobians.resize(jac + dofs);
    m_data.m_deltaVelocitiesUnitImpulse.resize(jac + dofs);
    body->fillContactJacobianMultiDof(link, point, direction, &m_data.m_jacobians[jac], m_data.scratch_r,
                                      m_data.scratch_v, m_data.scratch_m);
    Eigen::Map<const Eigen::VectorXd> j(&m_data.m_jacobians[jac], dofs);
    Eigen::Map<Eigen::VectorXd>(&m_data.m_deltaVelocitiesUnitImpulse[jac], dofs).noalias() = response_ * j;
    return jac;
  }

  void fill_row(btMultiBodySolverConstraint& row, const btVector3& normal, btManifoldPoint& cp,
                const btContactSolverInfo& info, bool friction) {
    btMultiBody* body_a = row.m_multiBodyA;
    btMultiBody* body_b = row.m_multiBodyB;
    const btVector3& point_a = cp.getPositionWorldOnA();
    const btVector3& point_b = cp.getPositionWorldOnB();
    const double relaxation = info.m_sor;
    const double cfm = (friction ? info.m_frictionCFM : info.m_globalCfm) / info.m_timeStep;
    const double erp = friction ? info.m_frictionERP : info.m_erp2;

    int dofs_a = 0, dofs_b = 0;
    double denominator_a = 0.0, denominator_b = 0.0, relative_velocity = 0.0;
    const btVector3 zero(0, 0, 0);
    if (body_a != nullptr) {
      const btVector3 origin = row.m_linkA < 0 ? body_a->getBasePos()
                                               : body_a->getLink(row.m_linkA).m_cachedWorldTransform.getOrigin();
      dofs_a = body_a->getNumDofs() + 6;
      row.m_jacAindex = fill_multibody_side(body_a, row.m_linkA, point_a, normal, row.m_deltaVelAindex);
      row.m_relpos1CrossNormal = (point_a - origin).cross(normal);
      row.m_contactNormal1 = normal;
    } else {
      const btVector3 origin = m_tmpSolverBodyPool[row.m_solverBodyIdA].getWorldTransform().getOrigin();
      row.m_relpos1CrossNormal = (point_a - origin).cross(normal);
      row.m_contactNormal1 = normal;
      row.m_angularComponentA = zero;  // the static floor
    }
    if (body_b != nullptr) {
      const btVector3 origin = row.m_linkB < 0 ? body_b->getBasePos()
                                               : body_b->getLink(row.m_linkB).m_cachedWorldTransform.getOrigin();
      dofs_b = body_b->getNumDofs() + 6;
      row.m_jacBindex = fill_multibody_side(body_b, row.m_linkB, point_b, -normal, row.m_deltaVelBindex);
      row.m_relpos2CrossNormal = -(point_b - origin).cross(normal);
      row.m_contactNormal2 = -normal;
    } else {
      const btVector3 origin = m_tmpSolverBodyPool[row.m_solverBodyIdB].getWorldTransform().getOrigin();
      row.m_relpos2CrossNormal = -(point_b - origin).cross(normal);
      row.m_contactNormal2 = -normal;
      row.m_angularComponentB = zero;
    }
    if (body_a != nullptr) {
      const double* jac = &m_data.m_jacobians[row.m_jacAindex];
      const double* delta = &m_data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex];
      for (int i = 0; i < dofs_a; ++i) denominator_a += jac[i] * delta[i];
    }
    if (body_b != nullptr) {
      const double* jac = &m_data.m_jacobians[row.m_jacBindex];
      const double* delta = &m_data.m_deltaVelocitiesUnitImpulse[row.m_jacBindex];
      for (int i = 0; i < dofs_b; ++i) denominator_b += jac[i] * delta[i];
    }
    const double d = denominator_a + denominator_b + cfm;
    row.m_jacDiagABInv = d > SIMD_EPSILON ? relaxation / d : 0.0;

    if (body_a != nullptr) {
      const double* jac = &m_data.m_jacobians[row.m_jacAindex];
      for (int i = 0; i < dofs_a; ++i) relative_velocity += body_a->getVelocityVector()[i] * jac[i];
    }
    if (body_b != nullptr) {
      const double* jac = &m_data.m_jacobians[row.m_jacBindex];
      for (int i = 0; i < dofs_b; ++i) relative_velocity += body_b->getVelocityVector()[i] * jac[i];
    }
    row.m_friction = cp.m_combinedFriction;
    double restitution = 0.0;
    if (!friction) {
      restitution = restitutionCurve(relative_velocity, cp.m_combinedRestitution, info.m_restitutionVelocityThreshold);
      if (restitution <= 0.0) restitution = 0.0;
    }
    // The rhs: the velocity error plus the share erp of the penetration (a gap closes within the step).
    const double distance = friction ? 0.0 : cp.getDistance() + info.m_linearSlop;
    double positional_error = 0.0;
    double velocity_error = restitution - relative_velocity;
    if (friction)
      positional_error = -distance * erp / info.m_timeStep;
    else if (distance > 0)
      velocity_error -= distance / info.m_timeStep;
    else
      positional_error = -distance * erp / info.m_timeStep;
    row.m_rhs = positional_error * row.m_jacDiagABInv + velocity_error * row.m_jacDiagABInv;
    row.m_rhsPenetration = 0.0;
    row.m_lowerLimit = friction ? -row.m_friction : 0.0;
    row.m_upperLimit = friction ? row.m_friction : 1e10f;
    row.m_cfm = cfm * row.m_jacDiagABInv;

    if (!(info.m_solverMode & SOLVER_USE_ARTICULATED_WARMSTARTING)) {
      row.m_appliedImpulse = 0.0;
      row.m_appliedPushImpulse = 0.0;
      return;
    }
    // Warm start: the normal row's last impulse scaled with its rhs, when the rhs changed little.
    row.m_appliedImpulse = 0.0;
    if (std::abs(cp.m_prevRHS) > 1e-5 && cp.m_prevRHS < 2 * row.m_rhs && row.m_rhs < 2 * cp.m_prevRHS) {
      row.m_appliedImpulse =
          friction ? 0.0 : cp.m_appliedImpulse / cp.m_prevRHS * row.m_rhs * info.m_articulatedWarmstartingFactor;
      if (row.m_appliedImpulse < 0) row.m_appliedImpulse = 0.0;
    }
    if (row.m_appliedImpulse != 0.0) {
      const double impulse = row.m_appliedImpulse;
      if (body_a != nullptr) {
        double* delta = &m_data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex];
        body_a->applyDeltaVeeMultiDof2(delta, impulse);
        applyDeltaVee(delta, impulse, row.m_deltaVelAindex, dofs_a);
      }
      if (body_b != nullptr) {
        double* delta = &m_data.m_deltaVelocitiesUnitImpulse[row.m_jacBindex];
        body_b->applyDeltaVeeMultiDof2(delta, impulse);
        applyDeltaVee(delta, impulse, row.m_deltaVelBindex, dofs_b);
      }
    }
  }

  // Converts the manifold again with Bullet's own code, compares its rows with ours (from normals and
  // frictions on), then drops Bullet's rows and undoes their warm start.
  void compare_with_bullet(btPersistentManifold* manifold, const btContactSolverInfo& info, int normals,
                           int frictions) {
    const int our_normals = m_multiBodyNormalContactConstraints.size();
    const int our_frictions = m_multiBodyFrictionContactConstraints.size();
    const int our_jacobians = m_data.m_jacobians.size();
    btAlignedObjectArray<btScalar> velocities_before = m_data.m_deltaVelocities;
    convertMultiBodyContact(manifold, info);
    const auto relative = [](double a, double b) {
      const double scale = std::max(std::abs(a), std::abs(b));
      return scale == 0.0 ? 0.0 : std::abs(a - b) / scale;
    };
    double worst = 0.0;
    if (m_multiBodyNormalContactConstraints.size() - our_normals != our_normals - normals ||
        m_multiBodyFrictionContactConstraints.size() - our_frictions != our_frictions - frictions)
      worst = std::numeric_limits<double>::infinity();
    const auto compare_rows = [&](const btMultiBodySolverConstraint& ours, const btMultiBodySolverConstraint& theirs,
                                  int friction_offset) {
      if (ours.m_multiBodyA != theirs.m_multiBodyA || ours.m_multiBodyB != theirs.m_multiBodyB ||
          ours.m_solverBodyIdA != theirs.m_solverBodyIdA || ours.m_solverBodyIdB != theirs.m_solverBodyIdB ||
          ours.m_originalContactPoint != theirs.m_originalContactPoint ||
          ours.m_frictionIndex + friction_offset != theirs.m_frictionIndex) {
        worst = std::numeric_limits<double>::infinity();
        return;
      }
      const auto compare_side = [&](btMultiBody* body, int our_jac, int their_jac, int our_dv, int their_dv) {
        if (body == nullptr) return;
        if (our_dv != their_dv) worst = std::numeric_limits<double>::infinity();
        const int dofs = body->getNumDofs() + 6;
        double scale = 0.0;
        for (int i = 0; i < dofs; ++i) scale = std::max(scale, std::abs(m_data.m_deltaVelocitiesUnitImpulse[their_jac + i]));
        for (int i = 0; i < dofs; ++i) {
          worst = std::max(worst, relative(m_data.m_jacobians[our_jac + i], m_data.m_jacobians[their_jac + i]));
          worst = std::max(worst, std::abs(m_data.m_deltaVelocitiesUnitImpulse[our_jac + i] -
                                           m_data.m_deltaVelocitiesUnitImpulse[their_jac + i]) / scale);
        }
      };
      compare_side(ours.m_multiBodyA, ours.m_jacAindex, theirs.m_jacAindex, ours.m_deltaVelAindex, theirs.m_deltaVelAindex);
      compare_side(ours.m_multiBodyB, ours.m_jacBindex, theirs.m_jacBindex, ours.m_deltaVelBindex, theirs.m_deltaVelBindex);
      for (int k = 0; k < 3; ++k) {
        worst = std::max(worst, relative(ours.m_contactNormal1[k], theirs.m_contactNormal1[k]));
        worst = std::max(worst, relative(ours.m_contactNormal2[k], theirs.m_contactNormal2[k]));
        worst = std::max(worst, relative(ours.m_relpos1CrossNormal[k], theirs.m_relpos1CrossNormal[k]));
        worst = std::max(worst, relative(ours.m_relpos2CrossNormal[k], theirs.m_relpos2CrossNormal[k]));
      }
      for (const auto& [a, b] : {std::pair<double, double>{ours.m_jacDiagABInv, theirs.m_jacDiagABInv},
                                 {ours.m_rhs, theirs.m_rhs}, {ours.m_cfm, theirs.m_cfm},
                                 {ours.m_lowerLimit, theirs.m_lowerLimit}, {ours.m_upperLimit, theirs.m_upperLimit},
                                 {ours.m_appliedImpulse, theirs.m_appliedImpulse}, {ours.m_friction, theirs.m_friction},
                                 {ours.m_rhsPenetration, theirs.m_rhsPenetration}})
        worst = std::max(worst, relative(a, b));
      ++check_rows_;
    };
    if (std::isfinite(worst)) {
      for (int k = 0; k < our_normals - normals; ++k)
        compare_rows(m_multiBodyNormalContactConstraints[normals + k], m_multiBodyNormalContactConstraints[our_normals + k],
                     our_frictions - frictions);
      for (int k = 0; k < our_frictions - frictions; ++k)
        compare_rows(m_multiBodyFrictionContactConstraints[frictions + k],
                     m_multiBodyFrictionContactConstraints[our_frictions + k], our_normals - normals);
    }
    check_error_ = std::max(check_error_, worst);
    // Undo Bullet's copy: its warm start on the multibody, its rows and their slots.
    for (int k = our_normals; k < m_multiBodyNormalContactConstraints.size(); ++k) {
      const btMultiBodySolverConstraint& row = m_multiBodyNormalContactConstraints[k];
      if (row.m_appliedImpulse == 0.0) continue;
      if (row.m_multiBodyA != nullptr)
        row.m_multiBodyA->applyDeltaVeeMultiDof2(&m_data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex], -row.m_appliedImpulse);
      if (row.m_multiBodyB != nullptr)
        row.m_multiBodyB->applyDeltaVeeMultiDof2(&m_data.m_deltaVelocitiesUnitImpulse[row.m_jacBindex], -row.m_appliedImpulse);
    }
    m_multiBodyNormalContactConstraints.resize(our_normals);
    m_multiBodyFrictionContactConstraints.resize(our_frictions);
    m_data.m_jacobians.resize(our_jacobians);
    m_data.m_deltaVelocitiesUnitImpulse.resize(our_jacobians);
    m_data.m_deltaVelocities = velocities_before;
  }

  const Eigen::MatrixXd& response_;
};

}  // namespace

struct World::Bullet {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  // Scratch for the description's kinematics; data.oMi holds the world placements of the current state
  // while placements_current (one forward-kinematics pass per state, however many frames are asked for).
  dynamics::Data data;
  Eigen::VectorXd q;
  bool placements_current = false;
  MassResponse response;
  ContactSolver solver{response.bullet};
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};

  btBoxShape floor_shape{btVector3(kFloorHalfExtentM, kFloorHalfExtentM, kFloorHalfThicknessM)};
  std::unique_ptr<btRigidBody> floor;

  std::unique_ptr<btMultiBody> body;
  std::vector<Principal> principal;  // per multibody body
  std::vector<std::unique_ptr<btBoxShape>> boxes;
  std::vector<std::unique_ptr<btCompoundShape>> compounds;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<StopConstraint>> limits;
  std::vector<std::unique_ptr<DriveConstraint>> drives;
  // Box corners per body, in the body frame, for placing the robot on the floor.
  std::vector<std::vector<Eigen::Vector3d>> corners;

  explicit Bullet(const dynamics::Model& model)
      : data(model), q(dynamics::neutralConfiguration(model)), response(model.nv) {}

  ~Bullet() {
    for (auto& drive : drives) world.removeMultiBodyConstraint(drive.get());
    for (auto& limit : limits) world.removeMultiBodyConstraint(limit.get());
    for (auto& collider : colliders) world.removeCollisionObject(collider.get());
    if (body) world.removeMultiBody(body.get());
    if (floor) world.removeRigidBody(floor.get());
  }
};

World::World(const robot::Robot& robot, const WorldParameters& parameters)
    : robot_(robot), parameters_(parameters), bullet_(std::make_unique<Bullet>(robot.biped.model)) {
  const dynamics::Model& model = robot.biped.model;
  Bullet& b = *bullet_;
  b.world.setGravity(btVector3(0, 0, -parameters.gravity_m_s2));
  btContactSolverInfo& info = b.world.getSolverInfo();
  info.m_numIterations = parameters.solver_iterations;
  info.m_erp = parameters.contact_erp;
  info.m_erp2 = parameters.contact_erp;
  info.m_restitution = 0.0;
  // Two friction directions per contact point: friction that does not prefer the sliding direction.
  // Bullet clips the pair to a circle of radius mu * normal impulse (its implicit cone), unless
  // SOLVER_DISABLE_IMPLICIT_CONE_FRICTION is set.
  info.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
  // The contacts' normal rows start from their last impulse (scaled by Bullet's default 0.85), so that
  // fewer sweeps converge as far (WorldParameters::solver_iterations).
  info.m_solverMode |= SOLVER_USE_ARTICULATED_WARMSTARTING;

  // The floor.
  btTransform floor_pose;
  floor_pose.setIdentity();
  floor_pose.setOrigin(btVector3(0, 0, -kFloorHalfThicknessM));
  btRigidBody::btRigidBodyConstructionInfo floor_info(0.0, nullptr, &b.floor_shape);
  floor_info.m_startWorldTransform = floor_pose;
  floor_info.m_friction = 1.0;  // Bullet multiplies: the robot's coefficient is the pair's
  floor_info.m_restitution = 0.0;
  b.floor = std::make_unique<btRigidBody>(floor_info);
  b.world.addRigidBody(b.floor.get(), kFloorGroup, kRobotGroup);

  // The multibody: body 0 floats, bodies 1..n are revolute links.
  const int links = model.joint_count();
  // Bullet's link i - 1 is body i, its one velocity coordinate the description's 6 + (i - 1).
  for (int i = 1; i <= links; ++i)
    if (model.bodies[static_cast<std::size_t>(i)].idx_v != 5 + i || model.bodies[static_cast<std::size_t>(i)].parent >= i)
      throw std::invalid_argument("World: the description's bodies are not in tree order with one coordinate each");
  b.principal.reserve(model.bodies.size());
  for (const auto& body : model.bodies) {
    b.principal.push_back(principal_frame(body.inertia));
    total_mass_kg_ += body.inertia.mass_kg;
  }
  b.body = std::make_unique<btMultiBody>(links, model.bodies[0].inertia.mass_kg, b.principal[0].diagonal, false, false);
  btMultiBody& mb = *b.body;
  for (int i = 1; i <= links; ++i) {
    const auto& body = model.bodies[static_cast<std::size_t>(i)];
    const Principal& self = b.principal[static_cast<std::size_t>(i)];
    const Principal& parent = b.principal[static_cast<std::size_t>(body.parent)];
    // As Bullet's own URDF importer lays a link out: the joint frame seen from the parent's inertial
    // frame, and this body's frame seen from its inertial frame.
    const btTransform in_parent = parent.body_from_inertial.inverse() * bt(body.joint_placement);
    const btTransform in_self = self.body_from_inertial.inverse();
    const btQuaternion parent_to_self = in_self.getRotation() * in_parent.getRotation().inverse();
    mb.setupRevolute(i - 1, body.inertia.mass_kg, self.diagonal, body.parent - 1, parent_to_self,
                     quatRotate(in_self.getRotation(), bt(body.axis)), in_parent.getOrigin(), -in_self.getOrigin(),
                     true);
  }
  mb.finalizeMultiDof();
  mb.setLinearDamping(0.0);
  mb.setAngularDamping(0.0);
  mb.setUseGyroTerm(true);
  mb.setHasSelfCollision(false);
  mb.setCanSleep(false);
  b.world.addMultiBody(&mb);

  // Box collision shapes, in each body's inertial frame.
  b.corners.resize(model.bodies.size());
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    std::unique_ptr<btCompoundShape> compound;
    for (const robot::CollisionBox& box : robot.model.boxes) {
      const int frame = model.frame_index(box.link);
      if (frame < 0 || model.frames[static_cast<std::size_t>(frame)].body != static_cast<int>(i)) continue;
      const dynamics::SE3 in_body = model.frames[static_cast<std::size_t>(frame)].placement * box.placement;
      if (!compound) compound = std::make_unique<btCompoundShape>();
      auto shape = std::make_unique<btBoxShape>(bt(Eigen::Vector3d(box.size_m / 2.0)));
      shape->setMargin(kBoxMarginM);
      compound->addChildShape(b.principal[i].body_from_inertial.inverse() * bt(in_body), shape.get());
      b.boxes.push_back(std::move(shape));
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d sign((corner & 1) ? 1 : -1, (corner & 2) ? 1 : -1, (corner & 4) ? 1 : -1);
        b.corners[i].push_back(in_body.act(sign.cwiseProduct(box.size_m / 2.0)));
      }
    }
    if (!compound) continue;
    auto collider = std::make_unique<btMultiBodyLinkCollider>(&mb, static_cast<int>(i) - 1);
    collider->setCollisionShape(compound.get());
    collider->setFriction(parameters.friction);
    collider->setRestitution(0.0);
    if (i == 0)
      mb.setBaseCollider(collider.get());
    else
      mb.getLink(static_cast<int>(i) - 1).m_collider = collider.get();
    b.world.addCollisionObject(collider.get(), kRobotGroup, kFloorGroup);
    b.compounds.push_back(std::move(compound));
    b.colliders.push_back(std::move(collider));
  }

  // The mechanical stops (the URDF's limits) and one drive per joint.
  for (int i = 1; i <= links; ++i) {
    const auto& body = model.bodies[static_cast<std::size_t>(i)];
    b.limits.push_back(std::make_unique<StopConstraint>(&mb, i - 1, body.lower_rad, body.upper_rad));
    b.world.addMultiBodyConstraint(b.limits.back().get());
    b.drives.push_back(std::make_unique<DriveConstraint>(&mb, i - 1, b.response.bullet));
    b.world.addMultiBodyConstraint(b.drives.back().get());
  }
  place_standing(Eigen::VectorXd::Zero(links));
}

World::~World() = default;

int World::joint_count() const { return bullet_->body->getNumLinks(); }
double World::step_s() const { return parameters_.step_us / kMicrosecondsPerSecond; }

namespace {

// The lowest z of any box corner with the base at base_placement and the joints as in data (after a
// forward kinematics pass with the base at identity).
double lowest_corner_z(const std::vector<std::vector<Eigen::Vector3d>>& corners, const dynamics::Data& data,
                       const dynamics::SE3& base_placement) {
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < corners.size(); ++i)
    for (const Eigen::Vector3d& corner : corners[i])
      lowest = std::min(lowest, base_placement.act(data.oMi[i].act(corner)).z());
  return lowest;
}

}  // namespace

void World::place_standing(const Eigen::VectorXd& q_rad) {
  const dynamics::Model& model = robot_.biped.model;
  Bullet& b = *bullet_;
  if (q_rad.size() != model.joint_count()) throw std::invalid_argument("place_standing: wrong joint count");
  Eigen::VectorXd q = dynamics::neutralConfiguration(model);
  q.tail(model.joint_count()) = q_rad;
  dynamics::forwardKinematics(model, b.data, q);
  dynamics::updateFramePlacements(model, b.data);
  const dynamics::SE3& right_sole = b.data.oMf[static_cast<std::size_t>(robot_.biped.right_sole)];
  dynamics::SE3 base(right_sole.rotation.transpose(), Eigen::Vector3d::Zero());
  base.translation.z() = -lowest_corner_z(b.corners, b.data, base);

  btMultiBody& mb = *b.body;
  mb.setBaseWorldTransform(bt(base) * b.principal[0].body_from_inertial);
  mb.setBaseVel(btVector3(0, 0, 0));
  mb.setBaseOmega(btVector3(0, 0, 0));
  for (int j = 0; j < mb.getNumLinks(); ++j) {
    mb.setJointPos(j, q_rad[j]);
    mb.setJointVel(j, 0.0);
  }
  btAlignedObjectArray<btQuaternion> rotations;
  btAlignedObjectArray<btVector3> origins;
  mb.forwardKinematics(rotations, origins);
  mb.updateCollisionObjectWorldTransforms(rotations, origins);
  b.placements_current = false;
  contacts_.clear();
}

void World::tilt(double roll_rad, double pitch_rad) {
  const dynamics::Model& model = robot_.biped.model;
  Bullet& b = *bullet_;
  btMultiBody& mb = *b.body;
  const dynamics::SE3 base = base_placement();
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX())).toRotationMatrix();
  dynamics::SE3 tilted(turn * base.rotation, turn * base.translation);
  Eigen::VectorXd q = dynamics::neutralConfiguration(model);
  for (int j = 0; j < mb.getNumLinks(); ++j) q[7 + j] = mb.getJointPos(j);
  dynamics::forwardKinematics(model, b.data, q);
  tilted.translation.z() -= lowest_corner_z(b.corners, b.data, tilted);
  mb.setBaseWorldTransform(bt(tilted) * b.principal[0].body_from_inertial);
  btAlignedObjectArray<btQuaternion> rotations;
  btAlignedObjectArray<btVector3> origins;
  mb.forwardKinematics(rotations, origins);
  mb.updateCollisionObjectWorldTransforms(rotations, origins);
  b.placements_current = false;
}

void World::set_drive(int joint, const JointDrive& drive) {
  bullet_->drives.at(static_cast<std::size_t>(joint))->drive = drive;
}

void World::push_base(const Eigen::Vector3d& force_n) { bullet_->body->addBaseForce(bt(force_n)); }

namespace {
// The description's configuration vector for the world's state: base position, quaternion (x y z w), joints.
void configuration(const btMultiBody& mb, const dynamics::SE3& base, Eigen::VectorXd& q) {
  q.head<3>() = base.translation;
  const Eigen::Quaterniond orientation(base.rotation);
  q[3] = orientation.x();
  q[4] = orientation.y();
  q[5] = orientation.z();
  q[6] = orientation.w();
  for (int j = 0; j < mb.getNumLinks(); ++j) q[7 + j] = mb.getJointPos(j);
}
}  // namespace

void World::update_drive_response() const {
  Bullet& b = *bullet_;
  const dynamics::SE3 base = base_placement();
  configuration(*b.body, base, b.q);
  b.response.update(robot_.biped.model, b.data, b.q, base.rotation, robot_.biped.model.bodies[0].inertia.com_m);
}

double World::drive_response_error() const {
  update_drive_response();
  const Bullet& b = *bullet_;
  const int dofs = b.body->getNumDofs() + 6;
  btAlignedObjectArray<btScalar> unit, delta, scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
  // Bullet's response reads the articulated inertias of its last dynamics pass: one for this state,
  // with a zero step so that no velocity changes.
  b.body->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, scratch_r, scratch_v, scratch_m, false, false, false);
  unit.resize(dofs, 0.0);
  delta.resize(dofs, 0.0);
  double worst = 0.0;
  for (int j = 0; j < b.body->getNumLinks(); ++j) {
    const int dof = 6 + b.body->getLink(j).m_dofOffset;
    unit[dof] = 1.0;
    b.body->calcAccelerationDeltasMultiDof(&unit[0], &delta[0], scratch_r, scratch_v);
    unit[dof] = 0.0;
    double scale = 0.0, error = 0.0;
    for (int i = 0; i < dofs; ++i) {
      scale = std::max(scale, std::abs(delta[i]));
      error = std::max(error, std::abs(delta[i] - b.response.bullet(i, dof)));
    }
    worst = std::max(worst, error / scale);
  }
  return worst;
}

double World::contact_row_error(int steps) {
  Bullet& b = *bullet_;
  b.solver.check_ = true;
  b.solver.check_error_ = 0.0;
  b.solver.check_rows_ = 0;
  for (int n = 0; n < steps; ++n) step();
  b.solver.check_ = false;
  // No row compared is a failed check, not a pass.
  return b.solver.check_rows_ > 0 ? b.solver.check_error_ : std::numeric_limits<double>::infinity();
}

void World::step() {
  Bullet& b = *bullet_;
  // The drives' responses for this step's configuration (positions move only after the solve).
  update_drive_response();
  const double dt = step_s();
  // One step of exactly dt: no sub-stepping, no interpolation.
  b.world.stepSimulation(dt, 0, dt);
  b.placements_current = false;
  time_us_ += parameters_.step_us;
  collect_contacts();
}

void World::collect_contacts() {
  contacts_.clear();
  Bullet& b = *bullet_;
  const double dt = step_s();
  const int manifolds = b.dispatcher.getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* manifold = b.dispatcher.getManifoldByIndexInternal(m);
    const bool robot_is_a = manifold->getBody1() == b.floor.get();
    if (!robot_is_a && manifold->getBody0() != b.floor.get()) continue;
    const auto* collider = btMultiBodyLinkCollider::upcast(robot_is_a ? manifold->getBody0() : manifold->getBody1());
    if (collider == nullptr) continue;
    // The normal points from body 1 to body 0; the solver's impulses act on body 0 along it and along the
    // friction directions.
    const double sign = robot_is_a ? 1.0 : -1.0;
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      const btManifoldPoint& point = manifold->getContactPoint(p);
      if (point.m_appliedImpulse == 0.0) continue;
      const btVector3 impulse = point.m_normalWorldOnB * point.m_appliedImpulse +
                                point.m_lateralFrictionDir1 * point.m_appliedImpulseLateral1 +
                                point.m_lateralFrictionDir2 * point.m_appliedImpulseLateral2;
      GroundContact contact;
      contact.body = collider->m_link + 1;
      contact.point_m = eigen(robot_is_a ? point.getPositionWorldOnB() : point.getPositionWorldOnA());
      contact.point_m.z() = 0.0;
      contact.force_n = sign * eigen(impulse) / dt;
      contacts_.push_back(contact);
    }
  }
}

double World::joint_angle_rad(int joint) const { return bullet_->body->getJointPos(joint); }
double World::joint_rate_rad_s(int joint) const { return bullet_->body->getJointVel(joint); }
double World::drive_torque_nm(int joint) const {
  auto& drive = *bullet_->drives.at(static_cast<std::size_t>(joint));
  if (!drive.drive.engaged) return 0.0;
  return drive.getAppliedImpulse(0) / step_s();
}

dynamics::SE3 World::base_placement() const {
  return se3(bullet_->body->getBaseWorldTransform() * bullet_->principal[0].body_from_inertial.inverse());
}

Eigen::Vector3d World::base_angular_velocity_local() const {
  return base_placement().rotation.transpose() * eigen(bullet_->body->getBaseOmega());
}

Eigen::Vector3d World::base_linear_velocity() const { return eigen(bullet_->body->getBaseVel()); }


dynamics::SE3 World::frame_placement(int frame) const {
  Bullet& b = *bullet_;
  if (!b.placements_current) {
    configuration(*b.body, base_placement(), b.q);
    dynamics::forwardKinematics(robot_.biped.model, b.data, b.q);
    b.placements_current = true;
  }
  return dynamics::framePlacement(robot_.biped.model, b.data, frame);
}

dynamics::SE3 World::bullet_body_placement(int body) const {
  const Bullet& b = *bullet_;
  const btTransform inertial = body == 0 ? b.body->getBaseWorldTransform()
                                         : b.body->getLink(body - 1).m_cachedWorldTransform;
  return se3(inertial * b.principal[static_cast<std::size_t>(body)].body_from_inertial.inverse());
}

Eigen::Vector3d World::center_of_mass_m() const {
  Bullet& b = *bullet_;
  configuration(*b.body, base_placement(), b.q);
  const Eigen::Vector3d com = dynamics::centerOfMass(robot_.biped.model, b.data, b.q);
  b.placements_current = true;  // centerOfMass ran the forward kinematics of this state
  return com;
}

}  // namespace gait::physics
