#include "common/nav/gyro_bias_from_rests.hpp"

#include "common/nav/gait_zero_velocity_detector.hpp"
#include "common/nav/gravity.hpp"
#include "common/nav/rest_batch_mean_variance.hpp"
#include "common/nav/zero_velocity_detector.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

namespace reckon {

std::optional<RestGyroBias> edge_rest_gyro_bias(const std::vector<ImuSample>& samples, const NavigatorParams& p,
                                                bool from_end) {
    if (samples.empty() || !(p.sample_rate_hz > 0.0)) return std::nullopt;
    std::unique_ptr<StanceDetector> detector;
    double window_s = p.zero_velocity.window_s;
    if (p.gait_zero_velocity) {
        detector = std::make_unique<GaitZeroVelocityDetector>(*p.gait_zero_velocity, p.sample_rate_hz);
        window_s = p.gait_zero_velocity->window_s;
    } else {
        detector = std::make_unique<ZeroVelocityDetector>(p.zero_velocity, p.sample_rate_hz);
    }
    // The samples nearest the motion that may already hold it: the detector sees a start (or,
    // backwards, a stop) up to a window late, and the Navigator's own confirmed rest leaves out
    // its delay line (the aiding delay, raised to the onset look-back) for the same reason.
    double edge_s = std::max(window_s, p.aiding_delay_s);
    if (p.onset_lookback) edge_s = std::max(edge_s, p.onset_lookback_s);
    const auto edge = static_cast<std::size_t>(std::max(1.0, std::round(edge_s * p.sample_rate_hz)));

    // Find the rest: the indices (in scan order) of its finite samples until the first motion.
    std::vector<std::size_t> rest;
    Eigen::Vector3d mean{0, 0, 0};
    // Local gravity as the accelerometer reads it at this rest (its scale error included): the
    // mean specific-force norm so far. Standard gravity would call the rest of an accelerometer
    // 2 % off scale (the MPU-9250 allows 3 %) moving at the first verdict.
    double gravity = 0.0;
    bool moved = false;
    for (std::size_t k = 0; k < samples.size(); ++k) {
        const std::size_t i = from_end ? samples.size() - 1 - k : k;
        const ImuSample& raw = samples[i];
        if (!raw.gyro_rads.allFinite() || !raw.acc_mps2.allFinite()) continue;
        rest.push_back(i);
        mean += (raw.gyro_rads - mean) / static_cast<double>(rest.size());
        gravity += (raw.acc_mps2.norm() - gravity) / static_cast<double>(rest.size());
        ImuSample s = raw;
        s.gyro_rads = raw.gyro_rads - mean;  // as the Navigator feeds its detector in the starting rest
        const bool still = detector->update(s, gravity > 0.0 ? gravity : kStandardGravity_mps2);
        if (detector->ready() && !still) {
            moved = true;
            rest.pop_back();
            break;
        }
    }
    if (moved) rest.resize(rest.size() > edge ? rest.size() - edge : 0);
    if (rest.size() < 2 * kRestBlockSamples) return std::nullopt;

    // In time order, so that the blocks are consecutive readings either way.
    if (from_end) std::reverse(rest.begin(), rest.end());
    RestBlockMeans blocks;
    std::vector<Eigen::Vector3d> readings;
    readings.reserve(rest.size());
    Eigen::Vector3d m{0, 0, 0};
    Eigen::Vector3d m2{0, 0, 0};
    std::size_t n = 0;
    for (const std::size_t i : rest) {
        const Eigen::Vector3d& g = samples[i].gyro_rads;
        ++n;
        const Eigen::Vector3d delta = g - m;
        m += delta / static_cast<double>(n);
        m2 += delta.cwiseProduct(g - m);
        blocks.add(g);
        readings.push_back(g);
    }
    if (!m.allFinite() || m.norm() > p.max_initial_gyro_bias_rads) return std::nullopt;
    const Eigen::Vector3d variance = m2 / static_cast<double>(n - 1);
    RestGyroBias r;
    r.start_t_s = samples[rest.front()].t_s;
    r.end_t_s = samples[rest.back()].t_s;
    r.samples = n;
    r.mean_rads = m;
    // How well the mean knows the bias, from the rest's own batch means: a real IMU's still
    // readings are correlated (its filter, a standing foot's sway), which the white-noise test
    // below cannot allow for; it refutes real rests and would weigh a 13 s rest like a 0.3 s one.
    r.mean_variance_rads2 = rest_batch_mean_variance_rads2(readings);
    // The white-noise test still says whether the rest read nothing but bias and white noise,
    // which is what lets two rests' disagreement stand for drift.
    const Eigen::Vector3d white_test = rest_mean_variance_rads2(variance, n, blocks.variance(), blocks.blocks());
    r.white = (white_test - variance / static_cast<double>(n)).cwiseAbs().maxCoeff() == 0.0;
    if (!r.mean_variance_rads2.allFinite()) return std::nullopt;
    return r;
}

GyroBiasFromRests::GyroBiasFromRests(std::vector<RestGyroBias> rests, double prior_sigma_rads,
                                     double random_walk_rads_per_s_sqrt_s)
    : rests_(std::move(rests)) {
    if (std::isfinite(prior_sigma_rads)) prior_variance_ = std::max(0.0, prior_sigma_rads * prior_sigma_rads);
    if (std::isfinite(random_walk_rads_per_s_sqrt_s)) {
        walk_variance_per_s_.setConstant(random_walk_rads_per_s_sqrt_s * random_walk_rads_per_s_sqrt_s);
    }
    std::sort(rests_.begin(), rests_.end(),
              [](const RestGyroBias& a, const RestGyroBias& b) { return a.start_t_s < b.start_t_s; });
    for (std::size_t i = 1; i < rests_.size(); ++i) {
        const RestGyroBias& a = rests_[i - 1];
        const RestGyroBias& b = rests_[i];
        const double gap_s = b.start_t_s - a.end_t_s;
        if (!a.white || !b.white || !(gap_s > 0.0)) continue;
        for (int axis = 0; axis < 3; ++axis) {
            const double d = b.mean_rads[axis] - a.mean_rads[axis];
            const double drift = (d * d - a.mean_variance_rads2[axis] - b.mean_variance_rads2[axis]) / gap_s;
            if (std::isfinite(drift)) walk_variance_per_s_[axis] = std::max(walk_variance_per_s_[axis], drift);
        }
    }
}

Eigen::Vector3d GyroBiasFromRests::at(double t_s) const noexcept {
    Eigen::Vector3d bias{0, 0, 0};
    for (int axis = 0; axis < 3; ++axis) {
        // Inverse-variance weights; a zero variance (a rest that knows the bias exactly, or a
        // zero prior) wins outright.
        double weight_sum = 0.0;
        double weighted = 0.0;
        bool exact = false;
        const auto add = [&](double value, double variance) {
            if (exact || !std::isfinite(variance)) return;
            if (variance <= 0.0) {
                exact = true;
                weighted = value;
                weight_sum = 1.0;
                return;
            }
            weighted += value / variance;
            weight_sum += 1.0 / variance;
        };
        for (const RestGyroBias& r : rests_) {
            const double away_s = t_s < r.start_t_s ? r.start_t_s - t_s : (t_s > r.end_t_s ? t_s - r.end_t_s : 0.0);
            add(r.mean_rads[axis], r.mean_variance_rads2[axis] + walk_variance_per_s_[axis] * away_s);
        }
        add(0.0, prior_variance_);
        bias[axis] = weight_sum > 0.0 ? weighted / weight_sum : 0.0;
    }
    return bias;
}

std::optional<GyroBiasFromRests> gyro_bias_from_rests(const std::vector<ImuSample>& samples, const NavigatorParams& p,
                                                      double prior_sigma_rads) {
    std::vector<RestGyroBias> rests;
    const std::optional<RestGyroBias> leading = edge_rest_gyro_bias(samples, p, false);
    if (leading) rests.push_back(*leading);
    const std::optional<RestGyroBias> trailing = edge_rest_gyro_bias(samples, p, true);
    // A recording still throughout is one rest, found from both ends.
    if (trailing && !(leading && trailing->start_t_s <= leading->end_t_s)) rests.push_back(*trailing);
    if (rests.empty()) return std::nullopt;
    return GyroBiasFromRests(std::move(rests), prior_sigma_rads);
}

}  // namespace reckon
