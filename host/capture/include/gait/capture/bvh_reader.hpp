#pragma once
/// \file
/// Reader for Biovision hierarchy files (.bvh): a skeleton, then one row of channel values per frame.
///
///     HIERARCHY
///     ROOT Hips
///     {
///       OFFSET 0 0 0                                   (the joint in its parent's frame, file length unit)
///       CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
///       JOINT LeftHip { OFFSET ... CHANNELS 3 Zrotation Xrotation Yrotation ... }
///       End Site { OFFSET ... }                        (a leaf point without channels)
///     }
///     MOTION
///     Frames: 995
///     Frame Time: 0.008333
///     <one row of numbers per frame: every joint's channels, in hierarchy order>
///
/// Rotations are in degrees and compose in the order the channels are listed, whatever it is: channels
/// "Zrotation Xrotation Yrotation" give R = Rz · Rx · Ry, which maps the joint's frame into its parent's.
/// A joint's translation in its parent is OFFSET plus its position channels. BVH carries no length unit;
/// the caller says how many metres one unit is.

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "gait/capture/marker_set.hpp"

namespace gait::capture {

/// The CMU motion-capture BVH conversions are in "CMU units": one unit is (1/0.45) inch = 0.056444 m
/// (the factor by which yuki-koyama/bvh11's metre-scaled copies differ from the originals).
constexpr double kCmuBvhMetresPerUnit = 0.0254 / 0.45;

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

/// A joint or an End Site of the skeleton.
struct BvhJoint {
  std::string name;                 ///< the JOINT/ROOT name; "<parent>_End" for an End Site
  int parent = -1;                  ///< index into BvhMotion::joints; -1 for a root
  std::array<double, 3> offset{};   ///< in the parent's frame, file length units
  std::vector<BvhChannel> channels; ///< in file order; empty for an End Site
  std::size_t first_channel = 0;    ///< index of its first channel in a frame row
  bool end_site = false;
};

/// A parsed BVH file: skeleton and raw channel values.
struct BvhMotion {
  std::string source;
  std::vector<BvhJoint> joints;            ///< parents before children, in file order
  std::size_t channel_count = 0;           ///< values per frame row
  double frame_time_s = 0.0;
  std::vector<std::vector<double>> frames; ///< frames[k][channel]: length units or degrees

  std::size_t frame_count() const { return frames.size(); }
  double rate_hz() const { return 1.0 / frame_time_s; }
};

/// Parses the text of a .bvh file; `source` names it in errors: InputError(source, "line N: ...").
BvhMotion parse_bvh(std::string_view text, const std::string& source);
/// Reads and parses a .bvh file.
BvhMotion read_bvh(const std::string& path);

/// Forward kinematics of every joint and End Site, frame by frame: their world positions as a MarkerSet
/// (one marker per BvhJoint, same names and order), times k · frame time, in metres given
/// `metres_per_unit` (1 for a file in metres, kCmuBvhMetresPerUnit for the CMU conversions).
MarkerSet bvh_joint_positions(const BvhMotion& motion, double metres_per_unit);

}  // namespace gait::capture
