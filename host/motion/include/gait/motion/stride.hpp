#pragma once
/// \file
/// Stride extraction: one symmetric GaitCycle from a walking recording, with the stride period and phase
/// found from the joint angles themselves (no force plates needed).
///
/// Model: the right-leg samples at t and the left-leg samples at t − T/2 are samples of one periodic curve
/// per coordinate, a Fourier series of H harmonics. For a trial period T the series follow by linear least
/// squares over both legs together; the period is the T with the smallest squared residual summed over the
/// fitted coordinates, found on a grid and refined by golden-section search. Because the left leg covers the
/// phases the right leg missed, a recording a little shorter than one stride (the OpenSim example's 1.2 s
/// of a 1.235 s stride) still gives a whole cycle.
///
/// Phase 0 is put at the right heel strike, estimated as the instant the right ankle is furthest in front
/// of the hip in the sagittal plane (Zeni et al. 2008 use the heel marker; here the ankle position comes
/// from hip flexion and knee angle through a two-segment leg).

#include <cstddef>

#include "gait/common/progress.hpp"
#include "gait/motion/gait_cycle.hpp"
#include "gait/motion/motion.hpp"

namespace gait::motion {

/// Harmonics per coordinate of an extracted cycle and of the built-in walk. Six resolve features of about
/// 1/12 stride (0.1 s, the loading response); on the OpenSim walk the residual falls from 1.6° to 1.2° at
/// the knee going from 4 to 6 and stays there with more.
constexpr std::size_t kStrideHarmonics = 6;

/// The search range of the stride period: 0.8 s to 2.0 s spans human walking from brisk (150 steps/min)
/// to very slow (60 steps/min).
constexpr double kStrideSearchMinS = 0.8;
constexpr double kStrideSearchMaxS = 2.0;

/// Least-squares fit of the symmetric model with a given period and phase origin: phase 0 at
/// `phase0_time_s` of the recording. Needs the columns `<c>_r` and `<c>_l` of every kLegCoordinates entry.
/// Also returns the summed squared residual of the fitted coordinates (rad²).
GaitCycle fit_symmetric_cycle(const Motion& recording, double period_s, double phase0_time_s,
                              double* squared_residual_rad2 = nullptr);

/// The period search and the heel-strike phase described above. Throws InputError(recording.source, ...)
/// if a leg column is missing, the recording is too short, or no period inside the search range fits.
GaitCycle extract_stride(const Motion& recording, const ProgressFn& progress = {});

}  // namespace gait::motion
