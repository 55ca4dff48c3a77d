#include "common/nav/gyro_bias_prior.hpp"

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
    if (!std::isfinite(prior_sigma_rads)) return rest_mean_rads;
    const double prior_var = prior_sigma_rads * prior_sigma_rads;
    Eigen::Vector3d bias;
    for (int i = 0; i < 3; ++i) {
        const double rest_var = rest_variance_rads2[i] / static_cast<double>(rest_samples);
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

}  // namespace reckon
