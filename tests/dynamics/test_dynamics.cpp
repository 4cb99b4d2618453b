// gait_dynamics on its own terms: second routes to the same quantities, physical checks of the contact
// dynamics, exact derivatives against finite differences, no heap allocation, and bad-input errors.
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/Core>  // must precede unsupported/Eigen/AutoDiff
#include <gtest/gtest.h>
#include <unsupported/Eigen/AutoDiff>

#include "gait/dynamics/center_of_mass.hpp"
#include "gait/dynamics/contact.hpp"
#include "gait/dynamics/crba.hpp"
#include "gait/dynamics/rnea.hpp"
#include "gait/robot/robot.hpp"

#include "../common/allocation_counter.hpp"  // this binary's operator new counts

namespace gd = gait::dynamics;
using Eigen::VectorXd;

namespace {

constexpr double kGravity_m_s2 = 9.81;
constexpr double kExactTol = 1e-9;      // identities that hold to round-off (relative)
constexpr double kPositionTol_m = 1e-9;  // ZMP vs COM projection
constexpr double kFdStep = 1e-6;        // central finite-difference step (rad)
constexpr double kFdTol = 1e-6;         // relative agreement of AD and central differences
constexpr double kRateSpread = 2.0;     // random joint rates (rad/s) and base twist
constexpr double kAccelSpread = 10.0;   // random joint accelerations (rad/s^2)
constexpr unsigned kSeed = 12345;
constexpr int kRandomStates = 10;
// A symmetric crouch keeps both feet flat and fixed: hip -t, knee 2t, ankle -t on both legs.
constexpr double kCrouch_rad = 0.3, kCrouchRate_rad_s = 0.5, kCrouchAccel_rad_s2 = -1.0;

std::string urdfPath() { return GAIT_BIOLOID_URDF; }

class Dynamics : public ::testing::Test {
 protected:
  Dynamics() : biped_(gait::robot::load_robot(urdfPath(), GAIT_BIOLOID_SERVO_MAP).biped), rng_(kSeed) {}

  const gd::Model& model() const { return biped_.model; }
  int nj() const { return biped_.joint_count(); }
  int joint(const std::string& name) const { return model().bodies[model().body_index(name)].idx_v - 6; }

  VectorXd randomJoints() {
    VectorXd q(nj());
    for (int k = 0; k < nj(); ++k) {
      const gd::BodyTpl<double>& b = model().bodies[k + 1];
      q[k] = std::uniform_real_distribution<double>(b.lower_rad, b.upper_rad)(rng_);
    }
    return q;
  }
  VectorXd randomVector(int n, double spread) {
    std::normal_distribution<double> normal(0.0, spread);
    VectorXd x(n);
    for (int k = 0; k < n; ++k) x[k] = normal(rng_);
    return x;
  }
  VectorXd randomConfiguration() {
    VectorXd q = gd::neutralConfiguration(model());
    q.head<3>() = randomVector(3, 0.1);
    Eigen::Vector4d quat = randomVector(4, 1.0);
    q.segment<4>(3) = quat.normalized();
    q.tail(nj()) = randomJoints();
    return q;
  }
  // Both legs crouched by t: hip pitch -t, knee 2t, ankle pitch -t (feet stay flat and fixed).
  void crouch(VectorXd& x, double t) const {
    for (const char* side : {"r_", "l_"}) {
      x[joint(std::string(side) + "hip_swing_joint")] = -t;
      x[joint(std::string(side) + "knee_joint")] = 2 * t;
      x[joint(std::string(side) + "ankle_swing_joint")] = -t;
    }
  }
  gd::SE3 soleAtOrigin() const { return gd::SE3(); }

  gd::Biped biped_;
  std::mt19937 rng_;
};

// Protects RNEA against CRBA (a second route): rnea(q, v, a) == A(q) a + rnea(q, v, 0).
TEST_F(Dynamics, RneaEqualsMassMatrixTimesAccelerationPlusBias) {
  gd::Data data(model());
  for (int i = 0; i < kRandomStates; ++i) {
    const VectorXd q = randomConfiguration();
    const VectorXd v = randomVector(model().nv, kRateSpread), a = randomVector(model().nv, kAccelSpread);
    const VectorXd zero_a = VectorXd::Zero(model().nv);
    const VectorXd bias = gd::rnea(model(), data, q, v, zero_a);
    const Eigen::MatrixXd A = gd::crba(model(), data, q);
    const VectorXd tau = gd::rnea(model(), data, q, v, a);
    EXPECT_LE((tau - (A * a + bias)).norm(), kExactTol * tau.norm());
  }
}

// Protects the mass matrix's physics: symmetric and positive definite at any configuration.
TEST_F(Dynamics, MassMatrixIsSymmetricPositiveDefinite) {
  gd::Data data(model());
  for (int i = 0; i < kRandomStates; ++i) {
    const Eigen::MatrixXd A = gd::crba(model(), data, randomConfiguration());
    EXPECT_LE((A - A.transpose()).norm(), kExactTol * A.norm());
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(A).info(), Eigen::Success);
  }
}

