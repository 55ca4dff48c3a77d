#include "common/nav/gait_zero_velocity_detector.hpp"
#include "common/nav/pipelines.hpp"
#include "common/nav/zero_velocity_detector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace reckon {
namespace gait_zero_velocity_detector_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

constexpr double kG = 9.81;
constexpr double kPi = std::numbers::pi;

/// A synthetic foot-mounted IMU (body z up when the foot is flat): stances and swings of a gait
/// at a given cadence, with white sensor noise. A swing pitches the foot up and back down
/// (|w| peaking at `swing_peak_rads`) and accelerates it forward then brakes it; a stance may
/// shake (`stance_shake_mps2`: the heel strike's ringing plus push-off) and roll
/// (`stance_roll_rads`), as a run's does.
struct Gait {
    double stance_s;
    double swing_s;
    double swing_peak_rads;
    double swing_acc_mps2;
    double stance_shake_mps2;
    double stance_roll_rads;
};

constexpr Gait kWalk{0.45, 0.65, 4.0, 8.0, 0.05, 0.05};
// As PyShoe's fast run (pyshoe_run_b): a fifth of a second of stance, the specific force shaken
// by about 1.5 m/s^2 rms and the foot rolling by a few tenths of a rad/s in it.
constexpr Gait kRun{0.2, 0.5, 9.0, 25.0, 2.0, 0.4};

class FootImu {
public:
    FootImu(double rate_hz, unsigned seed) : dt_(1.0 / rate_hz), rng_(seed) {}

    ImuSample still() { return sample(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, kG)); }

    /// Phase u in [0, 1) of a stance of gait g: the heel strike's ringing (35 Hz, dying down to
    /// half over the first third, then kept up by the push-off) and a roll that never stops.
    ImuSample stance(const Gait& g, double u) {
        const double t = u * g.stance_s;
        const double shake = g.stance_shake_mps2 * (0.5 + 0.5 * std::exp(-9.0 * u));
        const Eigen::Vector3d acc(shake * std::sin(2.0 * kPi * 35.0 * t + 1.0), 0.5 * shake * std::sin(2.0 * kPi * 23.0 * t),
                                  kG + shake * std::sin(2.0 * kPi * 35.0 * t));
        const Eigen::Vector3d gyro(0.3 * g.stance_roll_rads * std::sin(2.0 * kPi * 17.0 * t),
                                   g.stance_roll_rads * (0.6 + 0.4 * std::sin(kPi * u)), 0);
        return sample(gyro, acc);
    }

    /// Phase u in [0, 1) of a swing of gait g: pitch rate one full sine period (the foot ends
    /// level), forward acceleration then braking, and the pitch tilting gravity in the body.
    ImuSample swing(const Gait& g, double u) {
        const double w = g.swing_peak_rads * std::sin(2.0 * kPi * u);
        const double pitch = g.swing_peak_rads * g.swing_s / (2.0 * kPi) * (1.0 - std::cos(2.0 * kPi * u));
        const Eigen::Vector3d a_world(g.swing_acc_mps2 * std::sin(2.0 * kPi * u), 0, 0.3 * g.swing_acc_mps2 * std::sin(4.0 * kPi * u));
        const Eigen::Vector3d f_body = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).inverse() * (a_world + Eigen::Vector3d(0, 0, kG));
        return sample(Eigen::Vector3d(0, w, 0), f_body);
    }

    double dt() const { return dt_; }

private:
    ImuSample sample(const Eigen::Vector3d& gyro, const Eigen::Vector3d& acc) {
        ImuSample s;
        s.t_s = t_;
        t_ += dt_;
        s.gyro_rads = gyro + Eigen::Vector3d(noise_(rng_), noise_(rng_), noise_(rng_)) * kGyroNoise_rads;
        s.acc_mps2 = acc + Eigen::Vector3d(noise_(rng_), noise_(rng_), noise_(rng_)) * kAccNoise_mps2;
        return s;
    }
    // About an MPU-9250 at 200 Hz behind its 92 Hz low-pass filter (datasheet noise densities):
    // 0.3 deg/s and 3.5 mg rms per axis (the gyro rounded up).
    static constexpr double kGyroNoise_rads = 0.005;
    static constexpr double kAccNoise_mps2 = 0.035;
    double dt_;
    double t_ = 0.0;
    std::mt19937 rng_;
    std::normal_distribution<double> noise_{0.0, 1.0};
};

/// What a detector said over each stance and each swing of a walk or run.
struct GaitVerdicts {
    std::vector<int> still_in_stance;   ///< per stance: samples called still
    std::vector<int> still_mid_swing;   ///< per swing: samples called still in its middle 80 %
};

