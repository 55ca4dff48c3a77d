#pragma once

#include "common/fusion/estimator.hpp"
#include "common/nav/gait_zero_velocity_detector.hpp"
#include "common/nav/gyro_bias_prior.hpp"
#include "common/nav/mag_aid_gate.hpp"
#include "common/nav/mag_disturbance_check.hpp"
#include "common/nav/nav_pipeline.hpp"
#include "common/nav/stance_detector.hpp"
#include "common/nav/zero_velocity_detector.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <limits>
#include <memory>
#include <optional>
#include <vector>

namespace reckon {

struct NavigatorParams {
    double sample_rate_hz = 20.0;  ///< nominal IMU rate, sizes the zero-velocity window
    ZeroVelocityParams zero_velocity{};
    /// Set (the foot profile): stances are found by GaitZeroVelocityDetector, whose threshold
    /// follows the gait, instead of the fixed-threshold test of `zero_velocity` (whose window_s
    /// still sizes the onset look-back and the bias-learning weight).
    std::optional<GaitZeroVelocityParams> gait_zero_velocity;
    /// Weight of each at-rest window in the running estimate of local gravity (0..1).
    double gravity_learning_rate = 0.02;
    /// While moving, the accelerometer measures gravity plus the push, and an AHRS that trusts it
    /// tilts towards the push (about 5 deg after a 2 s push at 1.5 m/s^2 for Madgwick, i.e. 0.8 m/s^2
    /// of false acceleration). So the estimator gets gyro-only updates for the first
    /// `max_unaided_motion_s` of each moving segment; a longer one (a diver who never stops) gets the
    /// full samples again, since gyro drift then outweighs the push.
    double max_unaided_motion_s = 60.0;
    /// The windowed detector cannot tell a steady push (a constant tilt of the specific force)
    /// from rest. A body rolling at speed cannot be still a moment later without a deceleration
    /// the detector would see, so a stop is accepted only below this speed and this linear
    /// acceleration, or once the detector has said "still" for `min_still_to_override_s` (so that
    /// velocity drift or an attitude error cannot lock stops out). With hold_tilt_in_motion the
    /// speed and push judged are computed with the tilt the accelerometer read at the last rest
    /// instead of the estimator's (see Navigator::test_attitude).
    double max_speed_at_stop_mps = 0.5;
    /// Likewise, no stop while the gravity-compensated acceleration shows a push.
    double max_linear_acc_at_stop_mps2 = 0.3;
    double min_still_to_override_s = 1.0;
    /// The detector notices the start of a push a few samples late, and an AHRS aided with those
    /// samples tilts towards the push (0.5 deg is 0.09 m/s^2 of false acceleration, 0.7 m over a
    /// 4 m leg). So the estimator runs this far behind the present and is aided with a sample
    /// only once the window after it has confirmed the rest; the present attitude is the
    /// estimator's carried forward by the gyro over the delay.
    double aiding_delay_s = 0.15;
    /// Ground vehicle (board, scooter): no lateral or vertical velocity in the vehicle frame,
    /// imposed on every moving step. It removes the sideways drift that a small heading or tilt
    /// error would otherwise integrate.
    bool ground_vehicle_constraint = false;
    /// When a moving segment ends, the velocity left at the stop is drift (the body is at rest);
    /// assuming it grew linearly over the segment, the position error it caused, v T / 2, is
    /// taken off, and (offline) every position of the segment is corrected by its share.
    bool de_drift = true;
    /// At every confirmed stop the mean gyro reading is bias: learnt with this weight per stop
    /// window and subtracted from every later sample (0 disables).
    double gyro_bias_learning_rate = 0.1;
    /// The rest the node starts in gives the first gyro bias (the mean until the first motion),
    /// unless that mean exceeds this: then the sensor was not at rest [rad/s] (0.2: 11 deg/s,
    /// twice the MPU-9250's initial tolerance).
    double max_initial_gyro_bias_rads = 0.2;
    /// false: the samples arrive with the gyro bias already taken off (the offline `navigate`
    /// takes it from the recording's rests, gyro_bias_from_rests()), and the starting rest
    /// teaches none; stops still refine it (gyro_bias_learning_rate).
    bool learn_starting_rest_gyro_bias = true;
    /// Finite when the samples arrive gyro-calibrated (a still-mean bias already taken off): the
    /// bias left at the start is then zero to within this, one sigma per axis [rad/s] (see
    /// calibrated_gyro_bias_sigma_rads()). The starting rest's mean is then weighed against that
    /// prior by inverse variance (its own variance being the rest's sample variance / N) instead
    /// of replacing it: at 20 Hz a 3 s rest knows the bias to about 0.008 deg/s, a 2 min still
    /// calibration to about 0.002 deg/s, and 0.005 deg/s over a 24 s gyro-only push is 0.1 deg of
    /// tilt, 0.02 m/s^2 of false acceleration. Infinity: raw samples, the rest's mean is the bias.
    double gyro_bias_prior_sigma_rads = std::numeric_limits<double>::infinity();
    /// Ground vehicle on level ground: it stands level at its starting rest, so the horizontal
    /// specific force read there is the accelerometer's offset (with the cross-axis share of
    /// gravity), not tilt, and it is taken off every sample: the thesis's single-position offset,
    /// learnt from the run itself. Left as tilt, a 60 mg offset (the MPU-9250's tolerance) or
    /// 2 % cross-axis is 1-3.5 deg of false tilt, which the magnetic dip turns into about as
    /// much heading error. Not applied when the starting rest reads more tilt than this [rad]
    /// (the vehicle did not start level); 0: off.
    double level_start_max_tilt_rad = 0.0;
    /// At a motion onset, integrate again from `onset_lookback_s` before it (the motion began
    /// before the detector saw it); false: from the onset sample only.
    bool onset_lookback = true;
    /// How far back the onset integrates again [s]. Positive: the estimator is aided only with
    /// samples at least this old and of the present rest (the aiding delay is raised to it), and
    /// the lookback integrates with the attitude carried from before them, so that it was never
    /// aided by the push it integrates. 0: one detector window, with the attitudes of the time.
    double onset_lookback_s = 0.0;
    /// The attitude a moving segment starts from is the mean of the estimator's aided attitudes
    /// over the rest before it, instead of the last one alone.
    bool average_rest_attitude = false;
    /// Level ground: between stops the attitude keeps the tilt of the rest before and turns only
    /// about the vertical, by the gyro.
    bool hold_tilt_in_motion = false;
    /// Learn only from samples the rest is confirmed for: the starting rest's gyro mean and level
    /// offset without the samples still in the delay line at the first motion, and the gyro
    /// bias at stops from windows that ended a delay ago.
    bool learn_from_confirmed_rest = false;
    /// A stop ends its segment (zero-velocity reset, de-drift) only once the rest has lasted this
    /// long [s]; until then the segment is integrated as in motion. 0: at the first still window.
    double stop_settle_s = 0.0;
    /// Sensor-to-vehicle rotation: samples are turned into the vehicle frame (x forward, z up)
    /// before anything else.
    Eigen::Quaterniond mounting = Eigen::Quaterniond::Identity();
    /// Steel nearby or a motor current bends the field a stop's heading comes from: a reading
    /// whose norm or angle to gravity leaves the learnt ones by more than the sensor allows is
    /// kept from the estimator, and the heading is carried on the gyro until the field is back
    /// (MagAidGate). false: every reading is used (they are still judged and counted).
    bool reject_disturbed_mag = true;
    MagDisturbanceCheckParams mag_check{};
};

/// Dead reckoning, sample by sample: attitude from an estimator (aided by the accelerometer and
/// magnetometer at rest, gyro-only in short motion, see NavigatorParams), gravity compensation,
/// trapezoidal integration to velocity and position, and a zero-velocity reset whenever the
/// detector sees the sensor at rest. Starts at rest (the first window is treated as a stop; the
/// starting rest's mean specific-force norm is local gravity as read, which absorbs the
/// accelerometer's scale error, and its own windows are judged against it).
class Navigator final : public NavPipeline {
public:
    Navigator(std::unique_ptr<Estimator> estimator, const NavigatorParams& p);

