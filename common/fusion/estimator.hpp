#pragma once

#include "common/fusion/imu_sample.hpp"

#include <Eigen/Geometry>

#include <string_view>

namespace reckon {

/// What the last update did, in the spirit of x-io Fusion's flags.
struct EstimatorFlags {
    bool initialising = true;     ///< no sample has set the attitude yet (no reset, no acc reading)
    bool acc_ignored = false;     ///< last update did not use the accelerometer (zero or non-finite)
    bool mag_ignored = false;     ///< last update did not use the magnetometer (absent or implausible)
    bool input_rejected = false;  ///< last sample had a non-finite gyro/acc value: state left alone
};

/// An attitude and heading reference system: fuses one IMU sample at a time into a body-to-ENU
/// quaternion. Implementations never throw and never allocate in update().
class Estimator {
public:
    virtual ~Estimator() = default;

    /// Fuses sample `s`, which was taken `dt_s` seconds after the previous one. A non-positive or
    /// non-finite `dt_s` skips the gyro propagation but still applies the correction.
    virtual void update(const ImuSample& s, double dt_s) noexcept = 0;

    /// Current estimate: rotates body vectors into ENU (v_enu = q * v_body).
    virtual Eigen::Quaterniond orientation() const noexcept = 0;

    /// Starts again from `q0_body_to_enu`, keeping parameters.
    virtual void reset(const Eigen::Quaterniond& q0_body_to_enu) noexcept = 0;

    virtual EstimatorFlags flags() const noexcept = 0;

    /// Registry name, e.g. "madgwick".
    virtual std::string_view name() const noexcept = 0;

    /// Whether this instance uses the magnetometer (MARG) or ignores it (IMU-only variant).
    virtual bool uses_magnetometer() const noexcept = 0;

    /// Turns the estimator's own gyro-bias learning off or back on, for a caller that estimates
    /// the bias itself (the strapdown pipeline). Returns false when the estimator has none.
    virtual bool set_gyro_bias_learning(bool learn) noexcept {
        (void)learn;
        return false;
    }
};

}  // namespace reckon
