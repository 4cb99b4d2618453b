// Benchmark (not a test): median per-call time of gait_dynamics' Newton-Euler pass and single-support
// contact-constrained inverse dynamics, side by side with Pinocchio's C++ rnea on the same model. Each
// batch is timed twice: thread CPU time (what the call costs, on a machine other jobs share) and wall time.
//
// Pinocchio's model is built here from our Model (same placements, axes and inertias; the tests prove the
// two agree to 1e-9) with the joint types Pinocchio's own URDF parser picks: RX/RY/RZ for +x/+y/+z axes,
// RevoluteUnaligned otherwise. Building it through Pinocchio's parser would link a second urdfdom (the wheel's)
// next to Debian's, which the dynamic linker cannot keep apart.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include "gait/dynamics/contact.hpp"
#include "gait/dynamics/crba.hpp"
#include "gait/dynamics/rnea.hpp"
#include "gait/robot/robot.hpp"

namespace gd = gait::dynamics;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kStates = 64;             // distinct random states cycled through (defeats branch memorisation)
constexpr int kCallsPerBatch = 2000;    // calls timed together, so the clock's resolution does not matter
constexpr int kBatches = 101;           // batches; the median is reported
constexpr unsigned kSeed = 7;
constexpr double kRateSpread = 2.0, kAccelSpread = 10.0;

pinocchio::Model toPinocchio(const gd::Model& ours) {
  pinocchio::Model model;
  std::vector<pinocchio::JointIndex> joint_of_body(ours.bodies.size());
  for (std::size_t i = 0; i < ours.bodies.size(); ++i) {
    const gd::BodyTpl<double>& b = ours.bodies[i];
    const pinocchio::SE3 placement(b.joint_placement.rotation, b.joint_placement.translation);
    const pinocchio::JointIndex parent = b.parent < 0 ? 0 : joint_of_body[static_cast<std::size_t>(b.parent)];
    pinocchio::JointIndex id;
    if (b.type == gd::JointType::kFreeFlyer) {
      id = model.addJoint(parent, pinocchio::JointModelFreeFlyer(), placement, b.joint_name);
    } else if (b.axis == Eigen::Vector3d::UnitX()) {
      id = model.addJoint(parent, pinocchio::JointModelRX(), placement, b.joint_name);
    } else if (b.axis == Eigen::Vector3d::UnitY()) {
      id = model.addJoint(parent, pinocchio::JointModelRY(), placement, b.joint_name);
    } else if (b.axis == Eigen::Vector3d::UnitZ()) {
      id = model.addJoint(parent, pinocchio::JointModelRZ(), placement, b.joint_name);
    } else {
      id = model.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(b.axis), placement, b.joint_name);
    }
    model.appendBodyToJoint(id, pinocchio::Inertia(b.inertia.mass_kg, b.inertia.com_m, b.inertia.inertia_com_kg_m2));
    joint_of_body[i] = id;
  }
  return model;
}

// CPU time of this thread (ns): on a shared machine it leaves out the time the thread waits for a core,
// which wall time counts whenever the batch is preempted.
double threadCpuNs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e9 * static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec);
}

struct BatchTime {
  double wall_ns_per_call;
  double cpu_ns_per_call;
};

template <typename F> BatchTime batchNsPerCall(F& call) {
  const double cpu_start = threadCpuNs();
  const auto start = Clock::now();
  for (int k = 0; k < kCallsPerBatch; ++k) call(k % kStates);
  const std::chrono::duration<double, std::nano> elapsed = Clock::now() - start;
  const double cpu_ns = threadCpuNs() - cpu_start;
  return {elapsed.count() / kCallsPerBatch, cpu_ns / kCallsPerBatch};
}

double median(std::vector<double> x) {
  std::nth_element(x.begin(), x.begin() + static_cast<long>(x.size() / 2), x.end());
  return x[x.size() / 2];
}

struct Medians {
  std::vector<double> wall_ns, cpu_ns;  // per callable
};

// Median ns per call of each callable; their batches alternate, so a busy machine slows both alike.
template <typename... F> Medians medianNsPerCall(F&&... calls) {
  std::vector<std::vector<double>> wall(sizeof...(calls)), cpu(sizeof...(calls));
  (batchNsPerCall(calls), ...);  // warm-up
  for (int b = 0; b < kBatches; ++b) {
    std::size_t k = 0;
    (([&] {
       const BatchTime t = batchNsPerCall(calls);
       wall[k].push_back(t.wall_ns_per_call);
       cpu[k++].push_back(t.cpu_ns_per_call);
     }()),
     ...);
  }
  Medians m;
  for (std::size_t k = 0; k < wall.size(); ++k) {
    m.wall_ns.push_back(median(wall[k]));
    m.cpu_ns.push_back(median(cpu[k]));
  }
  return m;
}

