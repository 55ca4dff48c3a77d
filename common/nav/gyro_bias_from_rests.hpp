#pragma once

#include "common/fusion/imu_sample.hpp"
#include "common/nav/gyro_bias_prior.hpp"
#include "common/nav/navigator.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace reckon {

/// What one rest of a recording says about the gyro bias (sensor frame, as read).
struct RestGyroBias {
    double start_t_s = 0.0;
    double end_t_s = 0.0;
    std::size_t samples = 0;
    Eigen::Vector3d mean_rads{0, 0, 0};
    /// Variance of the mean as an estimate of the bias, per axis, from the rest's batch means
    /// (rest_batch_mean_variance_rads2(): s_B^2 / B for a stationary rest, up to its wander s_B^2
    /// for one whose batch means trend) [rad^2/s^2].
    Eigen::Vector3d mean_variance_rads2{0, 0, 0};
    /// Whether the block means scattered as white noise does (rest_mean_variance_rads2()'s test
    /// passed): only then does a disagreement with another such rest stand for drift.
    bool white = true;
};

/// The rest a recording starts in (`from_end` false) or ends in (true), found as the Navigator
/// finds its starting rest: the profile's stance detector (`p`), fed the gyro less the rest's
/// mean so far, until its first verdict of motion; the detector's window or the aiding delay,
/// whichever is longer, nearest the motion is left out (it may hold the motion's first or last
/// samples). Scanned backwards for the end: a rest is a rest either way in time. Nothing when
/// the rest is shorter than two blocks of kRestBlockSamples after that, or its mean exceeds
/// `p.max_initial_gyro_bias_rads` (not a rest). Non-finite samples are skipped.
std::optional<RestGyroBias> edge_rest_gyro_bias(const std::vector<ImuSample>& samples, const NavigatorParams& p,
                                                bool from_end);

/// The gyro bias over a recording from the rests the offline tool can see: the leading and the
/// trailing one (edge_rest_gyro_bias). The bias is taken for a random walk of variance q per
/// second, each rest for a measurement of it with its mean's variance; with a diffuse prior,
/// the bias at time t is then the mean of the rests weighed by 1 / (variance + q |t - rest|),
/// |t - rest| the time to the rest's nearest end (a random walk's increments on either side of t
/// are independent). So between two rests that know the bias well relative to its walk, it is
/// interpolated in time (the Brownian bridge: a straight line); a rest that knows it poorly
/// (short, or whose batch means trend) counts by how little it knows; inside a rest its
/// own mean dominates. q is the sensor's bias instability (`random_walk_rads_per_s_sqrt_s`
/// squared), unless two rests that both pass the still test disagree by more than their own
/// variances allow: a clean rest reads bias and white noise only, so what is left of their
/// difference is drift, and q becomes its maximum-likelihood value (d^2 - v1 - v2) / dt (per
/// axis). A refuted rest's disagreement is no evidence of drift (its mean holds a turn of
/// unknown size) and leaves q alone. A finite `prior_sigma_rads` (calibrated samples: zero
/// residual bias) is one more measurement, of 0, at every time.
class GyroBiasFromRests {
public:
    GyroBiasFromRests(std::vector<RestGyroBias> rests, double prior_sigma_rads,
                      double random_walk_rads_per_s_sqrt_s = kGyroBiasRandomWalk_rads_per_s_sqrt_s);

    /// The bias at time `t_s` (sensor frame) [rad/s].
    Eigen::Vector3d at(double t_s) const noexcept;
    const std::vector<RestGyroBias>& rests() const noexcept { return rests_; }

private:
    std::vector<RestGyroBias> rests_;
    double prior_variance_ = std::numeric_limits<double>::infinity();
    Eigen::Vector3d walk_variance_per_s_{0, 0, 0};  ///< q per axis [rad^2/s^3]
};

/// The rests of `samples` (leading, and trailing where it is another rest) that are valid, as a
/// bias over the recording; nothing if none is (the Navigator's own starting rest then stays
/// in charge).
std::optional<GyroBiasFromRests> gyro_bias_from_rests(
    const std::vector<ImuSample>& samples, const NavigatorParams& p,
    double prior_sigma_rads = std::numeric_limits<double>::infinity());

}  // namespace reckon
