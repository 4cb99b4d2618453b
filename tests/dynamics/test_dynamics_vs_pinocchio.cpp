// gait_dynamics against Pinocchio on the project's Bioloid URDF: the reference values come from
// pinocchio_oracle.py (run by ctest as a fixture before this test) for seeded random states.
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gait/dynamics/center_of_mass.hpp"
#include "gait/dynamics/contact.hpp"
#include "gait/dynamics/crba.hpp"
#include "gait/dynamics/rnea.hpp"
#include "gait/robot/robot.hpp"

namespace gd = gait::dynamics;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// Agreement required with Pinocchio: relative to the reference's norm (issue 3).
constexpr double kRelTol = 1e-9;
// Norm below which "relative" would amplify round-off: compare absolutely against this floor.
constexpr double kNormFloor = 1e-6;

struct OracleCase {
  std::map<std::string, std::vector<double>> values;
  const std::vector<double>& at(const std::string& key) const {
    const auto it = values.find(key);
    if (it == values.end()) throw std::runtime_error("oracle file has no '" + key + "'");
    return it->second;
  }
};

struct Oracle {
  std::vector<std::string> joints;  // Pinocchio's joint order
  double total_mass_kg = 0.0;
  std::vector<OracleCase> cases;
};

Oracle readOracle(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the Pinocchio oracle output");
  Oracle oracle;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string key;
    s >> key;
    if (key == "joints") {
      for (std::string name; s >> name;) oracle.joints.push_back(name);
    } else if (key == "case") {
      oracle.cases.emplace_back();
    } else if (!key.empty()) {
      std::size_t n = 0;
      s >> n;
      std::vector<double> v(n);
      for (double& x : v) s >> x;
      if (!s) throw std::runtime_error(path + ": malformed line for '" + key + "'");
      if (key == "total_mass") oracle.total_mass_kg = v.at(0);
      else oracle.cases.back().values[key] = v;
    }
  }
  return oracle;
}

MatrixXd rowMajor(const std::vector<double>& v, int rows, int cols) {
  EXPECT_EQ(v.size(), static_cast<std::size_t>(rows * cols));
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(v.data(), rows, cols);
}

VectorXd vec(const std::vector<double>& v) { return Eigen::Map<const VectorXd>(v.data(), static_cast<long>(v.size())); }