void printTable(const char* clock_name, const std::vector<double>& ns) {
  std::printf("%s\n", clock_name);
  std::printf("%-40s %10s %12s %8s\n", "call", "ours (ns)", "Pinocchio", "ratio");
  std::printf("%-40s %10.0f %12.0f %8.2f\n", "rnea (Newton-Euler, floating base)", ns[0], ns[1], ns[0] / ns[1]);
  std::printf("%-40s %10.0f %12.0f %8.2f\n", "crba (mass matrix)", ns[2], ns[3], ns[2] / ns[3]);
  std::printf("%-40s %10.0f %12s %8s\n", "single-support contact inverse dynamics", ns[4], "-", "-");
}

}  // namespace

int main(int argc, char** argv) {
  const char* urdf = argc > 1 ? argv[1] : GAIT_BIOLOID_URDF;
  const char* servo_map = argc > 2 ? argv[2] : GAIT_BIOLOID_SERVO_MAP;
  const gd::Biped biped = gait::robot::load_robot(urdf, servo_map).biped;
  const gd::Model& ours = biped.model;
  const pinocchio::Model pin_model = toPinocchio(ours);
  pinocchio::Data pin_data(pin_model);
  gd::Data data(ours);
  gd::ContactData contact(ours);
  const int nj = biped.joint_count();

  std::mt19937 rng(kSeed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::VectorXd> q(kStates), v(kStates), a(kStates), q_b(kStates), qd_b(kStates), qdd_b(kStates);
  for (int s = 0; s < kStates; ++s) {
    q[s] = gd::neutralConfiguration(ours);
    v[s] = Eigen::VectorXd(ours.nv);
    a[s] = Eigen::VectorXd(ours.nv);
    for (int k = 0; k < ours.nv; ++k) {
      v[s][k] = kRateSpread * normal(rng);
      a[s][k] = kAccelSpread * normal(rng);
    }
    Eigen::Vector4d quat(normal(rng), normal(rng), normal(rng), normal(rng));
    q[s].segment<4>(3) = quat.normalized();
    for (int k = 0; k < nj; ++k) {
      const gd::BodyTpl<double>& b = ours.bodies[static_cast<std::size_t>(k + 1)];
      q[s][7 + k] = std::uniform_real_distribution<double>(b.lower_rad, b.upper_rad)(rng);
    }
    q_b[s] = q[s].tail(nj);
    qd_b[s] = v[s].tail(nj);
    qdd_b[s] = a[s].tail(nj);
  }
  const gd::SE3 stance;
  double sink = 0.0;  // keeps results alive so the calls are not optimised away

  auto ours_rnea = [&](int s) { sink += gd::rnea(ours, data, q[s], v[s], a[s])[6]; };
  auto pin_rnea = [&](int s) { sink += pinocchio::rnea(pin_model, pin_data, q[s], v[s], a[s])[6]; };
  auto ours_crba = [&](int s) { sink += gd::crba(ours, data, q[s])(6, 6); };
  auto pin_crba = [&](int s) { sink += pinocchio::crba(pin_model, pin_data, q[s], pinocchio::Convention::WORLD)(6, 6); };
  auto ours_single = [&](int s) {
    sink += gd::contactInverseDynamics(biped, contact, gd::Support::kRight, stance, q_b[s], qd_b[s], qdd_b[s]).tau_nm[0];
  };
  const Medians m = medianNsPerCall(ours_rnea, pin_rnea, ours_crba, pin_crba, ours_single);

  std::printf("gait_dynamics vs Pinocchio %d.%d.%d on %s (median of %d batches of %d calls)\n", PINOCCHIO_MAJOR_VERSION,
              PINOCCHIO_MINOR_VERSION, PINOCCHIO_PATCH_VERSION, urdf, kBatches, kCallsPerBatch);
  printTable("thread CPU time per call", m.cpu_ns);
  printTable("wall time per call", m.wall_ns);
  std::printf("(checksum %.3g)\n", sink);
  return 0;
}
