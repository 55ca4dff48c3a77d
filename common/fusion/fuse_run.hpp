#pragma once

#include "common/fusion/estimator.hpp"
#include "common/fusion/mag_rejection.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <vector>

namespace reckon {

/// Runs `estimator` over `samples` and returns one orientation per sample. Each step uses the
/// difference of the sample times (0 for a repeated time), or 1/`fixed_rate_hz` when given. The
/// first sample's step is 0: the estimator initialises from it (or from `q0` when given).
std::vector<Eigen::Quaterniond> run_estimator(Estimator& estimator, const std::vector<ImuSample>& samples,
                                              std::optional<double> fixed_rate_hz = std::nullopt,
                                              std::optional<Eigen::Quaterniond> q0 = std::nullopt);

/// run_estimator's orientations with, per sample, whether the update rejected a magnetometer
/// reading (mag_rejected(), 1 or 0), and the totals of a MagRejectionTracker over the run.
struct DiagnosedRun {
    std::vector<Eigen::Quaterniond> orientations;
    std::vector<std::uint8_t> mag_rejected;  ///< one per sample: 1 rejected, 0 otherwise
    MagRejectionTracker totals;
};

/// run_estimator (same steps, same orientations) that also records mag_rejected() per sample.
DiagnosedRun run_estimator_diagnosed(Estimator& estimator, const std::vector<ImuSample>& samples,
                                     std::optional<double> fixed_rate_hz = std::nullopt,
                                     std::optional<Eigen::Quaterniond> q0 = std::nullopt);

}  // namespace reckon
