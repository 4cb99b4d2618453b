#pragma once
/// \file
/// Reader for the marker files of OpenSim and Motion Analysis (.trc), tab-separated:
///
///     PathFileType  4  (X/Y/Z)  subject01_walk1.trc
///     DataRate  CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  ...   (header keys)
///     60.00     60.00       151        41          mm     60.00         ...   (their values)
///     Frame#  Time  R.ASIS  <tab> <tab>  L.ASIS ...                          (one name per 3 columns)
///             X1  Y1  Z1  X2  Y2  Z2 ...
///     <optional blank line>
///     1  0.000000  617.24  1055.27  170.78 ...                               (NumFrames rows)
///
/// An empty cell is a gap (the marker was not seen) and becomes NaN. Units may be mm, cm or m; positions
/// come out in metres. NumFrames and NumMarkers must match the names and rows, and times must increase.

#include <string>
#include <string_view>

#include "gait/capture/marker_set.hpp"

namespace gait::capture {

/// Parses the text of a .trc file; `source` names it in errors: InputError(source, "line N: ...").
MarkerSet parse_trc(std::string_view text, const std::string& source);
/// Reads and parses a .trc file.
MarkerSet read_trc(const std::string& path);

}  // namespace gait::capture
