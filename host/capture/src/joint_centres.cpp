#include "gait/capture/joint_centres.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "gait/common/error.hpp"

namespace gait::capture {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr std::size_t kSides = 2;
constexpr const char* kSideNames[kSides] = {"right", "left"};

// Harrington et al. 2007, Table 3 (the regression on pelvis width and depth), in millimetres in the
// pelvis frame: x anterior, y superior, z towards the joint's side.
constexpr double kHjcPosteriorPerDepth = 0.24, kHjcPosteriorOffsetMm = 9.9;
constexpr double kHjcInferiorPerWidth = 0.30, kHjcInferiorOffsetMm = 10.9;
constexpr double kHjcLateralPerWidth = 0.33, kHjcLateralOffsetMm = 7.3;
constexpr double kMetresPerMm = 1e-3;

// A cluster whose markers span less than this (m) in its second direction is a line, not a frame.
constexpr double kDegenerateClusterM = 5e-3;
// A joint whose segments turn less than this relative to each other never shows its axis.
constexpr double kMinJointRangeRad = 0.1;

Vector3d at(const MarkerSet& markers, const std::string& name, std::size_t frame, const char* needed_for) {
  const Point3_m& p = markers.marker(name, needed_for)[frame];
  return Vector3d(p[0], p[1], p[2]);
}

// A rigid segment seen through its markers: per frame, the rotation and translation that carry the
// cluster's shape in its first frame (centred) onto the frame's markers, x_lab = R x_ref + d, by the
// least-squares fit of Söderkvist & Wedin (1993), the SVD solution.
struct SegmentPose {
  std::vector<Matrix3d> rotation;
  std::vector<Vector3d> translation_m;
};

SegmentPose track_segment(const MarkerSet& markers, const std::vector<std::string>& names, const char* segment) {
  const std::size_t frames = markers.frame_count();
  const std::size_t n = names.size();
  std::vector<Vector3d> shape(n);
  Vector3d centroid0 = Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) centroid0 += at(markers, names[i], 0, segment);
  centroid0 /= static_cast<double>(n);
  Matrix3d spread = Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    shape[i] = at(markers, names[i], 0, segment) - centroid0;
    spread += shape[i] * shape[i].transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Matrix3d> principal(spread);
  if (std::sqrt(principal.eigenvalues()(1) / static_cast<double>(n)) < kDegenerateClusterM)
    throw InputError(markers.source, std::string("the ") + segment + " markers lie on a line: they do not give the segment's orientation");

  SegmentPose pose;
  pose.rotation.resize(frames);
  pose.translation_m.resize(frames);
  for (std::size_t k = 0; k < frames; ++k) {
    Vector3d centroid = Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) centroid += at(markers, names[i], k, segment);
    centroid /= static_cast<double>(n);
    Matrix3d covariance = Matrix3d::Zero();
    for (std::size_t i = 0; i < n; ++i) covariance += (at(markers, names[i], k, segment) - centroid) * shape[i].transpose();
    const Eigen::JacobiSVD<Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Matrix3d reflection_fix = Matrix3d::Identity();
    reflection_fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    pose.rotation[k] = svd.matrixU() * reflection_fix * svd.matrixV().transpose();
    pose.translation_m[k] = centroid;
  }
  return pose;
}

// The SCoRE system of a joint between two segments, solved as a hinge: the least-squares point fixed
// in both frames, with the direction the motion determines least (the axis) left free. Per frame the
// joint's lab position is point(t) + s · axis(t) for the scalar s a rule chooses.
struct HingeFit {
  std::vector<Vector3d> point_m, axis;
  double rms_m = 0.0;  ///< the residual of the fitted point, both segments' versions of it apart
};

