#include "common/nav/gyro_bias_prior.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace reckon {

double calibrated_gyro_bias_sigma_rads(double calibration_uncertainty_rads, double since_s,
                                       double random_walk_rads_per_s_sqrt_s) {
    const double u = std::isfinite(calibration_uncertainty_rads) && calibration_uncertainty_rads > 0.0
                         ? calibration_uncertainty_rads
                         : 0.0;
    const double t = std::isfinite(since_s) && since_s > 0.0 ? since_s : 0.0;
    const double q = std::isfinite(random_walk_rads_per_s_sqrt_s) ? std::abs(random_walk_rads_per_s_sqrt_s) : 0.0;
    return std::sqrt(u * u + q * q * t);
}

double gyro_bias_prior_sigma_rads(const Calibration& calibration) {
    if (!calibration.gyro) return std::numeric_limits<double>::infinity();
    const auto& quality = calibration.gyro->fit.quality;
    const auto u = quality.find("bias_uncertainty_rads");
    return calibrated_gyro_bias_sigma_rads(u == quality.end() ? 0.0 : u->second);
}

Eigen::Vector3d combine_gyro_bias(const Eigen::Vector3d& prior_rads, double prior_sigma_rads,
                                  const Eigen::Vector3d& rest_mean_rads, const Eigen::Vector3d& rest_variance_rads2,
                                  std::size_t rest_samples) {
    if (rest_samples == 0) return prior_rads;
    return combine_gyro_bias(prior_rads, prior_sigma_rads, rest_mean_rads,
                             rest_variance_rads2 / static_cast<double>(rest_samples));
}

Eigen::Vector3d combine_gyro_bias(const Eigen::Vector3d& prior_rads, double prior_sigma_rads,
                                  const Eigen::Vector3d& rest_mean_rads, const Eigen::Vector3d& mean_variance_rads2) {
    if (!std::isfinite(prior_sigma_rads)) return rest_mean_rads;
    const double prior_var = prior_sigma_rads * prior_sigma_rads;
    Eigen::Vector3d bias;
    for (int i = 0; i < 3; ++i) {
        const double rest_var = mean_variance_rads2[i];
        if (!std::isfinite(rest_var)) {
            bias[i] = prior_rads[i];
            continue;
        }
        // w = (1/rest_var) / (1/rest_var + 1/prior_var), written so that either variance may be 0.
        const double denom = prior_var + rest_var;
        const double w = denom > 0.0 ? prior_var / denom : 1.0;
        bias[i] = prior_rads[i] + w * (rest_mean_rads[i] - prior_rads[i]);
    }
    return bias;
}

double chi_square_quantile_upper(std::size_t dof, double false_alarm) {
    if (dof == 0) return 0.0;
    // The standard normal's upper quantile by the Abramowitz-Stegun 26.2.23 approximation.
    const double p = std::clamp(false_alarm, 1e-12, 0.5);
    const double t = std::sqrt(-2.0 * std::log(p));
    const double z = t - (2.515517 + 0.802853 * t + 0.010328 * t * t) /
                             (1.0 + 1.432788 * t + 0.189269 * t * t + 0.001308 * t * t * t);
    const double k = static_cast<double>(dof);
    const double c = 2.0 / (9.0 * k);
    const double r = 1.0 - c + z * std::sqrt(c);
    return k * r * r * r;
}

Eigen::Vector3d rest_mean_variance_rads2(const Eigen::Vector3d& sample_variance_rads2, std::size_t samples,
                                         const Eigen::Vector3d& block_mean_variance_rads2, std::size_t blocks,
                                         std::size_t block_samples) {
    if (samples == 0) return Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    const Eigen::Vector3d white = sample_variance_rads2 / static_cast<double>(samples);
    if (blocks < 2 || block_samples == 0) return white;
    const double limit = chi_square_quantile_upper(blocks - 1);
    // A rest is a rest of the whole sensor: a turn shows on whichever axes it projects onto, and
    // a nearly steady turn about one axis may not show there at all. So if any axis refutes the
    // rest, every axis's mean carries an unknown turn of the largest wander seen.
    double wander = 0.0;
    bool refuted = false;
    for (int i = 0; i < 3; ++i) {
        const double expected = sample_variance_rads2[i] / static_cast<double>(block_samples);
        const double scatter = block_mean_variance_rads2[i];
        if (!std::isfinite(scatter) || !std::isfinite(expected)) continue;
        wander = std::max(wander, scatter);
        // scatter > limit * expected / (blocks - 1), written so that expected may be 0.
        if (scatter * static_cast<double>(blocks - 1) > limit * expected) refuted = true;
    }
    return refuted ? Eigen::Vector3d(white.array() + wander) : white;
}

RestBlockMeans::RestBlockMeans(std::size_t keep_last_blocks) : last_(keep_last_blocks) {}

void RestBlockMeans::add(const Eigen::Vector3d& reading) noexcept {
    block_sum_ += reading;
    if (++in_block_ < kRestBlockSamples) return;
    const Eigen::Vector3d x = block_sum_ / static_cast<double>(kRestBlockSamples);
    block_sum_.setZero();
    in_block_ = 0;
    ++blocks_;
    const Eigen::Vector3d delta = x - mean_;
    mean_ += delta / static_cast<double>(blocks_);
    m2_ += delta.cwiseProduct(x - mean_);
    if (!last_.empty()) {
        last_[last_head_] = x;
        last_head_ = (last_head_ + 1) % last_.size();
    }
}

Eigen::Vector3d RestBlockMeans::variance() const noexcept {
    return blocks_ < 2 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(m2_ / static_cast<double>(blocks_ - 1));
}

std::size_t RestBlockMeans::blocks_without_last(std::size_t samples, Eigen::Vector3d& variance_out) const noexcept {
    // The newest `samples` readings fill the open block first, then whole blocks back.
    const std::size_t in_closed = samples > in_block_ ? samples - in_block_ : 0;
    std::size_t drop = (in_closed + kRestBlockSamples - 1) / kRestBlockSamples;
    drop = std::min({drop, blocks_, last_.size()});
    std::size_t n = blocks_;
    Eigen::Vector3d mean = mean_, m2 = m2_;
    for (std::size_t j = 0; j < drop; ++j) {
        // Welford backwards: take the newest remaining block mean out.
        const Eigen::Vector3d& x = last_[(last_head_ + last_.size() - 1 - j) % last_.size()];
        if (n == 1) {
            mean.setZero();
            m2.setZero();
        } else {
            const Eigen::Vector3d before = (mean * static_cast<double>(n) - x) / static_cast<double>(n - 1);
            m2 -= (x - before).cwiseProduct(x - mean);
            mean = before;
        }
        --n;
    }
    variance_out = n < 2 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(m2.cwiseMax(0.0) / static_cast<double>(n - 1));
    return n;
}

}  // namespace reckon