// Protects the acceptance check: standing still in double support, the feet carry m g and the
// ZMP is the ground projection of the centre of mass.
TEST_F(Dynamics, StandingInDoubleSupportCarriesWeightWithZmpUnderCom) {
  gd::ContactData cd(model());
  const VectorXd zero = VectorXd::Zero(nj());
  const gd::ContactSolution& s = gd::contactInverseDynamics(biped_, cd, gd::Support::kDouble, soleAtOrigin(), zero, zero, zero);
  const double weight_n = model().total_mass() * kGravity_m_s2;
  EXPECT_NEAR(s.right.normal_force_n + s.left.normal_force_n, weight_n, kExactTol * weight_n);
  EXPECT_TRUE(s.right.in_contact && s.left.in_contact);
  EXPECT_GT(s.right.normal_force_n, 0.0);
  EXPECT_GT(s.left.normal_force_n, 0.0);
  gd::Data data(model());
  VectorXd q = gd::neutralConfiguration(model());
  q.head<3>() = s.base_pose.translation;
  q.segment<4>(3) = Eigen::Quaterniond(s.base_pose.rotation).coeffs();
  const Eigen::Vector3d com = gd::centerOfMass(model(), data, q);
  EXPECT_NEAR(s.zmp_world_m.x(), com.x(), kPositionTol_m);
  EXPECT_NEAR(s.zmp_world_m.y(), com.y(), kPositionTol_m);
  EXPECT_NEAR((s.right.wrench_world + s.left.wrench_world).head<2>().norm(), 0.0, kExactTol * weight_n);
}

// Protects single support statics: in any still pose on one foot, that foot carries m g under the COM.
TEST_F(Dynamics, StillOnOneFootCarriesWeightWithZmpUnderCom) {
  gd::ContactData cd(model());
  gd::Data data(model());
  const VectorXd zero = VectorXd::Zero(nj());
  const double weight_n = model().total_mass() * kGravity_m_s2;
  for (gd::Support support : {gd::Support::kRight, gd::Support::kLeft}) {
    const VectorXd q_b = randomJoints();
    const gd::ContactSolution& s = gd::contactInverseDynamics(biped_, cd, support, soleAtOrigin(), q_b, zero, zero);
    const gd::FootContactTpl<double>& stance = support == gd::Support::kRight ? s.right : s.left;
    EXPECT_NEAR(stance.normal_force_n, weight_n, kExactTol * weight_n);
    EXPECT_NEAR(stance.friction_ratio, 0.0, kExactTol);
    VectorXd q(model().nq);
    q << s.base_pose.translation, Eigen::Quaterniond(s.base_pose.rotation).coeffs(), q_b;
    const Eigen::Vector3d com = gd::centerOfMass(model(), data, q);
    EXPECT_NEAR(s.zmp_world_m.x(), com.x(), kPositionTol_m);
    EXPECT_NEAR(s.zmp_world_m.y(), com.y(), kPositionTol_m);
  }
}

