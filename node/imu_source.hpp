#pragma once

#include "common/fusion/imu_sample.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <system_error>

namespace reckon::node {

/// Where the node's samples come from: the MPU-9250 driver, over the real chip or its emulator.
class ImuSource {
public:
    virtual ~ImuSource() = default;
    /// Waits for the next sample (at most a few sample periods) and reads it. An error means no
    /// sample: the caller counts it and never uses `out`.
    virtual std::error_code read(ImuSample& out) = 0;
    /// "MPU-9250 (WHO_AM_I 0x71) at 0x68 on /dev/i2c-1; AK8963 ..."
    virtual std::string describe() const = 0;
    /// The driver's counters and last error, for /api/status.
    virtual nlohmann::json status() const = 0;
};

}  // namespace reckon::node
