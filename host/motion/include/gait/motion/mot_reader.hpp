#pragma once
/// \file
/// Reader for OpenSim motion/storage files (.mot, .sto), e.g. the IK output of the Gait2354 pipeline:
///
///     <name line>               (any text, e.g. "Coordinates")
///     version=1                 (other key=value lines are allowed and ignored)
///     nRows=73                  number of data rows
///     nColumns=24               number of columns, time included
///     inDegrees=yes             yes: angles are in degrees; no: in radians
///     endheader
///     time  pelvis_tilt ...     column names, the first one "time"
///     0.40  5.186 ...           nRows rows of nColumns numbers
///
/// Fields are separated by tabs or spaces. Every value must be a finite number, times must increase
/// strictly, and the counts must match the header. Angles come out in radians; columns named like OpenSim's
/// translational coordinates (`*_tx`, `*_ty`, `*_tz`) are metres and are never converted.

#include <string>
#include <string_view>

#include "gait/motion/motion.hpp"

namespace gait::motion {

/// True for the names OpenSim gives translational coordinates (suffix _tx, _ty or _tz).
bool is_translation_coordinate(std::string_view column_name);

/// Parses the text of a .mot file; `source` names it in errors: InputError(source, "line N: ...").
Motion parse_mot(std::string_view text, const std::string& source);
/// Reads and parses a .mot file.
Motion read_mot(const std::string& path);

}  // namespace gait::motion