HingeFit fit_hinge(const SegmentPose& a, const SegmentPose& b, const std::string& source, const std::string& joint) {
  const std::size_t frames = a.rotation.size();
  double largest_turn_rad = 0.0;
  const Matrix3d relative0 = a.rotation[0].transpose() * b.rotation[0];
  Eigen::MatrixXd system(3 * frames, 6);
  Eigen::VectorXd rhs(3 * frames);
  for (std::size_t k = 0; k < frames; ++k) {
    system.block<3, 3>(3 * static_cast<Eigen::Index>(k), 0) = a.rotation[k];
    system.block<3, 3>(3 * static_cast<Eigen::Index>(k), 3) = -b.rotation[k];
    rhs.segment<3>(3 * static_cast<Eigen::Index>(k)) = b.translation_m[k] - a.translation_m[k];
    const Eigen::AngleAxisd turn(relative0.transpose() * (a.rotation[k].transpose() * b.rotation[k]));
    largest_turn_rad = std::max(largest_turn_rad, std::abs(turn.angle()));
  }
  if (largest_turn_rad < kMinJointRangeRad)
    throw InputError(source, "the " + joint + " hardly moves: its centre cannot be found from the motion");
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(system, Eigen::ComputeThinU | Eigen::ComputeThinV);
  // The least-squares solution without the last (smallest) singular direction, which is the axis.
  Eigen::VectorXd centres = Eigen::VectorXd::Zero(6);
  const Eigen::VectorXd projected = svd.matrixU().transpose() * rhs;
  for (Eigen::Index i = 0; i < 5; ++i) centres += svd.matrixV().col(i) * (projected(i) / svd.singularValues()(i));
  const Eigen::VectorXd free_direction = svd.matrixV().col(5);

  HingeFit fit;
  fit.point_m.resize(frames);
  fit.axis.resize(frames);
  double squared_sum = 0.0;
  for (std::size_t k = 0; k < frames; ++k) {
    const Vector3d in_a = a.rotation[k] * centres.head<3>() + a.translation_m[k];
    const Vector3d in_b = b.rotation[k] * centres.tail<3>() + b.translation_m[k];
    fit.point_m[k] = 0.5 * (in_a + in_b);
    fit.axis[k] = 0.5 * (a.rotation[k] * free_direction.head<3>() + b.rotation[k] * free_direction.tail<3>());
    squared_sum += (in_a - in_b).squaredNorm();
  }
  fit.rms_m = std::sqrt(squared_sum / static_cast<double>(frames));
  return fit;
}

void add_point(MarkerSet& markers, const std::string& name, const std::vector<Vector3d>& points_m) {
  if (markers.find_marker(name)) throw InputError(markers.source, "already has a point named '" + name + "'");
  std::vector<Point3_m> trajectory(points_m.size());
  for (std::size_t k = 0; k < points_m.size(); ++k) trajectory[k] = {points_m[k].x(), points_m[k].y(), points_m[k].z()};
  markers.marker_names.push_back(name);
  markers.positions_m.push_back(std::move(trajectory));
}

}  // namespace

std::vector<std::string> JointCentreModel::all_markers() const {
  std::vector<std::string> names = pelvis;
  for (const Leg& leg : legs) {
    for (const auto* cluster : {&leg.thigh, &leg.shank, &leg.foot}) names.insert(names.end(), cluster->begin(), cluster->end());
    names.insert(names.end(), {leg.heel, leg.first_metatarsal, leg.fifth_metatarsal});
  }
  return names;
}

const std::vector<JointCentreModel>& known_joint_centre_models() {
  static const std::vector<JointCentreModel> models = [] {
    JointCentreModel gait2354;
    gait2354.name = "OpenSim Gait2354 markers";
    gait2354.pelvis = {"R.ASIS", "L.ASIS", "V.Sacral"};
    for (std::size_t s = 0; s < kSides; ++s) {
      const std::string p = s == 0 ? "R." : "L.";
      JointCentreModel::Leg& leg = gait2354.legs[s];
      leg.thigh = {p + "Thigh.Upper", p + "Thigh.Front", p + "Thigh.Rear"};
      leg.shank = {p + "Shank.Upper", p + "Shank.Front", p + "Shank.Rear"};
      leg.foot = {p + "Heel", p + "Midfoot.Sup", p + "Midfoot.Lat", p + "Toe.Tip", p + "Toe.Med", p + "Toe.Lat"};
      leg.heel = p + "Heel";
      leg.first_metatarsal = p + "Toe.Med";
      leg.fifth_metatarsal = p + "Toe.Lat";
      gait2354.added.legs[s] = {p + "HJC", p + "KJC", p + "AJC", p + "MT"};
    }
    gait2354.added.name = "Gait2354 estimated joint centres";
    return std::vector<JointCentreModel>{gait2354};
  }();
  return models;
}

const JointCentreModel* find_joint_centre_model(const MarkerSet& markers) { return first_complete(known_joint_centre_models(), markers); }

