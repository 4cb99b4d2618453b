#pragma once
/// \file
/// The stock motion engine's interpolation, modelled on the public DARwIn-OP Action engine as the
/// reference notes describe it (`cm530-and-dynamixel.md` §4.3); ROBOTIS's CM-5xx source is closed, so
/// the model is UNCONFIRMED as stock behaviour. What it does:
///
/// - Time runs in engine ticks of 8 ms. A page's speed rate r becomes the speed byte s = round(32·r),
///   and a step of T time units (8 ms each) lasts N = max(1, floor(32·T / s)) ticks, its pause
///   floor(32·P / s) ticks: a rate above 1 plays faster. (The notes give the pause this way but the step
///   as T·s >> 5, which with s = 32·r would make rate 2 play twice as slowly, against the RoboPlus manual
///   and the ~0.22 s stride the stock walk is known for; the time is taken like the pause. UNCONFIRMED.)
/// - Each step is PRE (A ticks: the speed ramps linearly from the speed the joint arrives with to the
///   step's main speed), MAIN (N − 2A ticks at the main speed) and POST (A ticks), then the pause.
///   A is the page's ctrl_inertial_force (the Action engine's accel byte, UNCONFIRMED mapping),
///   clamped to (N − 1)/2 when N ≤ 2A.
/// - Per joint, the engine looks ahead to the next step's target (the next step of the page, else the
///   first step of the next page played). If the joint keeps moving the same way through this step's
///   target and there is no pause, the step ends at its main speed (NONE_ZERO_FINISH) and the next step
///   starts from it; otherwise (a turn, a stop, a pause, the chain's last step) it decelerates to 0 in
///   POST (ZERO_FINISH). The main speed is the one that lands exactly on the target after N ticks.
/// - The last tick of a step writes its exact target; goal positions are whole servo units (the
///   continuous path rounded to the nearest unit; the Action engine's fixed-point arithmetic may differ
///   from it by a unit, UNCONFIRMED).
/// - A page plays `repeat` times in a row before the chain goes on. IDs that `enable=` leaves out are
///   not driven: they hold the first step's position.
/// Not modelled: the Action engine's speed clamp, the joint offsets of a RoboPlus Task, and whatever the
/// stock firmware does between sections (the DARwIn code may spend a tick per section change).

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "gait/roboplus/mtn.hpp"

namespace gait::roboplus {

/// Engine tick: 8 ms (TIME_UNIT of the Action engine).
constexpr unsigned kEngineTickUs = 8000;

/// A chain of pages to play, in order (each page already repeated as often as it plays).
struct PageChain {
  std::vector<int> pages;
  /// The chain is one period of a loop: its last page goes on into its first, so the first step starts
  /// with the speed the last one ends with. Otherwise it starts from rest and ends at rest.
  bool loops = false;
};

/// The pages `listed`, in order; the run of listed pages that loops through their Next links (each
/// page's next is the following one, the last's next the first of the run) is played `repeat` times,
/// and each page its own repeat count. The chain loops if the whole list is such a run. Throws
/// InputError(file.source, ...) for a page that does not exist or has no steps, or a repeat below 1.
PageChain make_chain(const MtnFile& file, const std::vector<int>& listed, int repeat);

/// When a played step begins and how it is split.
struct PlayedStep {
  int page = 0;
  std::size_t step = 0;  ///< 0-based in its page
  std::size_t first_tick = 0;
  int ticks = 0;        ///< N
  int accel_ticks = 0;  ///< A after the clamp
  int pause_ticks = 0;
};

/// The engine's output: goal positions for every ID at every tick, tick 0 being the pose the chain
/// starts from (for a loop the pose it comes round to: the last step's targets).
struct Schedule {
  std::vector<std::array<double, kMtnIdCount>> position;  ///< [tick][id]: the continuous path, servo units
  std::vector<std::array<double, kMtnIdCount>> velocity;  ///< [tick][id]: its speed, units per tick (the mean
                                                          ///< of both sides where the speed jumps)
  std::vector<PlayedStep> steps;
  bool loops = false;

  std::size_t tick_count() const { return position.size() - 1; }  ///< ticks from the first to the last pose
  /// The goal position sent at a tick: the path rounded to a whole unit.
  int goal(std::size_t tick, std::size_t id) const;
};

/// Plays `chain` through the engine model. A looping chain is played twice from the last step's pose
/// and the second pass returned, so the speeds carried across the seam are the steady state.
Schedule play(const MtnFile& file, const PageChain& chain);

/// A schedule for a robot's servos, in the order of `dxl_ids` (a servo map's): what a table is fitted to.
struct ServoSchedule {
  std::vector<std::vector<double>> units;        ///< [tick][servo] the path, servo units
  std::vector<std::vector<double>> units_per_s;  ///< [tick][servo] its speed
  std::vector<std::size_t> step_end_ticks;       ///< where each step's move and its pause end
};
/// Throws InputError(file.source, ...) if an ID is not one of the motion file's 0..25.
ServoSchedule for_servos(const Schedule& schedule, const std::vector<int>& dxl_ids, const std::string& source);

/// The compliance the played pages give the servos `dxl_ids`, as CSV for the physics check (a v1 table
/// has no place for it): a header `time_s,dxl_id,level,slope`, then one row per servo at time 0 and one
/// wherever a later page changes its level; slope = 2^level (the AX-12A's CW = CCW compliance slope).
std::string compliance_csv(const MtnFile& file, const Schedule& schedule, const std::vector<int>& dxl_ids);

}  // namespace gait::roboplus