// Protects the capture point's inputs (the filter's capture-point rows and dense check): the centre of
// mass and its velocity read off the placements and body velocities that contact inverse dynamics leaves
// equal centerOfMass and the central difference of it along the joint motion, with the stance sole held
// still, in both single supports.
TEST_F(Dynamics, CentreOfMassVelocityMatchesFiniteDifferences) {
  gd::ContactData cd(model());
  gd::Data data(model());
  const VectorXd zero = VectorXd::Zero(nj());
  constexpr double kStepS = 1e-6;
  const auto com_at = [&](gd::Support support, const VectorXd& q_b) {
    const gd::ContactSolution& s = gd::contactInverseDynamics(biped_, cd, support, soleAtOrigin(), q_b, zero, zero);
    VectorXd q(model().nq);
    q << s.base_pose.translation, Eigen::Quaterniond(s.base_pose.rotation).coeffs(), q_b;
    return Eigen::Vector3d(gd::centerOfMass(model(), data, q));
  };
  for (gd::Support support : {gd::Support::kRight, gd::Support::kLeft}) {
    const VectorXd q_b = randomJoints(), qd_b = randomVector(nj(), kRateSpread);
    gd::contactInverseDynamics(biped_, cd, support, soleAtOrigin(), q_b, qd_b, zero);
    Eigen::Vector3d com, com_velocity;
    gd::centerOfMassState(model(), cd.data, com, com_velocity);
    EXPECT_LT((com - com_at(support, q_b)).norm(), kPositionTol_m);
    const Eigen::Vector3d difference =
        (com_at(support, q_b + kStepS * qd_b) - com_at(support, q_b - kStepS * qd_b)) / (2.0 * kStepS);
    EXPECT_LT((com_velocity - difference).norm(), 1e-6) << gd::supportName(support);
  }
}

// Protects eq (11): the torques equal M^T (A q_a + H) with M = [-J_ru^-1 J_rb; I], the paper's own form.
TEST_F(Dynamics, SingleSupportTorquesEqualPapersProjectedForm) {
  gd::ContactData cd(model());
  gd::Data data(model());
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model().nv);
  for (int i = 0; i < kRandomStates; ++i) {
    const VectorXd q_b = randomJoints(), qd_b = randomVector(nj(), kRateSpread), qdd_b = randomVector(nj(), kAccelSpread);
    const gd::ContactSolution& s = gd::contactInverseDynamics(biped_, cd, gd::Support::kRight, soleAtOrigin(), q_b, qd_b, qdd_b);
    VectorXd q(model().nq), v(model().nv), a(model().nv);
    q << s.base_pose.translation, Eigen::Quaterniond(s.base_pose.rotation).coeffs(), q_b;
    v << s.base_velocity, qd_b;
    a << s.base_acceleration, qdd_b;
    gd::forwardKinematics(model(), data, q);
    gd::frameJacobianWorldAligned(model(), data, biped_.right_sole, J);
    Eigen::MatrixXd projection(model().nv, nj());
    projection.topRows(6) = -J.leftCols(6).partialPivLu().solve(J.rightCols(nj()));
    projection.bottomRows(nj()).setIdentity();
    const Eigen::MatrixXd A = gd::crba(model(), data, q);
    const VectorXd zero_a = VectorXd::Zero(model().nv);
    const VectorXd H = gd::rnea(model(), data, q, v, zero_a);
    const VectorXd tau_paper = projection.transpose() * (A * a + H);
    EXPECT_LE((s.tau_nm - tau_paper).norm(), kExactTol * tau_paper.norm());
  }
}

// Protects the elementary-rotation shortcuts (BodyTpl::rotation_kind, which every Bioloid joint takes): the
// same model with every body marked kGeneral, so that the general 3x3 products run instead, gives the same
// Newton-Euler forces, mass matrix, placements and single-support solution on either foot.
TEST_F(Dynamics, ElementaryRotationShortcutsEqualGeneralProducts) {
  gd::Biped general = biped_;
  int shortcuts = 0;
  for (gd::BodyTpl<double>& b : general.model.bodies) {
    shortcuts += b.rotation_kind != gd::RotationKind::kGeneral;
    b.rotation_kind = gd::RotationKind::kGeneral;
  }
  ASSERT_EQ(shortcuts, nj());  // else this test compares the general path with itself
  gd::Data data(model()), data_general(general.model);
  gd::ContactData cd(model()), cd_general(general.model);
  const auto close = [](const auto& x, const auto& reference) {
    return (x - reference).norm() <= kExactTol * std::max(1.0, reference.norm());
  };
  for (int i = 0; i < kRandomStates; ++i) {
    const VectorXd q = randomConfiguration(), v = randomVector(model().nv, kRateSpread), a = randomVector(model().nv, kAccelSpread);
    EXPECT_TRUE(close(gd::rnea(model(), data, q, v, a), gd::rnea(general.model, data_general, q, v, a)));
    EXPECT_TRUE(close(gd::crba(model(), data, q), gd::crba(general.model, data_general, q)));
    gd::forwardKinematics(model(), data, q);
    gd::forwardKinematics(general.model, data_general, q);
    for (std::size_t b = 0; b < data.oMi.size(); ++b) {
      EXPECT_TRUE(close(data.oMi[b].rotation, data_general.oMi[b].rotation));
      EXPECT_TRUE(close(data.oMi[b].translation, data_general.oMi[b].translation));
    }
    const VectorXd q_b = q.tail(nj()), qd_b = v.tail(nj()), qdd_b = a.tail(nj());
    for (gd::Support support : {gd::Support::kRight, gd::Support::kLeft}) {
      const gd::ContactSolution& s = gd::contactInverseDynamics(biped_, cd, support, soleAtOrigin(), q_b, qd_b, qdd_b);
      const gd::ContactSolution& g =
          gd::contactInverseDynamics(general, cd_general, support, soleAtOrigin(), q_b, qd_b, qdd_b);
      EXPECT_TRUE(close(s.tau_nm, g.tau_nm));
      EXPECT_TRUE(close(s.right.wrench_world + s.left.wrench_world, g.right.wrench_world + g.left.wrench_world));
      EXPECT_TRUE(close(s.base_pose.translation, g.base_pose.translation));
      EXPECT_TRUE(close(s.base_velocity, g.base_velocity));
      EXPECT_TRUE(close(s.base_acceleration, g.base_acceleration));
    }
  }
}

