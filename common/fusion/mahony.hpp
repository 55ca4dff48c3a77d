#pragma once

#include "common/fusion/estimator.hpp"

#include <Eigen/Core>

namespace reckon {

/// Mahony's explicit complementary filter (ECF) on SO(3), with the integral term that estimates
/// the gyroscope bias.
///
/// R. Mahony, T. Hamel, J.-M. Pflimlin, "Nonlinear complementary filters on the special
/// orthogonal group", IEEE Transactions on Automatic Control 53(5):1203-1218, 2008 (equations
/// cited in mahony.cpp: the ECF, eq. 32, and its quaternion form, eq. 48).
///
/// Frame: ENU body-to-world. The gravity reference is "up" (0, 0, 1) because the accelerometer
/// reports specific force; the magnetic reference is the measured field rotated into the world,
/// reduced to (0, |h_EN|, h_U) so that magnetic north is +y and the field's dip is taken from the
/// data (no dip parameter, no tilt error from a wrong dip).
struct MahonyParams {
    double kp_rads = 1.0;     ///< k_P: proportional gain [rad/s] (error is a sine, so k_P is a rate)
    double ki_rads2 = 0.3;    ///< k_I: integral gain of the bias estimate [rad/s^2]
    bool use_magnetometer = true;  ///< false: the IMU-only variant (heading from the gyro alone)

    /// The AHRS library's defaults (k_P = 1, k_I = 0.3, the article's) without the magnetometer.
    static MahonyParams imu_only() { return MahonyParams{1.0, 0.3, false}; }
};

class Mahony final : public Estimator {
public:
    explicit Mahony(const MahonyParams& p = {}) noexcept;

    /// Fuses gyro [rad/s], specific force [m/s^2] and, when present and plausible, the field
    /// [uT] (body frame). A missing or implausible field reading makes this sample an IMU update.
    void update(const ImuSample& s, double dt_s) noexcept override;
    Eigen::Quaterniond orientation() const noexcept override;
    /// Also clears the bias estimate.
    void reset(const Eigen::Quaterniond& q0_body_to_enu) noexcept override;
    EstimatorFlags flags() const noexcept override { return flags_; }
    std::string_view name() const noexcept override { return "mahony"; }
    bool uses_magnetometer() const noexcept override { return params_.use_magnetometer; }

    const MahonyParams& params() const noexcept { return params_; }
    /// The integral term b̂: the filter's estimate of the gyro bias, body frame [rad/s].
    Eigen::Vector3d gyro_bias_rads() const noexcept { return {b_[0], b_[1], b_[2]}; }
    /// Off: b̂ stays where it is (k_I acts as 0) until turned on again.
    bool set_gyro_bias_learning(bool learn) noexcept override {
        learn_bias_ = learn;
        return true;
    }

private:
    void initialise_from(const ImuSample& s) noexcept;

    MahonyParams params_;
    double q_[4] = {1.0, 0.0, 0.0, 0.0};  // w, x, y, z: body -> ENU
    double b_[3] = {0.0, 0.0, 0.0};       // b̂ [rad/s]
    bool learn_bias_ = true;
    EstimatorFlags flags_{};
};

}  // namespace reckon