template <typename Detector>
GaitVerdicts run_gait(Detector& d, FootImu& imu, const Gait& g, int strides, double rest_s) {
    const double rate = 1.0 / imu.dt();
    for (int i = 0; i < static_cast<int>(rest_s * rate); ++i) d.update(imu.still(), kG);
    GaitVerdicts v;
    const int n_stance = static_cast<int>(g.stance_s * rate);
    const int n_swing = static_cast<int>(g.swing_s * rate);
    for (int k = 0; k < strides; ++k) {
        int swing_still = 0;
        for (int i = 0; i < n_swing; ++i) {
            const double u = static_cast<double>(i) / n_swing;
            const bool still = d.update(imu.swing(g, u), kG);
            if (still && u > 0.1 && u < 0.9) ++swing_still;
        }
        v.still_mid_swing.push_back(swing_still);
        int stance_still = 0;
        for (int i = 0; i < n_stance; ++i) stance_still += d.update(imu.stance(g, static_cast<double>(i) / n_stance), kG) ? 1 : 0;
        v.still_in_stance.push_back(stance_still);
    }
    return v;
}

GaitZeroVelocityDetector foot_detector(double rate_hz) {
    return GaitZeroVelocityDetector(*strapdown_params(Vehicle::foot, rate_hz).gait_zero_velocity, rate_hz);
}

TEST(GaitZeroVelocityDetector, AStillFootIsStill) {
    for (const double rate : {100.0, 200.0, 400.0}) {
        FootImu imu(rate, 1);
        GaitZeroVelocityDetector d = foot_detector(rate);
        int verdicts = 0, still = 0;
        for (int i = 0; i < static_cast<int>(20.0 * rate); ++i) {
            const bool s = d.update(imu.still(), kG);
            if (d.ready()) {
                ++verdicts;
                still += s ? 1 : 0;
            }
        }
        EXPECT_EQ(still, verdicts) << rate << " Hz";
        EXPECT_GT(verdicts, 0);
        EXPECT_FALSE(d.moved());
    }
}

TEST(GaitZeroVelocityDetector, FindsEveryStanceOfAWalkAndNoneInItsSwings) {
    FootImu imu(200.0, 2);
    GaitZeroVelocityDetector d = foot_detector(200.0);
    const GaitVerdicts v = run_gait(d, imu, kWalk, 12, 3.0);
    for (std::size_t k = 0; k < v.still_in_stance.size(); ++k) {
        EXPECT_GE(v.still_in_stance[k], 20) << "stance " << k;  // 0.1 s of the 0.45 s stance at least
        EXPECT_EQ(v.still_mid_swing[k], 0) << "swing " << k;
    }
}

TEST(GaitZeroVelocityDetector, FindsEveryStanceOfAFastRunWhereTheFixedThresholdFindsNone) {
    // The failure that made PyShoe run_b diverge: a fifth of a second of stance, shaken and
    // rolling, never meets a threshold fitted to walks. The previous foot profile's detector
    // (0.05 s window, 0.1 m/s^2 and 0.1 rad/s, threshold 20) as the reference.
    ZeroVelocityParams fixed;
    fixed.window_s = 0.05;
    fixed.acc_sigma_mps2 = 0.1;
    fixed.gyro_sigma_rads = 0.1;
    fixed.threshold = 20.0;
    {
        FootImu imu(200.0, 3);
        ZeroVelocityDetector old(fixed, 200.0);
        const GaitVerdicts v = run_gait(old, imu, kRun, 20, 3.0);
        int found = 0;
        for (const int s : v.still_in_stance) found += s > 0 ? 1 : 0;
        EXPECT_EQ(found, 0);
    }
    FootImu imu(200.0, 3);
    GaitZeroVelocityDetector d = foot_detector(200.0);
    const GaitVerdicts v = run_gait(d, imu, kRun, 20, 3.0);
    // The first strides after the rest are judged by the walking floor until the rest leaves
    // the stride memory (2 s: three strides of this run); from then on every stance is found.
    for (std::size_t k = 3; k < v.still_in_stance.size(); ++k) {
        EXPECT_GE(v.still_in_stance[k], 5) << "stance " << k;  // 25 ms of the 0.2 s stance at least
        EXPECT_EQ(v.still_mid_swing[k], 0) << "swing " << k;
    }
    EXPECT_GT(d.gyro_scale_rads(), 0.2);  // normalised by the run's stance, above the walking floor
}