// Protects the double-support split: torques and both wrenches balance eq (1) in all 24 rows, feet push.
TEST_F(Dynamics, DoubleSupportCrouchBalancesTheFullDynamics) {
  gd::ContactData cd(model());
  gd::Data data(model());
  VectorXd q_b = VectorXd::Zero(nj()), qd_b = VectorXd::Zero(nj()), qdd_b = VectorXd::Zero(nj());
  crouch(q_b, kCrouch_rad);
  crouch(qd_b, kCrouchRate_rad_s);
  crouch(qdd_b, kCrouchAccel_rad_s2);
  const gd::ContactSolution& s = gd::contactInverseDynamics(biped_, cd, gd::Support::kDouble, soleAtOrigin(), q_b, qd_b, qdd_b);
  EXPECT_GT(s.right.normal_force_n, 0.0);
  EXPECT_GT(s.left.normal_force_n, 0.0);
  VectorXd q(model().nq), v(model().nv), a(model().nv);
  q << s.base_pose.translation, Eigen::Quaterniond(s.base_pose.rotation).coeffs(), q_b;
  v << s.base_velocity, qd_b;
  a << s.base_acceleration, qdd_b;
  gd::forwardKinematics(model(), data, q);
  VectorXd generalized = VectorXd::Zero(model().nv);
  generalized.tail(nj()) = s.tau_nm;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model().nv);
  for (const auto& [frame, foot] : {std::pair{biped_.right_sole, &s.right}, {biped_.left_sole, &s.left}}) {
    gd::frameJacobianWorldAligned(model(), data, frame, J);
    const Eigen::Vector3d p = gd::framePlacement(model(), data, frame).translation;
    gd::Vector6<double> at_sole = foot->wrench_world;
    at_sole.tail<3>() -= p.cross(at_sole.head<3>());  // moment about the sole origin
    generalized += J.transpose() * at_sole;
  }
  const VectorXd tau_full = gd::rnea(model(), data, q, v, a);
  EXPECT_LE((tau_full - generalized).norm(), kExactTol * tau_full.norm());
}

// Protects the contradiction check: a crouch on one leg only lifts the other foot off the ground.
TEST_F(Dynamics, DoubleSupportRejectsAFootOffTheGround) {
  gd::ContactData cd(model());
  VectorXd q_b = VectorXd::Zero(nj());
  q_b[joint("r_knee_joint")] = 2 * kCrouch_rad;
  const VectorXd zero = VectorXd::Zero(nj());
  try {
    gd::contactInverseDynamics(biped_, cd, gd::Support::kDouble, soleAtOrigin(), q_b, zero, zero);
    FAIL() << "a lifted foot was accepted in double support";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("left sole is not flat on the ground"), std::string::npos) << e.what();
  }
}

// Protects the contradiction check: in double support a rate that moves one foot is rejected.
TEST_F(Dynamics, DoubleSupportRejectsMovingFeet) {
  gd::ContactData cd(model());
  VectorXd qd_b = VectorXd::Zero(nj());
  qd_b[joint("r_knee_joint")] = kCrouchRate_rad_s;
  const VectorXd zero = VectorXd::Zero(nj());
  EXPECT_THROW(gd::contactInverseDynamics(biped_, cd, gd::Support::kDouble, soleAtOrigin(), zero, qd_b, zero),
               std::invalid_argument);
}

