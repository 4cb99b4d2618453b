#pragma once
/// \file
/// From the filtered step to what the firmware plays, and back:
/// - the stride: the right-stance step q(t) on [0, T), then its mirror E q(t − T) on [T, 2T);
/// - the table: one key at every B-spline knot of both steps (and at the end of a double-support phase,
///   which splits a span without changing it). Between two keys each joint is one cubic,
///   and the firmware's Hermite segment through the knots' positions and velocities is that same cubic,
///   so the table is the filtered trajectory up to quantisation (positions Q4, velocities Q2);
/// - TablePlayer: the joint state of a table at any time, positions from gt_interp_sample (the firmware's
///   integer interpolator), velocities and accelerations from the derivatives of the same Hermite cubic.

#include <cstdint>
#include <string>
#include <vector>

#include "gait/dynamics/contact.hpp"
#include "gait/filter/step_problem.hpp"
#include "gait/robot/robot.hpp"
#include "gait/table.h"
#include "gait/table/writer.hpp"

namespace gait::filter {

/// The support phase at stride time t (taken modulo the stride 2T) of the filter's stride of steps T
/// with double-support phases of S: double support on [0, S], right single support on (S, T), double on
/// [T, T + S], left on (T + S, 2T). With S = 0: right on [0, T), left on [T, 2T).
dynamics::Support strideSupport(double t_s, double step_s, double double_support_s = 0.0);

/// The filtered stride at stride time t in [0, 2T]: q, q̇, q̈ in model order, and the support.
/// The second step is the first's mirror image through problem.mirror() (the filter's E).
dynamics::Support strideState(const StepProblem& problem, const std::vector<double>& x, double t_s, double* q_b,
                              double* qd_b, double* qdd_b);

/// Writes the looping stride table (servo-map joint order) with the one table writer; throws as
/// table::write_looping_table().
std::vector<std::uint8_t> writeStrideTable(const StepProblem& problem, const std::vector<double>& x,
                                           const robot::Robot& robot, const table::TableHeader& header);

class TablePlayer {
 public:
  /// \param[in] image an image that gt_table_open accepts (else std::invalid_argument); copied.
  TablePlayer(std::vector<std::uint8_t> image, const robot::Robot& robot);
  TablePlayer(const TablePlayer&) = delete;
  TablePlayer& operator=(const TablePlayer&) = delete;

  double duration_s() const { return view_.duration_us * 1e-6; }
  /// Joint state at t_us (model order). Returns the largest difference (servo units) between the
  /// firmware's integer position and the floating-point Hermite cubic used for the derivatives.
  double state(std::uint32_t t_us, double* q_b, double* qd_b, double* qdd_b);

 private:
  std::vector<std::uint8_t> image_;
  gt_table_t view_{};
  gt_interp_t interp_{};
  std::vector<robot::ServoChannel> channels_;  // table joint order
  std::vector<int> model_index_;               // table joint -> model joint
  std::vector<std::int32_t> pos_q_;
  std::uint16_t segment_ = 0;
};

}  // namespace gait::filter