TEST(GaitZeroVelocityDetector, NoStanceInContinuousSwing) {
    // A foot swinging on a 0.9 m leg like a pendulum (amplitude 0.6 rad at 1 Hz), never set
    // down: at the turning points it stops rotating but is pulled along its arc.
    for (const double rest_s : {3.0, 0.0}) {
        const double rate = 200.0;
        FootImu imu(rate, 4);
        GaitZeroVelocityDetector d = foot_detector(rate);
        for (int i = 0; i < static_cast<int>(rest_s * rate); ++i) d.update(imu.still(), kG);
        const double leg_m = 0.9, amplitude = 0.6, omega = 2.0 * kPi;
        int still = 0, after_onset = 0;
        for (int i = 0; i < static_cast<int>(10.0 * rate); ++i) {
            const double t = i / rate;
            const double theta = amplitude * std::sin(omega * t);
            const double rate_rads = amplitude * omega * std::cos(omega * t);
            const double accel = -amplitude * omega * omega * std::sin(omega * t);
            // Body x along the arc, z along the leg towards the hip: tangential and centripetal
            // acceleration, plus gravity's reaction seen at angle theta.
            const Eigen::Vector3d f(leg_m * accel + kG * std::sin(theta), 0, leg_m * rate_rads * rate_rads + kG * std::cos(theta));
            ImuSample s;
            s.t_s = t;
            s.gyro_rads = {0, rate_rads, 0};
            s.acc_mps2 = f;
            const bool is_still = d.update(s, kG);
            if (t > 0.25) {
                ++after_onset;
                still += is_still ? 1 : 0;
            }
        }
        EXPECT_GT(after_onset, 0);
        EXPECT_EQ(still, 0) << "after a rest of " << rest_s << " s";
    }
}

TEST(GaitZeroVelocityDetector, StrictUntilTheFirstMotionSoThatASettlingFootTeachesNoBias) {
    // A foot being settled into place turns by 0.15 rad/s (9 deg/s): before any motion that is
    // not rest (the navigator learns the gyro bias from the starting rest); once walking, the
    // same is a stance's roll.
    const double rate = 200.0;
    FootImu imu(rate, 5);
    GaitZeroVelocityDetector d = foot_detector(rate);
    for (int i = 0; i < 200; ++i) d.update(imu.still(), kG);
    ASSERT_TRUE(d.stationary());
    ASSERT_FALSE(d.moved());
    ImuSample creep = imu.still();
    creep.gyro_rads = {0, 0, 0.15};
    EXPECT_FALSE(d.update(creep, kG));  // the first creeping sample ends the starting rest
    EXPECT_TRUE(d.moved());
    bool still = false;
    for (int i = 0; i < 40; ++i) still = d.update(creep, kG);
    EXPECT_TRUE(still);
}

TEST(GaitZeroVelocityDetector, ForgetsARunAfterTheStrideMemory) {
    const double rate = 200.0;
    FootImu imu(rate, 6);
    GaitZeroVelocityDetector d = foot_detector(rate);
    run_gait(d, imu, kRun, 10, 3.0);
    EXPECT_GT(d.acc_scale_mps2(), 0.5);
    const GaitZeroVelocityParams p = *strapdown_params(Vehicle::foot, rate).gait_zero_velocity;
    for (int i = 0; i < static_cast<int>((p.stride_memory_s + 0.1) * rate); ++i) EXPECT_TRUE(d.update(imu.still(), kG));
    EXPECT_DOUBLE_EQ(d.acc_scale_mps2(), p.stance_acc_sigma_mps2);
    EXPECT_DOUBLE_EQ(d.gyro_scale_rads(), p.stance_gyro_sigma_rads);
}

TEST(GaitZeroVelocityDetector, IgnoresNonFiniteSamples) {
    GaitZeroVelocityDetector d = foot_detector(200.0);
    FootImu imu(200.0, 7);
    for (int i = 0; i < 50; ++i) d.update(imu.still(), kG);
    ASSERT_TRUE(d.stationary());
    ImuSample bad = imu.still();
    bad.gyro_rads.x() = std::nan("");
    EXPECT_TRUE(d.update(bad, kG));  // the verdict stands
    EXPECT_TRUE(std::isfinite(d.statistic()));
}

TEST(GaitZeroVelocityDetector, OnlyTheFootProfileUsesIt) {
    EXPECT_TRUE(strapdown_params(Vehicle::foot, 200.0).gait_zero_velocity.has_value());
    EXPECT_FALSE(strapdown_params(Vehicle::board, 20.0).gait_zero_velocity.has_value());
    EXPECT_FALSE(strapdown_params(Vehicle::free, 20.0).gait_zero_velocity.has_value());
}

}  // namespace gait_zero_velocity_detector_test
}  // namespace reckon
