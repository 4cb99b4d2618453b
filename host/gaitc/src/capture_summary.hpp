#pragma once
// gaitc motion for motion-capture files (.trc, .c3d, .bvh): what the file holds (frames, rate, markers or
// joints, gaps) and the gait found in it (events, strides, treadmill).

#include <string>

namespace gaitc {

/// True for the file names the capture readers take, by extension (.trc, .c3d, .bvh, any case).
bool is_capture_file(const std::string& path);

/// Prints the summary on stdout. `bvh_metres_per_unit` is the length of one BVH unit (1 for a file in
/// metres). Throws gait::InputError for a malformed file or a marker gap too long to interpolate.
void print_capture_summary(const std::string& path, double bvh_metres_per_unit);

}  // namespace gaitc
