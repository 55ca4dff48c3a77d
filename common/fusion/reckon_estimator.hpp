#pragma once

#include "common/fusion/butterworth.hpp"
#include "common/fusion/estimator.hpp"
#include "common/fusion/gyro_bias_filter.hpp"
#include "common/fusion/mag_delay_estimator.hpp"
#include "common/fusion/mag_disturbance_detector.hpp"
#include "common/fusion/rest_detector.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace reckon {

/// Reckon's own orientation estimator, designed after VQF:
///
/// D. Laidig, T. Seel, "VQF: Highly accurate IMU orientation estimation with bias estimation and
/// magnetic disturbance rejection", Information Fusion 91 (2023) 187-204 (arXiv:2203.17024).
///
/// The orientation is split into three factors, q = q_z(delta) ⊗ q_acc ⊗ q_gyro: q_gyro is the
/// strapdown integral of the bias-corrected gyro (body to an almost-inertial frame I); q_acc is the
/// inclination correction (I to an earth frame with an arbitrary heading), which turns the
/// specific force, rotated into I and low-passed there, onto the vertical; delta is the heading
/// offset, a first-order filter of the magnetometer's heading. The gyro bias is a Kalman filter
/// fed at rest (rest detection) and in motion (by the inclination correction). The magnetometer
/// is rejected while its norm or dip leaves a learnt reference. See docs/reckon-estimator.md.
struct ReckonParams {
    double tau_acc_s = 3.0;  ///< time constant of the accelerometer low-pass (inclination correction) [s]
    double tau_mag_s = 9.0;  ///< time constant of the heading correction [s]
    bool use_magnetometer = true;  ///< false: the IMU-only variant (no heading correction)

    bool rest_bias_estimation = true;        ///< estimate the gyro bias while at rest
    bool motion_bias_estimation = true;      ///< estimate the gyro bias from the inclination correction
    bool mag_disturbance_rejection = true;   ///< reject the magnetometer while it is disturbed

    bool mag_delay_estimation = true;        ///< estimate the magnetometer's delay (else use mag_delay.prior_s)

    double bias_sigma_init_rads = 0.0087266463;    ///< 0.5 deg/s: prior std of the bias [rad/s]
    double bias_forgetting_time_s = 100.0;         ///< the bias random-walks by bias_sigma_drift in this time [s]
    /// 0.1 deg/s: how far the true bias wanders in bias_forgetting_time_s (VQF's process noise;
    /// a MEMS gyro at a steady temperature drifts far less than its turn-on uncertainty) [rad/s]
    double bias_sigma_drift_rads = 0.0017453293;
    double bias_clip_rads = 0.034906585;           ///< 2 deg/s: largest bias estimate per axis [rad/s]
    /// 0.1 deg/s: std the motion-only bias estimate settles at under continuous motion (VQF's
    /// definition); with bias_sigma_drift it sets the motion learning time to about
    /// bias_forgetting_time_s * bias_sigma_motion / bias_sigma_drift (100 s) [rad/s]
    double bias_sigma_motion_rads = 0.0017453293;
    double bias_vertical_forgetting_factor = 1e-4; ///< in motion, the unobservable vertical bias is forgotten this much slower [1]
    double bias_sigma_rest_rads = 0.00052359878;   ///< 0.03 deg/s: noise of the rest measurement [rad/s]

    RestDetectorParams rest{};
    MagDisturbanceParams mag{};
    MagDelayParams mag_delay{};

    /// The IMU-only variant with the same defaults.
    static ReckonParams imu_only() {
        ReckonParams p;
        p.use_magnetometer = false;
        return p;
    }
};

/// What the parameters become for one sampling step (VQF's "coefficients"): recomputed only when
/// the step changes by more than ReckonCoefficients::kDtTolerance (relative), so that a fixed-rate
/// stream pays for them once.
struct ReckonCoefficients {
    static constexpr double kDtTolerance = 1e-3;

    double dt_s = 0.0;                       ///< the step these are for [s]; 0: none yet
    Butterworth2Coefficients acc_lp;         ///< tau_acc
    Butterworth2Coefficients rest_lp;        ///< rest.filter_tau

    static ReckonCoefficients derive(const ReckonParams& p, double dt_s) noexcept;
};

/// The same for the magnetometer's own step, the time since its previous reading (VQF's
/// separate magnetometer sampling time): the AK8963 gives at most 100 Hz, so under a faster IMU
/// a reading comes only every few samples, and every magnetometer time constant must count the
/// time between readings, not the IMU's step.
struct ReckonMagCoefficients {
    /// The longest step a reading counts as [s]: a gap without readings (a field beyond the
    /// sensor's range, a lost bus transfer) counts as this long, so that one reading after it
    /// neither fills the detector's timers nor replaces the gyro's heading. Four times the
    /// AK8963's slowest continuous mode (8 Hz, 125 ms).
    static constexpr double kMaxStep_s = 0.5;

    double dt_s = 0.0;                       ///< the magnetometer step these are for [s]; 0: none yet
    /// mag.current_tau; pass-through (the filter restarts at the reading) once the step reaches
    /// twice that time constant: the filter's cutoff is then near the Nyquist frequency of the
    /// readings, where the bilinear Butterworth rings instead of filtering, and its state is stale.
    Butterworth2Coefficients mag_current_lp;
    double k_mag = 0.0;       ///< heading gain per reading, 1 - exp(-dt / tau_mag) [1]
    double k_mag_ref = 0.0;   ///< reference-field gain per reading, 1 - exp(-dt / mag.ref_tau) [1]

