#pragma once
/// \file
/// Which foot a gait table stands on at each instant, as the filter planned it, derived from the table
/// itself: format v1 has no field for the support phase, and deriving it keeps the format and the
/// firmware unchanged (shared/TABLE_FORMAT.md, "Support phase").
///
/// The filter plans one step in right single support of duration T, from a double-support pose (both
/// soles flat on the ground) to its mirror image, and writes the stride as that step on [0, T) followed
/// by its mirror image E·q(t − T) on [T, 2T) in left single support (strideState(), and the dense check's
/// `t < T ? right : left`). A table is read as such a filter stride when
///  1. it loops, has an odd number of keys, and its middle key lies at exactly half the duration D;
///  2. every key of the second half is the mirror of the key D/2 earlier: each joint at the angle its
///     mirror partner (robot::Robot::mirror, the filter's E) played then, within the rounding of the two keys
///     to Q4 (1/16 servo unit);
///  3. at t = 0 and t = D/2 both soles are flat on the ground, as the filter's step ends are: the swing
///     sole within the dense check's touchdown height and tilt (CheckLimits defaults) of the stance sole.
///  4. the trailing (left) sole leaves the ground within the step. The step's double-support phase S
///     ends at the last key up to which that sole still stands where it stood at t = 0, measured every
///     millisecond: within the dense check's touchdown height (kGroundToleranceM) and drift bound
///     (kTrailingSoleDriftM). The filter puts a key where its phase ends (writeStrideTable()), and a
///     filter step without one swings the sole before its second key.
/// Then
///
///     support(t) = double  if (t mod D/2) <= S
///                  right   if (t mod D) <  D/2, otherwise
///                  left    if (t mod D) >= D/2, otherwise
///
/// (strideSupport()), so t = D, the seam, is the start of the next stride. Any other table has no
/// planned support. In particular a `--kinematic` table: the built-in walk is left-right symmetric by
/// construction and passes 2, but its stride starts at the human's right heel strike, where the landing
/// foot is not flat, so it fails 3.

#include <cstdint>
#include <string>
#include <vector>

#include "gait/dynamics/contact.hpp"
#include "gait/robot/robot.hpp"

namespace gait::filter {

class StrideSupport {
 public:
  /// Derives the plan of a table image that gt_table_open() accepts (else std::invalid_argument). A table
  /// that drives an ID the robot's servo map does not have is unplanned.
  StrideSupport(const std::vector<std::uint8_t>& image, const robot::Robot& robot);

  /// True if the table is a filter stride (see the file comment).
  bool planned() const { return planned_; }
  /// When !planned(): which condition failed, for people ("its second half is not the mirror ...").
  const std::string& why_unplanned() const { return why_unplanned_; }
  /// "double", "right" or "left" at table time t_us (modulo the duration), "none" for an unplanned table.
  const char* at(std::uint32_t t_us) const;
  /// The double-support phase that begins each step (0: none), as the table shows it (see 4 above).
  std::uint32_t double_support_us() const { return double_support_us_; }

 private:
  bool planned_ = false;
  std::string why_unplanned_;
  std::uint32_t duration_us_ = 0;
  std::uint32_t step_us_ = 0;
  std::uint32_t double_support_us_ = 0;
};

}  // namespace gait::filter
