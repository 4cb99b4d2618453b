#include "gait/motion/stride.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

#include "gait/common/angles.hpp"
#include "gait/common/error.hpp"

namespace gait::motion {
namespace {

// A locked IK coordinate varies only by the file's rounding (2e-6° in the OpenSim example); real motion
// of a joint is never this small over a stride.
constexpr double kLockedRangeRad = rad_from_deg(0.01);
// Period grid of the search. The squared residual varies smoothly with the period (on the OpenSim walk
// it halves within 60 ms of its minimum), so a 5 ms grid brackets the minimum and the golden-section
// refinement then narrows it to kPeriodToleranceS.
constexpr double kPeriodGridStepS = 0.005;
constexpr double kPeriodToleranceS = 1e-7;
// Phase grid over one stride for the heel-strike search, then refined to kPhaseToleranceS.
constexpr std::size_t kPhaseGridPoints = 1000;
constexpr double kPhaseToleranceS = 1e-7;
// Segment lengths of the scaled Gait2354 subject (subject01_simbody.osim): femur about 0.40 m, knee to
// ankle 0.425 m. Only their ratio moves the instant the ankle is furthest forward.
constexpr double kThighLengthM = 0.40;
constexpr double kShankLengthM = 0.425;
const double kInverseGoldenRatio = (std::sqrt(5.0) - 1.0) / 2.0;

struct LegColumns {
  std::string_view coordinate;
  const std::vector<double>* right = nullptr;
  const std::vector<double>* left = nullptr;
  bool locked = false;
};

double range_of(const std::vector<double>& values) {
  const auto [low, high] = std::minmax_element(values.begin(), values.end());
  return *high - *low;
}

double rms_about_mean(const std::vector<double>& values) {
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double sum = 0.0;
  for (double v : values) sum += (v - mean) * (v - mean);
  return std::sqrt(sum / static_cast<double>(values.size()));
}

std::vector<LegColumns> leg_columns(const Motion& recording) {
  std::vector<LegColumns> legs;
  for (std::string_view coordinate : kLegCoordinates) {
    LegColumns leg;
    leg.coordinate = coordinate;
    leg.right = &recording.column(side_column(coordinate, Side::kRight), "a leg coordinate of the stride fit");
    leg.left = &recording.column(side_column(coordinate, Side::kLeft), "a leg coordinate of the stride fit");
    leg.locked = range_of(*leg.right) < kLockedRangeRad && range_of(*leg.left) < kLockedRangeRad;
    legs.push_back(leg);
  }
  return legs;
}

// Rows: the right-leg samples at phase 2π(t − t0)/T, then the left-leg samples half a stride later in the
// cycle, 2π(t − t0 − T/2)/T. Columns: 1, cos φ, sin φ, cos 2φ, sin 2φ, ...
Eigen::MatrixXd design_matrix(const std::vector<double>& time_s, double period_s, double phase0_time_s) {
  const auto frames = static_cast<Eigen::Index>(time_s.size());
  Eigen::MatrixXd design(2 * frames, 1 + 2 * static_cast<Eigen::Index>(kStrideHarmonics));
  for (int side = 0; side < 2; ++side) {
    const double delay_s = side == 0 ? 0.0 : period_s / 2.0;
    for (Eigen::Index k = 0; k < frames; ++k) {
      const Eigen::Index row = side * frames + k;
      const double phase_rad = 2.0 * kPi * (time_s[static_cast<std::size_t>(k)] - phase0_time_s - delay_s) / period_s;
      design(row, 0) = 1.0;
      for (Eigen::Index h = 1; h <= static_cast<Eigen::Index>(kStrideHarmonics); ++h) {
        design(row, 2 * h - 1) = std::cos(static_cast<double>(h) * phase_rad);
        design(row, 2 * h) = std::sin(static_cast<double>(h) * phase_rad);
      }
    }
  }
  return design;
}

struct SymmetricSolution {
  Eigen::MatrixXd coefficients;  // (1 + 2H) x fitted coordinates
  Eigen::MatrixXd residuals;     // 2·frames x fitted coordinates
  bool full_rank = false;
};

// One design matrix serves every coordinate, so one QR factorisation solves them all.
SymmetricSolution solve_symmetric(const Motion& recording, const std::vector<LegColumns>& legs, double period_s,
                                  double phase0_time_s) {
  const Eigen::MatrixXd design = design_matrix(recording.time_s, period_s, phase0_time_s);
  const auto frames = static_cast<Eigen::Index>(recording.frame_count());
  std::vector<const LegColumns*> fitted;
  for (const LegColumns& leg : legs)
    if (!leg.locked) fitted.push_back(&leg);
  Eigen::MatrixXd targets(2 * frames, static_cast<Eigen::Index>(fitted.size()));
  for (Eigen::Index c = 0; c < targets.cols(); ++c) {
    for (Eigen::Index k = 0; k < frames; ++k) {
      targets(k, c) = (*fitted[static_cast<std::size_t>(c)]->right)[static_cast<std::size_t>(k)];
      targets(frames + k, c) = (*fitted[static_cast<std::size_t>(c)]->left)[static_cast<std::size_t>(k)];
    }
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  SymmetricSolution solution;
  solution.full_rank = qr.rank() == design.cols();
  solution.coefficients = qr.solve(targets);
  solution.residuals = design * solution.coefficients - targets;
  return solution;
}

// Golden-section search for the minimum of a unimodal function on [low, high].
double golden_section_minimum(const std::function<double(double)>& cost, double low, double high, double tolerance) {
  double inner_low = high - kInverseGoldenRatio * (high - low);
  double inner_high = low + kInverseGoldenRatio * (high - low);
  double cost_low = cost(inner_low);
  double cost_high = cost(inner_high);
  while (high - low > tolerance) {
    if (cost_low < cost_high) {
      high = inner_high;
      inner_high = inner_low;
      cost_high = cost_low;
      inner_low = high - kInverseGoldenRatio * (high - low);
      cost_low = cost(inner_low);
    } else {
      low = inner_low;
      inner_low = inner_high;
      cost_low = cost_high;
      inner_high = low + kInverseGoldenRatio * (high - low);
      cost_high = cost(inner_high);
    }
  }
  return (low + high) / 2.0;
}

std::string seconds_text(double value_s) {
  std::ostringstream text;
  text.precision(3);
  text << std::fixed << value_s << " s";
  return text.str();
}

// Sagittal position of the right ankle in front of the hip, for a leg of human proportions.
double right_ankle_forward_m(const GaitCycle& cycle, double t_s) {
  const double hip_rad = cycle.angle_rad(*cycle.find("hip_flexion"), Side::kRight, t_s);
  const double knee_rad = cycle.angle_rad(*cycle.find("knee_angle"), Side::kRight, t_s);
  // OpenSim's knee_angle is negative in flexion, so the shank points hip_flexion + knee_angle forward.
  return kThighLengthM * std::sin(hip_rad) + kShankLengthM * std::sin(hip_rad + knee_rad);
}

}  // namespace

GaitCycle fit_symmetric_cycle(const Motion& recording, double period_s, double phase0_time_s,
                              double* squared_residual_rad2) {
  const std::vector<LegColumns> legs = leg_columns(recording);
  const SymmetricSolution solution = solve_symmetric(recording, legs, period_s, phase0_time_s);
  if (!solution.full_rank)
    throw InputError(recording.source, "the two legs together do not cover a whole stride of " + seconds_text(period_s));

  GaitCycle cycle;
  cycle.source = recording.source;
  cycle.period_s = period_s;
  cycle.source_rate_hz = recording.mean_rate_hz();
  cycle.phase0_source_time_s = phase0_time_s;
  Eigen::Index fitted_index = 0;
  for (const LegColumns& leg : legs) {
    CycleCoordinate coordinate;
    coordinate.name = std::string(leg.coordinate);
    coordinate.series.cos_rad.assign(kStrideHarmonics, 0.0);
    coordinate.series.sin_rad.assign(kStrideHarmonics, 0.0);
    if (leg.locked) {
      coordinate.fit = CoordinateFit::kLocked;
      coordinate.rms_residual_rad = std::max(rms_about_mean(*leg.right), rms_about_mean(*leg.left));
    } else {
      const Eigen::VectorXd coefficients = solution.coefficients.col(fitted_index);
      coordinate.series.mean_rad = coefficients(0);
      for (std::size_t h = 1; h <= kStrideHarmonics; ++h) {
        coordinate.series.cos_rad[h - 1] = coefficients(static_cast<Eigen::Index>(2 * h - 1));
        coordinate.series.sin_rad[h - 1] = coefficients(static_cast<Eigen::Index>(2 * h));
      }
      coordinate.rms_residual_rad = std::sqrt(solution.residuals.col(fitted_index).squaredNorm() /
                                              static_cast<double>(solution.residuals.rows()));
      ++fitted_index;
    }
    cycle.coordinates.push_back(std::move(coordinate));
  }
  if (squared_residual_rad2 != nullptr) *squared_residual_rad2 = solution.residuals.squaredNorm();
  return cycle;
}

GaitCycle extract_stride(const Motion& recording, const ProgressFn& progress) {
  const std::vector<LegColumns> legs = leg_columns(recording);
  for (std::string_view needed : {std::string_view("hip_flexion"), std::string_view("knee_angle")}) {
    if (std::find_if(legs.begin(), legs.end(), [&](const LegColumns& leg) {
          return leg.coordinate == needed && leg.locked;
        }) != legs.end())
      throw InputError(recording.source, std::string(needed) + " does not move: not a walk");
  }
  const std::size_t min_frames = 1 + 2 * kStrideHarmonics;
  if (recording.frame_count() < min_frames)
    throw InputError(recording.source, "has " + std::to_string(recording.frame_count()) +
                                           " frames; the stride fit needs at least " + std::to_string(min_frames));
  // The left leg fills the phases the right leg missed only if the recording lasts half a stride or more.
  const double longest_period_s = std::min(kStrideSearchMaxS, 2.0 * recording.duration_s());
  if (longest_period_s <= kStrideSearchMinS)
    throw InputError(recording.source, "lasts " + seconds_text(recording.duration_s()) +
                                           ", less than half of the shortest stride searched (" +
                                           seconds_text(kStrideSearchMinS) + ")");

  const double phase0_time_s = recording.time_s.front();
  const auto cost = [&](double period_s) {
    const SymmetricSolution solution = solve_symmetric(recording, legs, period_s, phase0_time_s);
    return solution.full_rank ? solution.residuals.squaredNorm() : std::numeric_limits<double>::infinity();
  };
  const auto grid_steps = static_cast<std::size_t>(std::floor((longest_period_s - kStrideSearchMinS) / kPeriodGridStepS));
  std::size_t best_step = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (std::size_t step = 0; step <= grid_steps; ++step) {
    const double step_cost = cost(kStrideSearchMinS + static_cast<double>(step) * kPeriodGridStepS);
    if (step_cost < best_cost) {
      best_cost = step_cost;
      best_step = step;
    }
    report(progress, "stride period search", step + 1, grid_steps + 1);
  }
  if (best_step == 0 || best_step == grid_steps)
    throw InputError(recording.source, "no stride period between " + seconds_text(kStrideSearchMinS) + " and " +
                                           seconds_text(longest_period_s) +
                                           " fits the left/right half-stride model (best at the edge of the range)");
  const double grid_period_s = kStrideSearchMinS + static_cast<double>(best_step) * kPeriodGridStepS;
  const double period_s = golden_section_minimum(cost, grid_period_s - kPeriodGridStepS,
                                                 grid_period_s + kPeriodGridStepS, kPeriodToleranceS);

  // Heel strike: the right ankle's most forward instant, on a grid over the stride, then refined.
  const GaitCycle provisional = fit_symmetric_cycle(recording, period_s, phase0_time_s);
  const double grid_step_s = period_s / static_cast<double>(kPhaseGridPoints);
  std::size_t best_phase = 0;
  for (std::size_t p = 1; p < kPhaseGridPoints; ++p) {
    if (right_ankle_forward_m(provisional, static_cast<double>(p) * grid_step_s) >
        right_ankle_forward_m(provisional, static_cast<double>(best_phase) * grid_step_s))
      best_phase = p;
  }
  const double heel_strike_s = golden_section_minimum(
      [&](double t_s) { return -right_ankle_forward_m(provisional, t_s); },
      (static_cast<double>(best_phase) - 1.0) * grid_step_s, (static_cast<double>(best_phase) + 1.0) * grid_step_s,
      kPhaseToleranceS);

  // Refitting with the new origin gives the same curves, shifted so that t = 0 is the heel strike.
  const double phase0_in_recording_s = phase0_time_s + std::fmod(heel_strike_s + period_s, period_s);
  GaitCycle cycle = fit_symmetric_cycle(recording, period_s, phase0_in_recording_s);
  std::ostringstream provenance;
  provenance.precision(3);
  provenance << std::fixed << "OpenSim .mot recording, " << recording.frame_count() << " frames, t = "
             << recording.time_s.front() << " .. " << recording.time_s.back() << " s";
  cycle.provenance = provenance.str();
  cycle.phase0_event = "right heel strike, estimated as the right ankle's most forward position";
  return cycle;
}

}  // namespace gait::motion
