#pragma once
/// \file
/// Reader for C3D motion-capture files (https://www.c3d.org, "The C3D File Format User Guide"): 512-byte
/// blocks holding a header, a parameter section (groups such as POINT and ANALOG with typed, dimensioned
/// parameters) and the frames. Each frame holds X, Y, Z and a residual word per 3D point, then the analog
/// samples taken during that frame; values are 16-bit integers times POINT:SCALE, or IEEE floats when
/// POINT:SCALE is negative. Only files written by an Intel processor (little-endian IEEE, processor type
/// 84) are read; DEC (VAX floats) and MIPS (big-endian) files are rejected with a message.
///
/// A point whose residual word is negative was not seen by the cameras and becomes NaN. Positions come out in
/// metres (POINT:UNITS must be mm, cm or m); analog samples in their ANALOG:UNITS after offset and scaling.

#include <cstdint>
#include <string>
#include <vector>

#include "gait/capture/marker_set.hpp"

namespace gait::capture {

/// The analog channels of a C3D file (force plates, EMG), sampled at a multiple of the point rate.
struct C3dAnalog {
  double rate_hz = 0.0;
  std::vector<std::string> labels;               ///< ANALOG:LABELS, trailing spaces removed
  std::vector<std::string> units;                ///< ANALOG:UNITS per channel (empty if absent)
  std::vector<std::vector<double>> samples;      ///< samples[channel][sample], (raw - OFFSET) · GEN_SCALE · SCALE
};

/// What a C3D file holds that the project uses.
struct C3dFile {
  MarkerSet markers;                 ///< POINT data in metres; times (first frame - 1 + k) / rate
  std::string point_units;           ///< POINT:UNITS as written ("mm")
  bool float_format = false;         ///< true if the frames hold IEEE floats (POINT:SCALE < 0)
  double point_scale = 0.0;          ///< POINT:SCALE as written
  std::size_t first_frame = 1;       ///< the 1-based frame number of the first frame (header word 4)
  C3dAnalog analog;
  std::size_t force_plate_count = 0; ///< FORCE_PLATFORM:USED, 0 if absent
};

/// Decodes the bytes of a C3D file; `source` names it in errors: InputError(source, "...").
C3dFile parse_c3d(const std::vector<std::uint8_t>& bytes, const std::string& source);
/// Reads and decodes a C3D file.
C3dFile read_c3d(const std::string& path);

}  // namespace gait::capture
