#pragma once

#include "common/nav/nav_pipeline.hpp"
#include "common/nav/navigator.hpp"

#include <Eigen/Geometry>

#include <limits>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

namespace reckon {

/// What the IMU is fixed to; it chooses the strapdown pipeline's constraints and detector.
enum class Vehicle {
    board,  ///< skateboard, scooter: ground-vehicle constraint on
    foot,   ///< foot-mounted IMU: a zero-velocity update at every stance (pedestrian dead reckoning)
    free,   ///< hand-held, a diver's housing: no motion constraint
};

std::optional<Vehicle> parse_vehicle(std::string_view name);
std::string_view vehicle_name(Vehicle v);

/// The strapdown pipeline's parameters for a vehicle at a sample rate.
NavigatorParams strapdown_params(Vehicle v, double sample_rate_hz);

/// The estimator the node and `navigate` use when none is named, by measured position error
/// through the strapdown pipeline (docs/orientation.md, "Choosing the default estimator"): on a
/// board with its magnetometer, `tilt` (a board stops often, the pipeline carries the attitude by
/// the gyro between stops and aids it only at rest, and at rest a single-sample attitude from
/// gravity and the field is exact where a recursive filter is still settling); otherwise
/// kDefaultEstimator (`madgwick`), which needs no magnetometer and smooths continuous motion (a
/// foot between stances, a diver who never stops).
std::string_view default_estimator_for(Vehicle v, bool use_magnetometer) noexcept;

/// "thesis" or "strapdown" (the default); nullptr for another name. `gyro_bias_prior_sigma_rads`
/// is finite when the samples arrive gyro-calibrated: the residual bias's sigma
/// (NavigatorParams::gyro_bias_prior_sigma_rads, calibrated_gyro_bias_sigma_rads()); the thesis
/// pipeline takes no bias at rest and ignores it.
std::unique_ptr<NavPipeline> make_pipeline(std::string_view nav, std::unique_ptr<Estimator> estimator, Vehicle v,
                                           double sample_rate_hz,
                                           const Eigen::Quaterniond& mounting = Eigen::Quaterniond::Identity(),
                                           double gyro_bias_prior_sigma_rads = std::numeric_limits<double>::infinity());

/// Where the offline `navigate` takes the gyro bias from (`--bias-from`).
enum class GyroBiasSource {
    start,  ///< the rest the recording starts in, as the live node does (the Navigator's own)
    rests,  ///< every rest the whole recording shows: its leading and trailing one (gyro_bias_from_rests())
};

std::optional<GyroBiasSource> parse_gyro_bias_source(std::string_view name);

/// `navigate`'s default: `rests` for the foot (a walk may start with the foot already creeping
/// into its first step, which no test of the starting rest alone can tell from bias, and ends
/// standing), `start` otherwise (docs/notes-foot.md, "Gyro bias from every rest", measures both on the board).
GyroBiasSource default_gyro_bias_source(Vehicle v) noexcept;

/// Offline: the recording navigated with the gyro bias from `source`. For `rests` with the
/// strapdown pipeline and a valid rest, each sample has the bias at its time taken off and the
/// Navigator learns none from its starting rest (stops still refine it where the profile
/// does); otherwise (no valid rest, the thesis pipeline, `start`) exactly make_pipeline() and
/// navigate_recording(). The other arguments as make_pipeline's; `sample_rate_hz` the rate the
/// pipeline is built for when the caller knows it (a simulated run), else estimate_rate_hz().
std::vector<NavState> navigate_offline(std::string_view nav, std::unique_ptr<Estimator> estimator, Vehicle v,
                                       std::vector<ImuSample> samples, GyroBiasSource source,
                                       const Eigen::Quaterniond& mounting = Eigen::Quaterniond::Identity(),
                                       double gyro_bias_prior_sigma_rads = std::numeric_limits<double>::infinity(),
                                       std::optional<double> sample_rate_hz = std::nullopt);

/// Median rate of a recording from its time stamps [Hz] (robust to jitter and repeated times).
double estimate_rate_hz(const std::vector<ImuSample>& samples);

/// Runs a pipeline over a recording, each step with its own dt, and returns one state per
/// sample with every retroactive segment correction applied to the stored track.
std::vector<NavState> navigate_recording(NavPipeline& pipeline, const std::vector<ImuSample>& samples);

}  // namespace reckon