JointCentreFit add_joint_centres(MarkerSet& markers, const JointCentreModel& model) {
  const std::size_t frames = markers.frame_count();
  if (frames == 0) throw InputError(markers.source, "has no frames to estimate joint centres from");
  for (const std::string& name : model.all_markers())
    for (const Point3_m& p : markers.marker(name, "the joint-centre estimate"))
      if (!is_visible(p)) throw InputError(markers.source, "marker " + name + " has a gap where joint centres are estimated");

  JointCentreFit fit;
  const char* const pelvis = "pelvis (hip centre regression)";
  for (std::size_t s = 0; s < kSides; ++s) {
    const JointCentreModel::Leg& leg = model.legs[s];
    const std::string side = kSideNames[s];
    // Hip: Harrington's regression in the pelvis frame of this frame's markers.
    std::vector<Vector3d> hip(frames), ankle(frames), knee(frames), toe(frames);
    for (std::size_t k = 0; k < frames; ++k) {
      const Vector3d right_asis = at(markers, model.pelvis[0], k, pelvis), left_asis = at(markers, model.pelvis[1], k, pelvis);
      const Vector3d sacrum = at(markers, model.pelvis[2], k, pelvis);
      const Vector3d mid_asis = 0.5 * (right_asis + left_asis);
      const double width_mm = (right_asis - left_asis).norm() / kMetresPerMm;
      const Vector3d to_right = (right_asis - left_asis).normalized();
      const Vector3d anterior_raw = mid_asis - sacrum;
      const Vector3d anterior = (anterior_raw - anterior_raw.dot(to_right) * to_right).normalized();
      const double depth_mm = anterior_raw.norm() / kMetresPerMm;
      const Vector3d superior = to_right.cross(anterior);
      const Vector3d lateral = s == 0 ? to_right : Vector3d(-to_right);
      hip[k] = mid_asis + kMetresPerMm * (-(kHjcPosteriorPerDepth * depth_mm + kHjcPosteriorOffsetMm) * anterior -
                                          (kHjcInferiorPerWidth * width_mm + kHjcInferiorOffsetMm) * superior +
                                          (kHjcLateralPerWidth * width_mm + kHjcLateralOffsetMm) * lateral);
    }

    const SegmentPose thigh = track_segment(markers, leg.thigh, (side + " thigh").c_str());
    const SegmentPose shank = track_segment(markers, leg.shank, (side + " shank").c_str());
    const SegmentPose foot = track_segment(markers, leg.foot, (side + " foot").c_str());

    // Ankle: the shank–foot axis where it crosses the foot's midline plane. The plane is fixed in the
    // foot, so one s (taken in the first frame) holds for every frame.
    const HingeFit ankle_axis = fit_hinge(shank, foot, markers.source, side + " ankle");
    {
      const Vector3d heel = at(markers, leg.heel, 0, "the foot midline");
      const Vector3d first = at(markers, leg.first_metatarsal, 0, "the foot midline");
      const Vector3d fifth = at(markers, leg.fifth_metatarsal, 0, "the foot midline");
      // The midline plane holds the heel and the point between the metatarsal heads, and stands upright
      // on the sole (heel and both heads).
      const Vector3d sole_normal = (first - heel).cross(fifth - heel);
      const Vector3d normal = (0.5 * (first + fifth) - heel).cross(sole_normal).normalized();
      const double along = normal.dot(ankle_axis.axis[0]);
      if (std::abs(along) < 1e-3 * ankle_axis.axis[0].norm())
        throw InputError(markers.source, "the " + side + " ankle axis runs along the foot's midline plane");
      const double s_ankle = -normal.dot(ankle_axis.point_m[0] - heel) / along;
      for (std::size_t k = 0; k < frames; ++k) ankle[k] = ankle_axis.point_m[k] + s_ankle * ankle_axis.axis[k];
    }
    // Knee: the thigh–shank axis point closest, in the least-squares sense, to the hip–ankle line.
    const HingeFit knee_axis = fit_hinge(thigh, shank, markers.source, side + " knee");
    double numerator = 0.0, denominator = 0.0;
    for (std::size_t k = 0; k < frames; ++k) {
      const Vector3d line = (ankle[k] - hip[k]).normalized();
      const Matrix3d across = Matrix3d::Identity() - line * line.transpose();
      const Vector3d axis_across = across * knee_axis.axis[k];
      numerator += axis_across.dot(across * (knee_axis.point_m[k] - hip[k]));
      denominator += axis_across.squaredNorm();
    }
    const double s_knee = -numerator / denominator;
    for (std::size_t k = 0; k < frames; ++k) {
      knee[k] = knee_axis.point_m[k] + s_knee * knee_axis.axis[k];
      toe[k] = 0.5 * (at(markers, leg.first_metatarsal, k, "the forefoot point") + at(markers, leg.fifth_metatarsal, k, "the forefoot point"));
    }
    fit.knee_rms_m[s] = knee_axis.rms_m;
    fit.ankle_rms_m[s] = ankle_axis.rms_m;

    const LegPoints& names = model.added.legs[s];
    add_point(markers, names.hip, hip);
    add_point(markers, names.knee, knee);
    add_point(markers, names.ankle, ankle);
    add_point(markers, names.toe, toe);
  }
  return fit;
}

}  // namespace gait::capture
