#pragma once

#include "common/calib/calibration.hpp"
#include "common/calib/still_segments.hpp"
#include "common/nav/gravity.hpp"

#include <span>

namespace reckon {

struct AccelEllipsoidParams {
    StillDetectionParams still;                   ///< how the still poses are found
    double gravity_mps2 = kStandardGravity_mps2;  ///< |a_true| at rest [m/s^2]
    /// Still periods whose mean readings point within this angle of each other are one
    /// orientation (a pose held twice) [deg].
    double same_orientation_deg = 10.0;
    /// Distinct orientations needed: the model has 9 unknowns; more let the fit check itself.
    int min_orientations = 12;
    /// Smallest accepted reciprocal condition number of the fit's normal matrix (offsets in
    /// units of g, the matrix dimensionless): below it the poses leave a direction of the
    /// parameters undetermined (all of them on one side, say).
    double min_conditioning = 1e-3;
    /// A pose whose mean is further than this from the fitted ellipsoid moved or was knocked [m/s^2].
    double max_pose_residual_mps2 = 0.05;
    double min_scale = 0.8, max_scale = 1.2;  ///< plausible eigenvalues of the scale matrix
    double max_cross_axis = 0.1;              ///< plausible |off-diagonal| of the scale matrix
    int max_iterations = 50;                  ///< Gauss-Newton steps
};

/// Full accelerometer calibration from many still orientations (method "ellipsoid"). At rest
/// the sensor reads a_meas = A a_true + o with |a_true| = g, so the poses' mean readings lie on
/// the ellipsoid |T (a - o)| = g with T = A^-1 up to a rotation. From still poses alone only the
/// symmetric part of A is observable: any A' = A R with R a rotation gives the same readings, so
/// the fit takes T symmetric (9 unknowns: o and the 6 entries of T), and the calibrated frame is
/// the sensor's true frame turned by the orthogonal polar factor of A (about the antisymmetric
/// part of the cross-axis terms, a fraction of a degree for the MPU-9250). A diagonal model
/// (six-position) leaves the symmetric cross-axis terms as well.
///
/// The still periods (find_still_segments) are the poses: the six faces, edges and corners of
/// a cube, or any well spread set. The fit is a linear quadric fit on the pose means (scaled by
/// 1/g) for a start, refined by Gauss-Newton on the geometric residuals |T (a_i - o)| - g.
/// Result: offset_mps2 = o, scale = T^-1 (symmetric).
///
/// Quality figures: residual_rms_mps2 (over every sample of the poses, noise included),
/// pose_residual_rms_mps2 and max_pose_residual_mps2 (over the pose means), poses,
/// orientations (distinct), conditioning (reciprocal condition number of the normal matrix)
/// and max_cross_axis_percent (largest |off-diagonal| of the scale matrix).
///
/// Throws CalibrationRefused naming what to redo: no still period (moved all the time), fewer
/// than min_orientations distinct orientations, poses that leave the fit undetermined
/// (conditioning), means that lie on no ellipsoid, a fit that does not converge, a pose off the
/// fit by more than max_pose_residual_mps2, or an implausible scale or cross-axis term.
AccelCalibration calibrate_accel_ellipsoid(std::span<const ImuSample> samples, const AccelEllipsoidParams& params = {});

}  // namespace reckon
