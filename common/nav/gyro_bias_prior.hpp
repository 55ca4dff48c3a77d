#pragma once

#include "common/calib/calibration.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <numbers>
#include <vector>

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

/// The same, given the variance of the rest's mean as a bias estimate directly (per axis, e.g.
/// from rest_mean_variance_rads2()) [rad^2/s^2]: a non-finite one leaves the prior.
Eigen::Vector3d combine_gyro_bias(const Eigen::Vector3d& prior_rads, double prior_sigma_rads,
                                  const Eigen::Vector3d& rest_mean_rads, const Eigen::Vector3d& mean_variance_rads2);

/// Readings per block of a rest whose block means are compared (the same count below which a
/// sample variance says too little about itself to weigh a mean by).
inline constexpr std::size_t kRestBlockSamples = 10;

/// False-alarm probability of the white-noise test of a rest: a true rest is taken for a turning
/// one this rarely (per axis and evaluation).
inline constexpr double kRestWhiteNoiseFalseAlarm = 0.001;

/// Upper `1 - false_alarm` quantile of the chi-square distribution with `dof` degrees of freedom
/// (Wilson-Hilferty; within 3 % of the exact quantile from 1 degree of freedom on, at 0.001).
double chi_square_quantile_upper(std::size_t dof, double false_alarm = kRestWhiteNoiseFalseAlarm);

/// Variance of a rest's gyro mean as an estimate of the bias, per axis [rad^2/s^2]. A real rest
/// reads a constant bias plus white noise: the means of its consecutive blocks of
/// `block_samples` then scatter with variance sigma^2 / block_samples, sigma^2 the readings'
/// variance, and (blocks - 1) s_b^2 / (sigma^2 / block_samples) is chi-square with blocks - 1
/// degrees of freedom. While it is below the 1 - kRestWhiteNoiseFalseAlarm quantile the rest is
/// taken for one: sigma^2 / samples, the white-noise figure. Above it the rate wandered (a foot
/// creeping into its first step, a hand-held start): part of the mean is a turn, of the size the
/// block means wander by, which no averaging removes: on every axis (a rest is the whole
/// sensor's) the largest axis s_b^2 + sigma^2 / samples. Fewer than two
/// blocks cannot be tested: the white-noise figure.
Eigen::Vector3d rest_mean_variance_rads2(const Eigen::Vector3d& sample_variance_rads2, std::size_t samples,
                                         const Eigen::Vector3d& block_mean_variance_rads2, std::size_t blocks,
                                         std::size_t block_samples = kRestBlockSamples);

/// The means of consecutive blocks of kRestBlockSamples gyro readings over a rest, per axis:
/// how many, and their sample variance (Welford), with the newest `keep_last_blocks` kept so
/// that the blocks holding the last readings can be taken out again (the start of a push the
/// detector saw late). Sized at construction; add() does not allocate.
class RestBlockMeans {
public:
    explicit RestBlockMeans(std::size_t keep_last_blocks = 0);
    void add(const Eigen::Vector3d& reading) noexcept;
    std::size_t blocks() const noexcept { return blocks_; }
    /// Sample variance of the block means (0 below two blocks).
    Eigen::Vector3d variance() const noexcept;
    /// Blocks and their variance without every block that holds one of the newest `samples`
    /// readings (as far as they are kept; the oldest kept block is the limit).
    std::size_t blocks_without_last(std::size_t samples, Eigen::Vector3d& variance_out) const noexcept;

private:
    Eigen::Vector3d block_sum_{0, 0, 0};
    std::size_t in_block_ = 0;  ///< readings in the block being filled
    std::size_t blocks_ = 0;
    Eigen::Vector3d mean_{0, 0, 0};
    Eigen::Vector3d m2_{0, 0, 0};
    std::vector<Eigen::Vector3d> last_;  ///< ring of the newest block means
    std::size_t last_head_ = 0;          ///< where the next block mean goes
};

}  // namespace reckon
