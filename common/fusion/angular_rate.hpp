#pragma once

#include "common/fusion/estimator.hpp"

namespace reckon {

/// Attitude from the gyroscope alone: the strapdown attitude update q_k = q_{k-1} ⊗ exp(ω Δt / 2)
/// with the exact exponential map over each step (the Python AHRS library's default 'closed'
/// method), no accelerometer and no magnetometer. It drifts with the gyro bias and is the
/// baseline that every aided filter must beat.
///
/// J. Wertz (ed.), "Spacecraft Attitude Determination and Control", Reidel, 1978, §17.1
/// (quaternion kinematics q̇ = ½ q ⊗ ω); J. Solà, "Quaternion kinematics for the error-state
/// Kalman filter", arXiv:1711.02508, 2017, eq. 214 (zeroth-order integration, exact for a rate
/// that is constant over the step).
///
/// Its start: the attitude of the first sample with a usable accelerometer (the tilt, and the
/// heading of the magnetometer's horizontal part when the sample has a plausible reading:
/// orientation_from_acc_mag, exact at any attitude), unless reset() gave one. The gyro alone
/// cannot know where it starts; the identity would be off by the whole attitude (159 deg on a
/// sequence that does not start level and north). Samples before that one integrate from the
/// identity and leave flags().initialising set.
struct AngularRateParams {
    bool start_from_magnetometer = true;  ///< false: the start is the tilt with yaw 0
};

class AngularRate final : public Estimator {
public:
    explicit AngularRate(const AngularRateParams& p = {}) noexcept;

    /// Integrates `s.gyro_rads` [rad/s, body] over `dt_s` [s]. The accelerometer and magnetometer
    /// are read for the start only (flags().acc_ignored and mag_ignored are set on every later
    /// sample), and a non-finite accelerometer marks the sample as rejected, as for every estimator.
    void update(const ImuSample& s, double dt_s) noexcept override;
    Eigen::Quaterniond orientation() const noexcept override { return q_; }
    void reset(const Eigen::Quaterniond& q0_body_to_enu) noexcept override;
    EstimatorFlags flags() const noexcept override { return flags_; }
    std::string_view name() const noexcept override { return "angular-rate"; }
    bool uses_magnetometer() const noexcept override { return false; }

private:
    AngularRateParams params_;
    // Until the first usable accelerometer sample (or reset()) the integration runs from identity.
    Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
    EstimatorFlags flags_{};
};

}  // namespace reckon