    /// Fuses one sample taken `dt_s` after the previous one.
    const NavState& update(const ImuSample& s, double dt_s) noexcept override;

    /// Starts a new track: position back to the origin, keeping attitude and velocity.
    void restart_track() noexcept override { state_.pos_m.setZero(); }

    const NavState& state() const noexcept override { return state_; }
    const Estimator& estimator() const noexcept override { return *estimator_; }
    std::string_view name() const noexcept override { return "strapdown"; }
    /// The correction made by the last update, if it ended a moving segment.
    std::optional<SegmentCorrection> last_correction() const noexcept override { return correction_; }
    /// The gate's verdict on the sample the estimator took in the last update (aiding_delay_s
    /// behind it), or at a rest-aided sample the estimator's own rejection of a reading the gate
    /// passed (NavPipeline::mag_verdict).
    std::optional<bool> mag_verdict() const noexcept override { return mag_verdict_; }

    double gravity_mps2() const noexcept { return gravity_mps2_; }
    const Eigen::Vector3d& gyro_bias_rads() const noexcept { return gyro_bias_rads_; }
    /// The accelerometer offset taken off every sample (vehicle frame; level_start_max_tilt_rad).
    const Eigen::Vector3d& acc_offset_mps2() const noexcept { return acc_offset_mps2_; }
    /// Whether the sample the estimator took in the last update (aiding_delay_s behind it) had
    /// its magnetometer reading judged disturbed, and how many readings were so far.
    bool mag_rejected() const noexcept { return mag_gate_.last_rejected(); }
    std::size_t mag_rejected_count() const noexcept { return mag_gate_.rejected_count(); }
    const MagDisturbanceCheck& mag_check() const noexcept { return mag_gate_.check(); }

private:
    std::unique_ptr<Estimator> estimator_;
    NavigatorParams params_;
    MagAidGate mag_gate_;
    std::optional<bool> mag_verdict_;
    std::unique_ptr<StanceDetector> detector_;
    NavState state_{};
    Eigen::Vector3d prev_acc_enu_{0, 0, 0};
    /// Local gravity as read [m/s^2]: the starting rest's mean specific-force norm, then refined at
    /// stops (gravity_learning_rate); 0 before the first sample.
    double gravity_mps2_ = 0.0;
    double moving_for_s_ = 0.0;  ///< time since the last zero-velocity update
    double still_for_s_ = 0.0;   ///< time the detector has said "still" without a break
    std::size_t rest_samples_ = 0;  ///< samples since the last moving one (this one included)
    bool segment_open_ = false;      ///< a moving segment has begun and not yet been closed by a stop
    double settle_samples_ = 0.0;    ///< stop_settle_s in samples
    double segment_start_t_s_ = 0.0;
    Eigen::Vector3d gyro_bias_rads_{0, 0, 0};
    bool initial_rest_ = true;  ///< no motion seen since the start
    // Running mean and sum of squared deviations (Welford) of the vehicle-frame gyro over the
    // starting rest, per axis.
    Eigen::Vector3d initial_gyro_mean_{0, 0, 0};
    Eigen::Vector3d initial_gyro_m2_{0, 0, 0};
    std::size_t initial_gyro_count_ = 0;
    /// The starting rest's block means: whether it read a constant bias plus white noise.
    RestBlockMeans initial_gyro_blocks_;
    Eigen::Vector3d initial_acc_mean_{0, 0, 0};  ///< vehicle-frame specific force over the starting rest
    Eigen::Vector3d acc_offset_mps2_{0, 0, 0};   ///< the level-start offset (x, y; z is left to gravity)
    std::optional<SegmentCorrection> correction_;
    struct Delayed {
        ImuSample sample;  ///< vehicle frame, bias and offset taken off
        double dt_s;
        Eigen::Vector3d gyro_vehicle_rads{0, 0, 0};  ///< as read, in the vehicle frame
        Eigen::Vector3d acc_vehicle_mps2{0, 0, 0};
        Eigen::Vector3d window_gyro_rads{0, 0, 0};  ///< mean gyro (as read) of the detector window ending here
    };
    /// v with the ground-vehicle constraint applied, if the profile has it.
    Eigen::Vector3d constrained(const Eigen::Vector3d& v) const noexcept;
    /// q carried by the gyro over one step (only about the vertical with hold_tilt_in_motion).
    /// At the first motion: the starting rest's gyro mean and level offset without the samples
    /// that may already be the push (the delay line and `s`), which are corrected again.
    void forget_unconfirmed_start(ImuSample& s) noexcept;
    Eigen::Quaterniond carry(const Eigen::Quaterniond& q, const Eigen::Vector3d& gyro_rads, double dt_s) const noexcept;
    /// The attitude the stop's plausibility test computes speed and push with: with
    /// hold_tilt_in_motion, `q` turned so that its up is the one the accelerometer read at the
    /// last aided rest (its heading kept); else `q` itself. On level ground the vehicle's tilt is
    /// the same at every rest, and a recursive estimator's tilt may be off there: after a turn in
    /// place coasted on a gyro with 2 % cross-axis error it is 1.3 deg off, which a 1.4 s rest does
    /// not take out (Madgwick), and held over the next leg that is 0.13 m/s^2 of false
    /// acceleration, 1.5 m/s of false speed at the next stop, which the test would refuse.
    Eigen::Quaterniond test_attitude(const Eigen::Quaterniond& q) const noexcept;
    struct Recent {
        Eigen::Vector3d acc_enu{0, 0, 0};  ///< gravity-compensated acceleration [m/s^2]
        double dt_s = 0.0;                 ///< the step that led to it [s]
    };
    /// onset_lookback_s == 0: ring of the samples before this one in the detector window.
    std::vector<Recent> recent_;
    std::size_t recent_head_ = 0;  ///< index of the oldest entry
    std::vector<Delayed> delay_line_;  ///< ring of the newest samples the estimator has not seen
    std::size_t delay_head_ = 0;       ///< index of the oldest entry
    std::size_t delay_count_ = 0;
    /// onset_lookback_s > 0: how many of the newest samples (in the delay line) an onset
    /// integrates again.
    std::size_t lookback_samples_ = 0;
    /// The attitude at the time of the newest sample that left the delay line: the estimator's
    /// (or the rest's mean) while aided, carried by the gyro while not.
    Eigen::Quaterniond q_base_ = Eigen::Quaterniond::Identity();
    Eigen::Vector4d rest_q_sum_{0, 0, 0, 0};  ///< sum of the aided attitudes of the current rest
    std::size_t rest_q_count_ = 0;
    /// hold_tilt_in_motion: the specific force summed over the aided samples of the current rest
    /// (vehicle frame), and the direction of its mean, kept through the motion after it (zero
    /// until a rest has been aided).
    Eigen::Vector3d rest_acc_sum_{0, 0, 0};
    Eigen::Vector3d rest_up_vehicle_{0, 0, 0};
    /// hold_tilt_in_motion: the velocity integrated with test_attitude(), and its last
    /// acceleration, for the stop's plausibility test.
    Eigen::Vector3d test_vel_mps_{0, 0, 0};
    Eigen::Vector3d prev_test_acc_enu_{0, 0, 0};
};

}  // namespace reckon