// Protects input validation: a non-finite joint value is reported with the joint's name.
TEST_F(Dynamics, NonFiniteInputNamesTheJoint) {
  gd::ContactData cd(model());
  VectorXd q_b = VectorXd::Zero(nj());
  q_b[joint("l_knee_joint")] = std::numeric_limits<double>::quiet_NaN();
  const VectorXd zero = VectorXd::Zero(nj());
  try {
    gd::contactInverseDynamics(biped_, cd, gd::Support::kRight, soleAtOrigin(), q_b, zero, zero);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "the angle of joint 'l_knee_joint' is not finite");
  }
}

// Protects input validation: wrong vector sizes and a stance sole above the ground are rejected.
TEST_F(Dynamics, WrongSizesAndAirborneStanceAreRejected) {
  gd::ContactData cd(model());
  const VectorXd zero = VectorXd::Zero(nj()), short_vector = VectorXd::Zero(nj() - 1);
  EXPECT_THROW(gd::contactInverseDynamics(biped_, cd, gd::Support::kRight, soleAtOrigin(), short_vector, zero, zero),
               std::invalid_argument);
  gd::SE3 lifted;
  lifted.translation.z() = 0.05;
  EXPECT_THROW(gd::contactInverseDynamics(biped_, cd, gd::Support::kLeft, lifted, zero, zero, zero), std::invalid_argument);
  EXPECT_THROW(gd::parseSupport("both"), std::invalid_argument);
  EXPECT_EQ(gd::parseSupport("double"), gd::Support::kDouble);
}

// ---- exact derivatives
using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;

VectorXd values(const gd::VectorX<AD>& x) {
  VectorXd r(x.size());
  for (int k = 0; k < x.size(); ++k) r[k] = x[k].value();
  return r;
}

// Protects differentiability: AutoDiff derivatives of the Newton-Euler torques w.r.t. the joint angles
// agree with central finite differences.
TEST_F(Dynamics, RneaAutoDiffMatchesFiniteDifferences) {
  const gd::ModelTpl<AD> model_ad = model().cast<AD>();
  gd::DataTpl<AD> data_ad(model_ad);
  gd::Data data(model());
  const VectorXd q = randomConfiguration(), v = randomVector(model().nv, kRateSpread), a = randomVector(model().nv, kAccelSpread);
  gd::VectorX<AD> q_ad = q.cast<AD>(), v_ad = v.cast<AD>(), a_ad = a.cast<AD>();
  for (int k = 0; k < nj(); ++k) q_ad[7 + k].derivatives() = VectorXd::Unit(nj(), k);
  for (int k = 0; k < 7; ++k) q_ad[k].derivatives() = VectorXd::Zero(nj());
  for (int k = 0; k < model().nv; ++k) v_ad[k].derivatives() = a_ad[k].derivatives() = VectorXd::Zero(nj());
  const gd::VectorX<AD> tau_ad = gd::rnea(model_ad, data_ad, q_ad, v_ad, a_ad);
  Eigen::MatrixXd d_ad(model().nv, nj());
  for (int r = 0; r < model().nv; ++r) d_ad.row(r) = tau_ad[r].derivatives().transpose();
  Eigen::MatrixXd d_fd(model().nv, nj());
  for (int k = 0; k < nj(); ++k) {
    VectorXd qp = q, qm = q;
    qp[7 + k] += kFdStep;
    qm[7 + k] -= kFdStep;
    const VectorXd tp = gd::rnea(model(), data, qp, v, a);
    const VectorXd tm = gd::rnea(model(), data, qm, v, a);
    d_fd.col(k) = (tp - tm) / (2 * kFdStep);
  }
  EXPECT_LE((d_ad - d_fd).norm(), kFdTol * d_fd.norm());
  EXPECT_LE((values(tau_ad) - gd::rnea(model(), data, q, v, a)).norm(), kExactTol * values(tau_ad).norm());
}