::testing::AssertionResult closeRel(const MatrixXd& got, const MatrixXd& want) {
  if (got.rows() != want.rows() || got.cols() != want.cols()) return ::testing::AssertionFailure() << "size mismatch";
  const double err = (got - want).norm();
  const double scale = std::max(want.norm(), kNormFloor);
  if (err <= kRelTol * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "relative error " << err / scale << " > " << kRelTol << "\ngot\n"
                                       << got << "\nwant\n" << want;
}

// The model, the oracle's values and the joint-order permutation, loaded once. Loading errors throw, so a
// missing oracle fails every test instead of skipping it.
struct Reference {
  gd::Biped biped;
  Oracle oracle;
  std::vector<int> perm_v;  // ours[k] = pinocchio[perm_v[k]] for velocity-space indices

  Reference() : biped(gait::robot::load_robot(GAIT_BIOLOID_URDF, GAIT_BIOLOID_SERVO_MAP).biped), oracle(readOracle(GAIT_PINOCCHIO_ORACLE)) {
    const gd::Model& model = biped.model;
    if (static_cast<int>(oracle.joints.size()) != model.joint_count())
      throw std::runtime_error("the oracle and the model have different joint counts");
    perm_v.resize(model.nv);
    for (int k = 0; k < 6; ++k) perm_v[k] = k;
    for (std::size_t p = 0; p < oracle.joints.size(); ++p) {
      const int body = model.body_index(oracle.joints[p]);
      if (body <= 0) throw std::runtime_error("the model has no joint '" + oracle.joints[p] + "'");
      perm_v[model.bodies[body].idx_v] = static_cast<int>(6 + p);
    }
  }
};

class VsPinocchio : public ::testing::Test {
 protected:
  VsPinocchio() : ref_(reference()), biped_(&ref_.biped), oracle_(&ref_.oracle), perm_v_(&ref_.perm_v) {}

  static const Reference& reference() {
    static const Reference r;
    return r;
  }

  // Pinocchio-ordered velocity-space vector/matrix columns -> our order.
  VectorXd toOursV(const VectorXd& p) const {
    VectorXd o(p.size());
    for (int k = 0; k < p.size(); ++k) o[k] = p[(*perm_v_)[k]];
    return o;
  }
  VectorXd toOursQ(const VectorXd& p) const {
    VectorXd o(p.size());
    o.head<7>() = p.head<7>();
    for (int k = 6; k < static_cast<int>(perm_v_->size()); ++k) o[k + 1] = p[(*perm_v_)[k] + 1];
    return o;
  }
  MatrixXd toOursCols(const MatrixXd& p) const {
    MatrixXd o(p.rows(), p.cols());
    for (int k = 0; k < p.cols(); ++k) o.col(k) = p.col((*perm_v_)[k]);
    return o;
  }
  MatrixXd toOursSym(const MatrixXd& p) const {
    MatrixXd o(p.rows(), p.cols());
    for (int r = 0; r < p.rows(); ++r)
      for (int c = 0; c < p.cols(); ++c) o(r, c) = p((*perm_v_)[r], (*perm_v_)[c]);
    return o;
  }
  static VectorXd actuated(const VectorXd& ours_v) { return ours_v.tail(ours_v.size() - 6); }

  const Reference& ref_;
  const gd::Biped* biped_;
  const Oracle* oracle_;
  const std::vector<int>* perm_v_;
};

// Protects the URDF loading: the same links, masses and fixed-joint merging give Pinocchio's total mass.
TEST_F(VsPinocchio, TotalMassMatches) {
  EXPECT_NEAR(biped_->model.total_mass(), oracle_->total_mass_kg, kRelTol * oracle_->total_mass_kg);
}

// Protects eq (1): Newton-Euler torques A(q) a + H(q, v) with a floating base, on random states.
TEST_F(VsPinocchio, RneaMatches) {
  gd::Data data(biped_->model);
  for (const OracleCase& c : oracle_->cases) {
    const VectorXd q = toOursQ(vec(c.at("q"))), v = toOursV(vec(c.at("v"))), a = toOursV(vec(c.at("a")));
    EXPECT_TRUE(closeRel(gd::rnea(biped_->model, data, q, v, a), toOursV(vec(c.at("tau")))));
  }
}

// Protects the mass matrix A(q) of eq (1) (CRBA), both triangles.
TEST_F(VsPinocchio, MassMatrixMatches) {
  gd::Data data(biped_->model);
  const int nv = biped_->model.nv;
  for (const OracleCase& c : oracle_->cases) {
    const VectorXd q = toOursQ(vec(c.at("q")));
    EXPECT_TRUE(closeRel(gd::crba(biped_->model, data, q), toOursSym(rowMajor(c.at("M"), nv, nv))));
  }
}

// Protects forward kinematics and the sole Jacobians J_r, J_l of eqs (3)-(4), world-aligned at the sole.
TEST_F(VsPinocchio, SolePlacementsAndJacobiansMatch) {
  gd::Data data(biped_->model);
  const int nv = biped_->model.nv;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, nv);
  for (const OracleCase& c : oracle_->cases) {
    gd::forwardKinematics(biped_->model, data, toOursQ(vec(c.at("q"))));
    for (const auto& [name, frame] : {std::pair{"r_sole_link", biped_->right_sole}, {"l_sole_link", biped_->left_sole}}) {
      const std::string key(name);
      const gd::SE3 placement = gd::framePlacement(biped_->model, data, frame);
      EXPECT_TRUE(closeRel(placement.translation, vec(c.at(key + ".translation"))));
      EXPECT_TRUE(closeRel(placement.rotation, rowMajor(c.at(key + ".rotation"), 3, 3)));
      gd::frameJacobianWorldAligned(biped_->model, data, frame, J);
      EXPECT_TRUE(closeRel(J, toOursCols(rowMajor(c.at(key + ".J"), 6, nv))));
    }
  }
}

