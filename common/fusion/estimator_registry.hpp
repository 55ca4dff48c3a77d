#pragma once

#include "common/fusion/estimator.hpp"

#include <map>
#include <memory>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace reckon {

/// How an algorithm uses a sensor.
enum class SensorUse { none, optional, required };

/// One tunable parameter, as `--param key=value` and `fuse --list` show it.
struct ParamSpec {
    std::string_view key;          ///< e.g. "gain"
    std::string_view unit;         ///< e.g. "rad/s", "s", "deg", "1" (dimensionless)
    double default_marg = 0.0;     ///< default with the magnetometer (the reference library's)
    double default_imu = 0.0;      ///< default of the IMU-only variant
    double min_value = 0.0;        ///< accepted range, inclusive
    double max_value = 0.0;
    std::string_view description;
};

/// Every parameter of an algorithm, filled with defaults and then the user's overrides.
using ParamValues = std::map<std::string, double, std::less<>>;

/// What the registry knows of one algorithm.
struct EstimatorInfo {
    std::string_view name;      ///< registry name: "madgwick", "angular-rate", ...
    std::string_view citation;  ///< the paper its header cites
    bool recursive = true;      ///< false: a static estimator (acc + mag of each sample alone)
    SensorUse gyro = SensorUse::required;
    SensorUse magnetometer = SensorUse::optional;
    std::span<const ParamSpec> params;
    /// Builds an instance; `values` holds every key of `params`, already range-checked.
    std::unique_ptr<Estimator> (*make)(const ParamValues& values, bool use_magnetometer) = nullptr;

    /// Whether an IMU-only (no magnetometer) variant exists.
    bool has_imu_variant() const noexcept { return magnetometer != SensorUse::required; }
};

/// All algorithms, in registry-name order.
std::span<const EstimatorInfo> estimator_registry() noexcept;

/// The entry called `name`, or nullptr.
const EstimatorInfo* find_estimator(std::string_view name) noexcept;

/// Defaults of `info` for the variant, overridden by `overrides`. Throws std::invalid_argument
/// naming the key for an unknown key or a value out of range.
ParamValues resolve_params(const EstimatorInfo& info, bool use_magnetometer, const ParamValues& overrides);

/// Builds `name` (with `overrides`); throws std::invalid_argument naming the problem for an
/// unknown name, a parameter error, or `use_magnetometer = false` on an algorithm that needs it.
std::unique_ptr<Estimator> build_estimator(std::string_view name, bool use_magnetometer = true,
                                           const ParamValues& overrides = {});

}  // namespace reckon