// Protects differentiability of the constrained dynamics the optimiser uses: d(torques, wrench)/d q_b.
TEST_F(Dynamics, SingleSupportAutoDiffMatchesFiniteDifferences) {
  const gd::BipedTpl<AD> biped_ad = biped_.cast<AD>();
  gd::ContactDataTpl<AD> cd_ad(biped_ad.model);
  gd::ContactData cd(model());
  const VectorXd q_b = randomJoints(), qd_b = randomVector(nj(), kRateSpread), qdd_b = randomVector(nj(), kAccelSpread);
  gd::VectorX<AD> q_ad = q_b.cast<AD>(), qd_ad = qd_b.cast<AD>(), qdd_ad = qdd_b.cast<AD>();
  for (int k = 0; k < nj(); ++k) {
    q_ad[k].derivatives() = VectorXd::Unit(nj(), k);
    qd_ad[k].derivatives() = qdd_ad[k].derivatives() = VectorXd::Zero(nj());
  }
  gd::SE3Tpl<AD> stance_ad = soleAtOrigin().cast<AD>();
  for (int r = 0; r < 3; ++r) {
    stance_ad.translation[r].derivatives() = VectorXd::Zero(nj());
    for (int c = 0; c < 3; ++c) stance_ad.rotation(r, c).derivatives() = VectorXd::Zero(nj());
  }
  const gd::ContactSolutionTpl<AD>& s_ad =
      gd::contactInverseDynamics(biped_ad, cd_ad, gd::Support::kRight, stance_ad, q_ad, qd_ad, qdd_ad);
  const auto outputs = [](const gd::ContactSolution& s) {
    VectorXd out(s.tau_nm.size() + 6);
    out << s.tau_nm, s.right.wrench_world;
    return out;
  };
  const int n_out = nj() + 6;
  Eigen::MatrixXd d_ad(n_out, nj());
  for (int r = 0; r < nj(); ++r) d_ad.row(r) = s_ad.tau_nm[r].derivatives().transpose();
  for (int r = 0; r < 6; ++r) d_ad.row(nj() + r) = s_ad.right.wrench_world[r].derivatives().transpose();
  Eigen::MatrixXd d_fd(n_out, nj());
  for (int k = 0; k < nj(); ++k) {
    VectorXd qp = q_b, qm = q_b;
    qp[k] += kFdStep;
    qm[k] -= kFdStep;
    const VectorXd op = outputs(gd::contactInverseDynamics(biped_, cd, gd::Support::kRight, soleAtOrigin(), qp, qd_b, qdd_b));
    const VectorXd om = outputs(gd::contactInverseDynamics(biped_, cd, gd::Support::kRight, soleAtOrigin(), qm, qd_b, qdd_b));
    d_fd.col(k) = (op - om) / (2 * kFdStep);
  }
  EXPECT_LE((d_ad - d_fd).norm(), kFdTol * d_fd.norm());
}

// ---- hot path
// Protects the Model/Data contract: with Data built up front, the algorithms the optimiser calls in its
// inner loop never touch the heap.
TEST_F(Dynamics, HotPathDoesNotAllocate) {
  gd::Data data(model());
  gd::ContactData cd(model());
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model().nv);
  const VectorXd q = randomConfiguration(), v = randomVector(model().nv, kRateSpread), a = randomVector(model().nv, kAccelSpread);
  VectorXd q_b = VectorXd::Zero(nj()), qd_b = VectorXd::Zero(nj()), qdd_b = VectorXd::Zero(nj());
  crouch(q_b, kCrouch_rad);
  crouch(qd_b, kCrouchRate_rad_s);
  crouch(qdd_b, kCrouchAccel_rad_s2);
  const gd::SE3 stance = soleAtOrigin();
  const long allocations = gait_test::allocations_during([&] {
    gd::rnea(model(), data, q, v, a);
    gd::crba(model(), data, q);
    gd::centerOfMassJacobian(model(), data, q);
    gd::forwardKinematics(model(), data, q, v, a);
    gd::frameJacobianWorldAligned(model(), data, biped_.right_sole, J);
    gd::frameClassicalAccelerationWorldAligned(model(), data, biped_.left_sole);
    gd::contactInverseDynamics(biped_, cd, gd::Support::kRight, stance, q_b, qd_b, qdd_b);
    gd::contactInverseDynamics(biped_, cd, gd::Support::kLeft, stance, q_b, qd_b, qdd_b);
    gd::contactInverseDynamics(biped_, cd, gd::Support::kDouble, stance, q_b, qd_b, qdd_b);
  });
  EXPECT_EQ(allocations, 0);  // -1: the counter saw no deliberate allocation
}

}  // namespace
