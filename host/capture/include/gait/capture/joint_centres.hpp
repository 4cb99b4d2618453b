#pragma once
/// \file
/// Joint centres for recordings that have skin markers only, like OpenSim's subject01_walk1.trc
/// (the Gait2354 marker set: ASIS and sacrum, three-marker thigh and shank clusters, four foot markers
/// and the first and fifth metatarsal heads). The marker IK (eq. 18) needs hip, knee and ankle centres
/// and a forefoot point; this estimates them per frame and adds them as points to the MarkerSet.
///
///   hip    Harrington et al. (2007, J Biomech 40:595) regression in the pelvis frame from the pelvis
///          width (ASIS to ASIS) and depth (mid-ASIS to sacrum); ±1 cm, and no hip motion needed.
///   ankle  the shank–foot rotation axis by SCoRE (Ehrig et al. 2006, J Biomech 39:2798: the point fixed
///          in both segments' frames, by linear least squares over the frames), taken as a hinge; the
///          centre is where that axis meets the foot's midline plane (through the heel and the point
///          between the metatarsal heads, upright on the sole).
///   knee   the thigh–shank axis the same way; along it, the point closest on average to the line from
///          the hip centre to the ankle centre: the hip, knee and ankle centres of a normal leg are
///          aligned in the frontal plane (the mechanical axis, within a few degrees).
///   toe    midway between the first and fifth metatarsal heads, the MT2 head's stand-in.
///
/// Walking moves the knee and ankle mostly about one axis, so the SCoRE point along that axis is not
/// determined by the motion; the hinge treatment makes the rule above decide it instead of noise.

#include <string>
#include <vector>

#include "gait/capture/marker_ik.hpp"
#include "gait/capture/marker_set.hpp"

namespace gait::capture {

/// A marker set whose joint centres can be estimated: the skin markers each estimate needs, and the
/// IK map of the points it adds.
struct JointCentreModel {
  std::string name;
  std::vector<std::string> pelvis;  ///< right ASIS, left ASIS, sacrum (mid-PSIS)
  struct Leg {
    std::vector<std::string> thigh;  ///< >= 3 markers on the thigh
    std::vector<std::string> shank;  ///< >= 3 markers on the shank
    std::vector<std::string> foot;   ///< >= 3 markers on the foot
    std::string heel;                              ///< on the foot's midline, at the back
    std::string first_metatarsal, fifth_metatarsal;  ///< the forefoot's medial and lateral edges
  };
  std::array<Leg, 2> legs;  ///< [right, left]
  IkMarkerMap added;        ///< the names of the points added, as an IK map

  std::vector<std::string> all_markers() const;
};

/// The models known to the project (OpenSim Gait2354).
const std::vector<JointCentreModel>& known_joint_centre_models();
/// The first known model whose markers all exist in `markers`, or nullptr.
const JointCentreModel* find_joint_centre_model(const MarkerSet& markers);

/// What add_joint_centres() found, per leg: how well each rotation axis fits.
struct JointCentreFit {
  /// SCoRE residual (rms over frames of the distance between the centre as the two segments carry it), m.
  std::array<double, 2> knee_rms_m{}, ankle_rms_m{};
};

/// Adds the points of `model.added` to `markers`, which must show every marker of the model in every
/// frame (fill gaps and cut to visible_frames() first). Throws InputError(markers.source, ...) for a
/// missing marker, a degenerate cluster (markers in a line) or a joint that does not move.
JointCentreFit add_joint_centres(MarkerSet& markers, const JointCentreModel& model);

}  // namespace gait::capture