// Protects R17 of eq (6): the soles' bias accelerations Jdot(q, v) v (classical, world-aligned).
TEST_F(VsPinocchio, SoleBiasAccelerationsMatch) {
  gd::Data data(biped_->model);
  const VectorXd zero = VectorXd::Zero(biped_->model.nv);
  for (const OracleCase& c : oracle_->cases) {
    gd::forwardKinematics(biped_->model, data, toOursQ(vec(c.at("q"))), toOursV(vec(c.at("v"))), zero);
    EXPECT_TRUE(closeRel(gd::frameClassicalAccelerationWorldAligned(biped_->model, data, biped_->right_sole),
                         vec(c.at("r_sole_link.Jdot_v"))));
    EXPECT_TRUE(closeRel(gd::frameClassicalAccelerationWorldAligned(biped_->model, data, biped_->left_sole),
                         vec(c.at("l_sole_link.Jdot_v"))));
  }
}

// Protects the centre of mass and its Jacobian (ZMP and balance rest on them).
TEST_F(VsPinocchio, CenterOfMassAndJacobianMatch) {
  gd::Data data(biped_->model);
  const int nv = biped_->model.nv;
  for (const OracleCase& c : oracle_->cases) {
    const VectorXd q = toOursQ(vec(c.at("q")));
    EXPECT_TRUE(closeRel(gd::centerOfMass(biped_->model, data, q), vec(c.at("com"))));
    EXPECT_TRUE(closeRel(gd::centerOfMassJacobian(biped_->model, data, q), toOursCols(rowMajor(c.at("Jcom"), 3, nv))));
  }
}

// Protects eqs (5)-(11): single-support base motion, torques and foot wrench equal an independent
// formulation (one linear system in base acceleration, torques and wrench) built on Pinocchio.
TEST_F(VsPinocchio, SingleSupportInverseDynamicsMatchesIndependentFormulation) {
  gd::ContactData cd(biped_->model);
  for (const OracleCase& c : oracle_->cases) {
    const VectorXd q_b = toOursQ(vec(c.at("q"))).tail(biped_->joint_count());
    const VectorXd qd_b = actuated(toOursV(vec(c.at("v"))));
    const VectorXd qdd_b = actuated(toOursV(vec(c.at("a"))));
    for (const auto& [name, support] : {std::pair{"r_sole_link", gd::Support::kRight}, {"l_sole_link", gd::Support::kLeft}}) {
      const std::string key = std::string("contact.") + name + ".";
      const gd::SE3 stance(rowMajor(c.at(key + "stance_rotation"), 3, 3), vec(c.at(key + "stance_translation")));
      const gd::ContactSolution& s = gd::contactInverseDynamics(*biped_, cd, support, stance, q_b, qd_b, qdd_b);
      EXPECT_TRUE(closeRel(s.base_pose.translation, vec(c.at(key + "base_translation"))));
      EXPECT_TRUE(closeRel(s.base_pose.rotation, rowMajor(c.at(key + "base_rotation"), 3, 3)));
      EXPECT_TRUE(closeRel(s.base_velocity, vec(c.at(key + "base_velocity"))));
      EXPECT_TRUE(closeRel(s.base_acceleration, vec(c.at(key + "base_acceleration"))));
      VectorXd tau_pin(6 + biped_->joint_count());
      tau_pin << VectorXd::Zero(6), vec(c.at(key + "tau"));
      EXPECT_TRUE(closeRel(s.tau_nm, actuated(toOursV(tau_pin))));
      const gd::FootContactTpl<double>& foot = support == gd::Support::kRight ? s.right : s.left;
      const gd::FootContactTpl<double>& swing = support == gd::Support::kRight ? s.left : s.right;
      EXPECT_TRUE(closeRel(foot.wrench_world, vec(c.at(key + "wrench_world"))));
      EXPECT_TRUE(swing.wrench_world.isZero());
    }
  }
}

}  // namespace