    static ReckonMagCoefficients derive(const ReckonParams& p, double dt_s) noexcept;
    bool is_for(double dt) const noexcept {
        return dt_s > 0.0 && std::abs(dt - dt_s) <= ReckonCoefficients::kDtTolerance * dt_s;
    }
};

/// Everything that update() changes (VQF's "state"): copy it to snapshot, set_state() to replay.
struct ReckonState {
    Eigen::Quaterniond q_gyro = Eigen::Quaterniond::Identity();  ///< body -> almost-inertial frame I
    Eigen::Quaterniond q_acc = Eigen::Quaterniond::Identity();   ///< I -> earth frame (arbitrary heading)
    Eigen::Quaterniond q_heading = Eigen::Quaterniond::Identity(); ///< q_z(delta): earth frame -> ENU, about the vertical
    LowPass2<3> acc_lp;       ///< specific force in I [m/s^2]
    LowPass2<6> rotation_lp;      ///< horizontal rows of the body-to-earth rotation (x row, y row), same filter as acc_lp
    LowPass2<2> rotated_bias_lp;  ///< horizontal part of the bias estimate in the earth frame [rad/s], same filter
    GyroBiasFilter bias;
    double bias_interval_s = 0.0;  ///< time since the last bias update [s]
    Eigen::Vector2d bias_correction_xy = Eigen::Vector2d::Zero();  ///< inclination corrections since then [rad]
    RestDetector rest;
    MagDisturbanceDetector mag;
    MagDelayEstimator mag_delay;
    int heading_init_samples = 0;  ///< magnetometer samples averaged so far; -1: averaging over
    double last_dt_s = 0.0;        ///< the last valid step [s]
    /// Time since the last magnetometer reading, at most ReckonMagCoefficients::kMaxStep_s [s];
    /// < 0: no reading since reset() (the first one counts as one IMU step).
    double mag_interval_s = -1.0;
    EstimatorFlags flags{};
};

class ReckonEstimator final : public Estimator {
public:
    explicit ReckonEstimator(const ReckonParams& p = {}) noexcept;

    void update(const ImuSample& s, double dt_s) noexcept override;
    Eigen::Quaterniond orientation() const noexcept override;
    void reset(const Eigen::Quaterniond& q0_body_to_enu) noexcept override;
    EstimatorFlags flags() const noexcept override { return state_.flags; }
    std::string_view name() const noexcept override { return "reckon"; }
    bool uses_magnetometer() const noexcept override { return params_.use_magnetometer; }
    /// Off: neither rest nor motion bias estimation; the estimate stays where it is.
    bool set_gyro_bias_learning(bool learn) noexcept override {
        params_.rest_bias_estimation = learn && configured_rest_bias_;
        params_.motion_bias_estimation = learn && configured_motion_bias_;
        return true;
    }

    const ReckonParams& params() const noexcept { return params_; }
    const ReckonState& state() const noexcept { return state_; }
    /// Continues from a snapshot taken with state() (of an estimator with the same parameters).
    void set_state(const ReckonState& s) noexcept { state_ = s; }

    /// Orientation without the heading correction (body -> earth frame of arbitrary heading).
    Eigen::Quaterniond orientation_6d() const noexcept;
    /// Current gyro bias estimate, body frame [rad/s].
    const Eigen::Vector3d& gyro_bias_rads() const noexcept { return state_.bias.bias_rads; }
    bool rest_detected() const noexcept { return state_.rest.at_rest; }
    bool mag_disturbed() const noexcept { return state_.mag.disturbed; }
    /// Heading offset delta [rad], in (-pi, pi].
    double heading_offset_rad() const noexcept;
    /// The magnetometer delay in use [s].
    double mag_delay_s() const noexcept;

private:
    const ReckonCoefficients& coefficients_for(double dt_s) noexcept;
    const ReckonMagCoefficients& mag_coefficients_for(double dt_s) noexcept;
    Eigen::Vector2d correct_inclination(const ImuSample& s, double dt_s, const ReckonCoefficients& c) noexcept;
    void estimate_bias(const Eigen::Matrix3d& r6, const Eigen::Vector2d& correction_xy, bool at_rest, double dt_s,
                       const ReckonCoefficients& c) noexcept;
    void correct_heading(const ImuSample& s, const Eigen::Matrix3d& r6, const Eigen::Vector3d& omega_rads,
                         double dt_s) noexcept;

    ReckonParams params_;
    bool configured_rest_bias_ = true, configured_motion_bias_ = true;  ///< as constructed
    ReckonCoefficients coeffs_;
    /// Two magnetometer steps: an IMU rate that is not a multiple of the magnetometer's (125 Hz
    /// against 100 Hz) alternates between one and two IMU steps per reading.
    ReckonMagCoefficients mag_coeffs_[2];
    int mag_coeffs_next_ = 0;  ///< the slot a new magnetometer step replaces
    ReckonState state_;
};

}  // namespace reckon
