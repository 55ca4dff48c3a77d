#pragma once

#include "common/calib/calibration.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <numbers>

namespace reckon {

/// The MPU-9250 datasheet gives no in-run bias stability; Allan-variance studies of MEMS gyros of
/// its class find a bias random walk of about 0.0005 deg/s/sqrt(s) (the simulator's figure).
inline constexpr double kGyroBiasRandomWalk_rads_per_s_sqrt_s = 0.0005 * std::numbers::pi / 180.0;

/// Time from a gyro calibration to the start of navigation that the default prior allows for: a
/// still calibration at power-on followed by a session of a few minutes [s].
inline constexpr double kTypicalTimeSinceGyroCalibration_s = 120.0;

/// One sigma per axis of the gyro bias left after a still-mean calibration, `since_s` later: the
/// calibration's own uncertainty (its "bias_uncertainty_rads" figure, the still period's gyro
/// spread / sqrt(samples)) and the random walk since, added in quadrature [rad/s]. A
/// non-finite or negative uncertainty counts as 0 (the drift alone remains).
double calibrated_gyro_bias_sigma_rads(double calibration_uncertainty_rads,
                                       double since_s = kTypicalTimeSinceGyroCalibration_s,
                                       double random_walk_rads_per_s_sqrt_s = kGyroBiasRandomWalk_rads_per_s_sqrt_s);

/// The residual-bias sigma a pipeline should be given for samples that `calibration` was
/// applied to: calibrated_gyro_bias_sigma_rads() of its gyro part's "bias_uncertainty_rads"
/// figure (0 if the fit has none); infinity without a gyro part (raw samples).
double gyro_bias_prior_sigma_rads(const Calibration& calibration);

/// The gyro bias from a rest, given a prior: per axis, the rest's mean weighed against
/// `prior_rads` by inverse variance, the rest's variance being `rest_variance_rads2` (of one
/// sample) / `rest_samples`. With an infinite prior sigma the rest's mean alone; with no rest
/// samples, or an infinite rest variance, the prior alone. A zero rest variance (a quantised
/// reading that never changed) is taken at face value: the rest's mean.
Eigen::Vector3d combine_gyro_bias(const Eigen::Vector3d& prior_rads, double prior_sigma_rads,
                                  const Eigen::Vector3d& rest_mean_rads, const Eigen::Vector3d& rest_variance_rads2,
                                  std::size_t rest_samples);

}  // namespace reckon
