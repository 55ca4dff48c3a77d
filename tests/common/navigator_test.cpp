#include "common/fusion/registry.hpp"
#include "common/nav/gravity.hpp"
#include "common/nav/gyro_bias_prior.hpp"
#include "common/nav/navigator.hpp"
#include "common/nav/pipelines.hpp"
#include "common/nav/zero_velocity_detector.hpp"
#include "common/sim/experiments.hpp"
#include "common/sim/simulated_imu.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <utility>

namespace reckon {
namespace {

TEST(Gravity, CompensationRemovesGravityAtAnyAttitude) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
    const Eigen::Vector3d a_true(0.3, -0.2, 0.1);
    const Eigen::Vector3d f = q.conjugate() * (a_true + Eigen::Vector3d(0, 0, 9.81));
    EXPECT_LT((linear_acceleration_enu(q, f, 9.81) - a_true).norm(), 1e-12);
}

TEST(ZeroVelocityDetector, StillWhenStillMovingWhenShaken) {
    ZeroVelocityDetector d({}, 100.0);
    ImuSample s;
    s.acc_mps2 = {0, 0, 9.81};
    for (int i = 0; i < 39; ++i) EXPECT_FALSE(d.update(s, 9.81));  // window not full: no verdict
    EXPECT_FALSE(d.ready());
    EXPECT_TRUE(d.update(s, 9.81));
    EXPECT_TRUE(d.ready());
    EXPECT_NEAR(d.mean_acc_norm_mps2(), 9.81, 1e-12);
    s.gyro_rads = {0, 0, 0.5};  // turning on the spot
    EXPECT_FALSE(d.update(s, 9.81));
}

// Runs the navigator over one pass of an experiment and reports closure and stop behaviour.
struct PassResult {
    double final_error_m = 0;
    int stops = 0, stops_seen = 0;  // samples truly at rest, and those the navigator called at rest
    int moving = 0, moving_called_still = 0;
};

PassResult run_pass(const std::string& experiment, std::uint64_t seed, double rate_hz) {
    const auto path = *sim::experiment_path(experiment);
    sim::SimulatedImu imu(path, sim::ImuErrorModel{}, rate_hz, seed);
    NavigatorParams p;
    p.sample_rate_hz = rate_hz;
    Navigator nav(make_estimator("madgwick"), p);
    PassResult r;
    double last_t = 0.0;
    const auto n = static_cast<int>(path.duration_s() * rate_hz);
    for (int k = 0; k <= n; ++k) {
        const ImuSample s = imu.next();
        const NavState& st = nav.update(s, k == 0 ? 0.0 : s.t_s - last_t);
        last_t = s.t_s;
        if (imu.truth().moving) {
            ++r.moving;
            r.moving_called_still += st.stationary;
        } else {
            ++r.stops;
            r.stops_seen += st.stationary;
        }
    }
    r.final_error_m = (nav.state().pos_m - imu.truth().pos_m).norm();
    return r;
}

TEST(Navigator, Square4ClosesWithinFivePercentOfThePath) {
    // The walking skeleton's pipeline: ZUPT at the corners, aiding only at rest. Issue 4's
    // strapdown pipeline is to do far better; this pins that the basics work at all.
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const PassResult r = run_pass("square-4", seed, 20.0);
        EXPECT_LT(r.final_error_m, 0.8) << "seed " << seed;  // 16 m lap
    }
}

TEST(Navigator, DetectsStopsAndMotion) {
    const PassResult r = run_pass("square-4", 1, 100.0);
    EXPECT_GT(static_cast<double>(r.stops_seen) / r.stops, 0.85);             // recall of rest
    EXPECT_LT(static_cast<double>(r.moving_called_still) / r.moving, 0.05);  // false stops in motion
}

TEST(Navigator, StartsAtRestAtTheOriginAndIgnoresNonFiniteSamples) {
    Navigator nav(make_estimator("madgwick"), {});
    ImuSample s;
    s.acc_mps2 = {0, 0, 9.8};
    s.mag_uT = Eigen::Vector3d(0, 20, -30);
    for (int i = 0; i < 40; ++i) {
        s.t_s = i * 0.05;
        nav.update(s, 0.05);
    }
    EXPECT_TRUE(nav.state().stationary);
    EXPECT_EQ(nav.state().pos_m, Eigen::Vector3d::Zero());
    EXPECT_NEAR(nav.gravity_mps2(), 9.8, 1e-9);
    const NavState before = nav.state();
    s.acc_mps2.x() = std::numeric_limits<double>::quiet_NaN();
    nav.update(s, 0.05);
    EXPECT_EQ(nav.state().q_body_to_enu.coeffs(), before.q_body_to_enu.coeffs());
    EXPECT_EQ(nav.state().pos_m, before.pos_m);
}

TEST(Navigator, StartingRestOfAnAccelerometerReadingLowLastsTheWholeRest) {
    // A board on our simulator's datasheet unit: the accelerometer reads 2.4 % low (0.24 m/s^2,
    // five of the detector's acc sigmas), the gyro is 4 deg/s off, the level start reads a
    // horizontal offset. It rests 2.3 s, then is pushed along x. Judged against standard gravity,
    // the first window was 'moving' (0.35 s) and the bias and offset came from its 8 samples.
    constexpr double kRate_hz = 20.0;
    constexpr double kScale = 0.976;
    constexpr double kRest_s = 2.3;
    const Eigen::Vector3d gyro_bias(0.012, -0.068, -0.002);
    const Eigen::Vector3d acc_offset(0.2, -0.15, 0.0);
    constexpr double kGyroNoise_rads = 0.003;
    constexpr double kAccNoise_mps2 = 0.01;
    Navigator nav(make_estimator("madgwick"), strapdown_params(Vehicle::board, kRate_hz));
    std::mt19937_64 rng(14);
    std::normal_distribution<double> unit(0.0, 1.0);
    const auto noise = [&](double sigma) {
        Eigen::Vector3d v;
        for (int axis = 0; axis < 3; ++axis) v[axis] = sigma * unit(rng);
        return v;
    };
    double first_motion_s = -1.0;
    Eigen::Vector3d bias_then{0, 0, 0};
    Eigen::Vector3d offset_then{0, 0, 0};
    double gravity_then = 0.0;
    for (int k = 0; k < static_cast<int>(4.0 * kRate_hz); ++k) {
        ImuSample s;
        s.t_s = k / kRate_hz;
        const double push_mps2 = s.t_s >= kRest_s ? 1.0 : 0.0;
        s.acc_mps2 = kScale * Eigen::Vector3d(push_mps2, 0.0, kStandardGravity_mps2) + acc_offset + noise(kAccNoise_mps2);
        s.gyro_rads = gyro_bias + noise(kGyroNoise_rads);
        s.mag_uT = Eigen::Vector3d(0, 29.5, -28.2);
        nav.update(s, k ? 1.0 / kRate_hz : 0.0);
        if (first_motion_s < 0.0 && !nav.state().stationary) {
            first_motion_s = s.t_s;
            bias_then = nav.gyro_bias_rads();
            offset_then = nav.acc_offset_mps2();
            gravity_then = nav.gravity_mps2();
        }
    }
    ASSERT_GE(first_motion_s, kRest_s);
    EXPECT_LE(first_motion_s, kRest_s + 0.5);  // the push is seen within about a window
    // The confirmed rest (the rest less the samples the onset look-back may hold, 0.8 s): about
    // 30 samples, so the means are within 4 sigma / sqrt(30) of the truth.
    const double n = (kRest_s - 0.8) * kRate_hz;
    EXPECT_LT((bias_then - gyro_bias).cwiseAbs().maxCoeff(), 4.0 * kGyroNoise_rads / std::sqrt(n));
    EXPECT_LT((offset_then - acc_offset).head<2>().cwiseAbs().maxCoeff(), 4.0 * kAccNoise_mps2 / std::sqrt(n));
    EXPECT_NEAR(gravity_then, kScale * kStandardGravity_mps2, 4.0 * kAccNoise_mps2 / std::sqrt(n));
}

TEST(Navigator, RestartTrackPutsPositionBackToOrigin) {
    const auto path = *sim::experiment_path("line-4");
    sim::SimulatedImu imu(path, sim::ImuErrorModel{}, 20.0, 1);
    Navigator nav(make_estimator("madgwick"), {});
    double last = 0;
    for (int k = 0; k < 20 * 8; ++k) {
        const ImuSample s = imu.next();
        nav.update(s, k ? s.t_s - last : 0.0);
        last = s.t_s;
    }
    EXPECT_GT(nav.state().pos_m.x(), 1.0);
    nav.restart_track();
    EXPECT_EQ(nav.state().pos_m, Eigen::Vector3d::Zero());
}

TEST(GyroBiasPrior, WeighsTheRestMeanAgainstThePriorByInverseVariance) {
    // Prior sigma 0.002 rad/s (variance 4e-6). Per-sample variance 4e-4 over 100 samples is a
    // variance of the mean of 4e-6 on x and y (weight 1/2), 1.2e-3 / 100 = 1.2e-5 on z (1/4).
    const Eigen::Vector3d prior(0.010, 0.0, -0.004);
    const Eigen::Vector3d mean(0.004, -0.002, 0.008);
    const Eigen::Vector3d variance(4e-4, 4e-4, 1.2e-3);
    const Eigen::Vector3d b = combine_gyro_bias(prior, 0.002, mean, variance, 100);
    EXPECT_NEAR(b.x(), 0.007, 1e-15);
    EXPECT_NEAR(b.y(), -0.001, 1e-15);
    EXPECT_NEAR(b.z(), -0.004 + 0.25 * 0.012, 1e-15);
    // No prior (raw samples): the mean; no rest: the prior; a perfectly known prior: the prior.
    EXPECT_EQ(combine_gyro_bias(prior, std::numeric_limits<double>::infinity(), mean, variance, 100), mean);
    EXPECT_EQ(combine_gyro_bias(prior, 0.002, mean, variance, 0), prior);
    EXPECT_EQ(combine_gyro_bias(prior, 0.0, mean, variance, 100), prior);
    EXPECT_EQ(combine_gyro_bias(prior, 0.002, mean, Eigen::Vector3d::Zero(), 100), mean);
}

TEST(GyroBiasPrior, CalibratedSigmaAddsTheDriftSinceInQuadrature) {
    // sqrt(0.003^2 + 0.0004^2 * 100 s) = sqrt(9e-6 + 1.6e-5) = 0.005 rad/s.
    EXPECT_NEAR(calibrated_gyro_bias_sigma_rads(0.003, 100.0, 0.0004), 0.005, 1e-15);
    EXPECT_NEAR(calibrated_gyro_bias_sigma_rads(std::numeric_limits<double>::quiet_NaN(), 100.0, 0.0004), 0.004, 1e-15);
    // The default: the simulator's 0.0005 deg/s/sqrt(s) over 120 s, 0.0055 deg/s.
    EXPECT_NEAR(calibrated_gyro_bias_sigma_rads(0.0) * 180.0 / std::numbers::pi, 0.0005 * std::sqrt(120.0), 1e-12);
}

// 40 samples at rest whose gyro alternates m +- a per axis: mean m, sample variance 40 a^2 / 39.
Eigen::Vector3d bias_after_rest(double prior_sigma_rads, int samples) {
    NavigatorParams p;
    p.gyro_bias_prior_sigma_rads = prior_sigma_rads;
    Navigator nav(make_estimator("madgwick"), p);
    ImuSample s;
    s.acc_mps2 = {0, 0, 9.8};
    for (int i = 0; i < samples; ++i) {
        s.t_s = i * 0.05;
        const double sign = i % 2 == 0 ? 1.0 : -1.0;
        s.gyro_rads = Eigen::Vector3d(0.003, -0.001, 0.002) + sign * Eigen::Vector3d(0.004, 0.004, 0.002);
        nav.update(s, 0.05);
        EXPECT_TRUE(nav.state().stationary) << i;
    }
    return nav.gyro_bias_rads();
}

TEST(Navigator, RawGyroTakesTheStartingRestMeanAsBias) {
    EXPECT_LT((bias_after_rest(std::numeric_limits<double>::infinity(), 40) - Eigen::Vector3d(0.003, -0.001, 0.002)).norm(),
              1e-15);
}

TEST(Navigator, CalibratedGyroWeighsTheStartingRestAgainstItsPrior) {
    // Variance of the rest's mean: (40 a^2 / 39) / 40 = a^2 / 39 per axis; the prior's residual
    // bias is 0 with sigma 0.0005 rad/s.
    const double prior_var = 0.0005 * 0.0005;
    const Eigen::Vector3d a(0.004, 0.004, 0.002), m(0.003, -0.001, 0.002);
    const Eigen::Vector3d b = bias_after_rest(0.0005, 40);
    for (int i = 0; i < 3; ++i) {
        const double rest_var = a[i] * a[i] / 39.0;
        EXPECT_NEAR(b[i], m[i] * prior_var / (prior_var + rest_var), 1e-12) << i;
    }
    EXPECT_LT(b.norm(), 0.75 * m.norm());  // pulled towards the prior, not replaced by the rest
    // Fewer than ten samples say too little about their own spread: the prior stands.
    EXPECT_EQ(bias_after_rest(0.0005, 9), Eigen::Vector3d::Zero());
}

// 1 s at 200 Hz of a still sensor whose gyro reads `rate(t)` plus white noise of 0.002 rad/s
// per axis, with a calibrated gyro's prior of 0.2 deg/s (a factory-calibrated IMU's tolerance).
template <class Rate>
std::pair<Eigen::Vector3d, Eigen::Vector3d> bias_and_mean_after_rest(Rate rate) {
    NavigatorParams p;
    p.sample_rate_hz = 200.0;
    p.gyro_bias_prior_sigma_rads = 0.2 * std::numbers::pi / 180.0;
    Navigator nav(make_estimator("madgwick"), p);
    std::mt19937 rng(14);
    std::normal_distribution<double> noise(0.0, 0.002);
    Eigen::Vector3d sum{0, 0, 0};
    ImuSample s;
    s.acc_mps2 = {0, 0, 9.8};
    const int n = 200;
    for (int i = 0; i < n; ++i) {
        s.t_s = i / 200.0;
        s.gyro_rads = rate(s.t_s) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        sum += s.gyro_rads;
        nav.update(s, 1.0 / 200.0);
        EXPECT_TRUE(nav.state().stationary) << i;  // the detector cannot tell: both look still
    }
    return {nav.gyro_bias_rads(), sum / n};
}

TEST(Navigator, StartingRestThatTurnsSlowlyIsNotTakenForBias) {
    // A foot creeping into its first step: about the vertical the rate grows from 0 to
    // 0.02 rad/s (1.1 deg/s) over the second, a mean of 0.6 deg/s that is a turn, not bias.
    // Per-sample it is as still as a rest, but its block means wander far more than white
    // noise lets them, so the rest's mean knows the bias only to within that wander and the
    // prior (zero: the samples are calibrated) wins.
    const auto [bias, mean] = bias_and_mean_after_rest([](double t) { return Eigen::Vector3d(0, 0, 0.02 * t); });
    EXPECT_GT(mean.z(), 0.009);
    EXPECT_LT(std::abs(bias.z()), 0.35 * mean.z());  // the old rule (variance / N): 0.98
    // The sensor turned, so no axis's mean is trusted more than the wander: all weighed down.
    EXPECT_LT(std::abs(bias.x()), 0.35 * std::abs(mean.x()));
}

TEST(Navigator, TrueStartingRestIsTakenForBias) {
    // The same mean rate, but constant: bias plus white noise; the block means scatter as the
    // noise predicts, and the rest's mean (known to 0.00014 rad/s) outweighs the prior.
    const auto [bias, mean] = bias_and_mean_after_rest([](double) { return Eigen::Vector3d(0.003, -0.002, 0.01); });
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(bias[i], mean[i], 0.01 * std::abs(mean[i])) << i;
}

TEST(GyroBiasPrior, RestMeanVarianceTestsBlockMeansAgainstWhiteNoise) {
    // 10 blocks of 10 readings of variance 1e-4: white noise predicts block means of variance 1e-5.
    const Eigen::Vector3d sample_var = Eigen::Vector3d::Constant(1e-4);
    const Eigen::Vector3d white = sample_var / 100.0;
    // chi-square(9) at 0.001 is 27.88: up to 27.88 / 9 = 3.1 times the expected scatter passes.
    EXPECT_NEAR(chi_square_quantile_upper(9), 27.88, 0.3);
    EXPECT_NEAR(chi_square_quantile_upper(1), 10.83, 0.4);
    EXPECT_EQ(rest_mean_variance_rads2(sample_var, 100, Eigen::Vector3d::Constant(2.5e-5), 10), white);
    const Eigen::Vector3d wander(4e-5, 1e-5, 0.0);
    const Eigen::Vector3d v = rest_mean_variance_rads2(sample_var, 100, wander, 10);
    // x refutes the rest: every axis gets the largest wander plus its noise.
    EXPECT_DOUBLE_EQ(v.x(), 4e-5 + 1e-6);
    EXPECT_DOUBLE_EQ(v.y(), 4e-5 + 1e-6);
    EXPECT_DOUBLE_EQ(v.z(), 4e-5 + 1e-6);
    // One block cannot be tested.
    EXPECT_EQ(rest_mean_variance_rads2(sample_var, 10, wander, 1), Eigen::Vector3d::Constant(1e-5));
}

TEST(GyroBiasPrior, RestBlockMeansForgetTheNewestReadings) {
    RestBlockMeans blocks(4);
    for (int i = 0; i < 30; ++i) blocks.add(Eigen::Vector3d::Constant(i < 20 ? (i % 10 < 5 ? 0.0 : 2.0) : 9.0));
    EXPECT_EQ(blocks.blocks(), 3u);  // means 1, 1, 9
    EXPECT_GT(blocks.variance().x(), 10.0);
    Eigen::Vector3d v;
    EXPECT_EQ(blocks.blocks_without_last(3, v), 2u);  // the last block holds them
    EXPECT_NEAR(v.x(), 0.0, 1e-12);
    EXPECT_EQ(blocks.blocks_without_last(0, v), 3u);
    EXPECT_NEAR(v.x(), blocks.variance().x(), 1e-12);
}

// A level board whose accelerometer reads `acc` at rest, for 2 s at 20 Hz.
Navigator rest_with_level_start(const Eigen::Vector3d& acc, double max_tilt_rad) {
    NavigatorParams p;
    p.level_start_max_tilt_rad = max_tilt_rad;
    Navigator nav(make_estimator("madgwick"), p);
    ImuSample s;
    s.acc_mps2 = acc;
    s.mag_uT = Eigen::Vector3d(0, 20, -30);
    for (int i = 0; i < 40; ++i) {
        s.t_s = i * 0.05;
        nav.update(s, 0.05);
    }
    return nav;
}

double tilt_rad(const Navigator& nav) {
    return std::acos(std::clamp((nav.state().q_body_to_enu * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
}

TEST(Navigator, LevelStartTakesTheStartingRestsHorizontalSpecificForceAsOffset) {
    // 0.3 and -0.2 m/s^2 on x and y (the MPU-9250's offset tolerance is 0.6): 2.1 deg of false
    // tilt when read as tilt.
    const Eigen::Vector3d acc(0.3, -0.2, 9.7);
    const Navigator level = rest_with_level_start(acc, 0.1);
    EXPECT_LT((level.acc_offset_mps2() - Eigen::Vector3d(0.3, -0.2, 0.0)).norm(), 1e-12);
    EXPECT_LT(tilt_rad(level), 3e-3) << "the board stands level (within the estimator's settling)";
    const Navigator off = rest_with_level_start(acc, 0.0);
    EXPECT_EQ(off.acc_offset_mps2(), Eigen::Vector3d::Zero());
    EXPECT_NEAR(tilt_rad(off), std::atan2(std::hypot(0.3, 0.2), 9.7), 2e-3) << "without it the offset is tilt";
    // More tilt than the limit (8.8 deg against 5.7): a slope, not an offset.
    const Navigator slope = rest_with_level_start(Eigen::Vector3d(1.5, 0.0, 9.7), 0.1);
    EXPECT_EQ(slope.acc_offset_mps2(), Eigen::Vector3d::Zero());
    EXPECT_GT(tilt_rad(slope), 0.14);
}

// A board on level ground: a rest, a quarter turn in place on a gyro whose yaw rate leaks
// `cross_axis` into its roll axis (the MPU-9250 allows 2 %), a short rest (as at our simulator's
// corners), then a leg: pushed at 1 m/s^2 for 2 s, cruising at 2 m/s for `cruise_s`, braked at
// 1 m/s^2 for 2 s, and a rest. The specific force is the true one (the board stays level), with
// the kick's vibration while pushed and braked (a steady push alone looks still to the detector);
// the cruise is perfectly smooth.
struct BoardLegResult {
    double stop_s = 0.0;              ///< when the board truly stops at the end of the leg
    double first_stationary_s = -1.0;  ///< the first sample called at rest after the leg began
    int moving_called_still = 0;      ///< samples of the leg (its first window aside) called at rest
};

BoardLegResult run_board_leg(const std::string& estimator, double cross_axis, double cruise_s) {
    constexpr double kRate_hz = 20.0;
    constexpr double kDt_s = 1.0 / kRate_hz;
    constexpr double kRest_s = 3.0, kTurn_s = 2.0, kCornerRest_s = 1.4, kPush_s = 2.0, kPush_mps2 = 1.0;
    const double turn_rads = (std::numbers::pi / 2.0) / kTurn_s;
    const double leg_start_s = kRest_s + kTurn_s + kCornerRest_s;
    BoardLegResult r;
    r.stop_s = leg_start_s + 2.0 * kPush_s + cruise_s;
    const Eigen::Vector3d field_enu(0.0, 20.0, -40.0);
    Navigator nav(make_estimator(estimator), strapdown_params(Vehicle::board, kRate_hz));
    std::mt19937_64 rng(25);
    std::normal_distribution<double> unit(0.0, 1.0);
    const auto noise = [&](double sigma) { return Eigen::Vector3d(sigma * unit(rng), sigma * unit(rng), sigma * unit(rng)); };
    for (int k = 0; k * kDt_s <= r.stop_s + 3.0; ++k) {
        const double t = k * kDt_s;
        const double turned_s = std::clamp(t - kRest_s, 0.0, kTurn_s);
        const bool turning = t >= kRest_s && t < kRest_s + kTurn_s;
        const double u = t - leg_start_s;
        double forward_mps2 = 0.0;
        if (u >= 0.0 && u < kPush_s) forward_mps2 = kPush_mps2;
        else if (u >= kPush_s + cruise_s && u < 2.0 * kPush_s + cruise_s) forward_mps2 = -kPush_mps2;
        const Eigen::Quaterniond heading(Eigen::AngleAxisd(turn_rads * turned_s, Eigen::Vector3d::UnitZ()));
        ImuSample s;
        s.t_s = t;
        const double yaw_rate = turning ? turn_rads : 0.0;
        s.gyro_rads = Eigen::Vector3d(cross_axis * yaw_rate, 0.0, yaw_rate) + noise(0.002);
        s.acc_mps2 = Eigen::Vector3d(forward_mps2, 0.0, kStandardGravity_mps2) + noise(forward_mps2 != 0.0 ? 0.5 : 0.01);
        s.mag_uT = heading.conjugate() * field_enu;
        const NavState& st = nav.update(s, k ? kDt_s : 0.0);
        if (u >= 0.0 && st.stationary && r.first_stationary_s < 0.0) r.first_stationary_s = t;
        if (u >= 0.4 && t < r.stop_s && st.stationary) ++r.moving_called_still;
    }
    return r;
}

TEST(Navigator, BoardStopIsAcceptedAtOnceWhenTheEstimatorsTiltIsOff) {
    // Madgwick coasts the turn in place on the gyro (1.8 deg of false roll from 2 % cross-axis)
    // and the 1.4 s corner rest takes out only part of it; the board holds that tilt over the
    // leg, 0.1-0.2 m/s^2 of false acceleration, about 1 m/s of false speed at the stop. The
    // accelerometer read level at the corner rest: judged with that tilt, the stop is plausible
    // as soon as the detector sees it (it used to wait for min_still_to_override_s).
    for (const char* estimator : {"madgwick", "tilt"}) {
        const BoardLegResult r = run_board_leg(estimator, 0.02, 0.0);
        ASSERT_GT(r.first_stationary_s, 0.0) << estimator;
        EXPECT_GE(r.first_stationary_s, r.stop_s) << estimator;
        EXPECT_LT(r.first_stationary_s - r.stop_s, 0.6) << estimator << ": a detector window and a little, not the override";
        EXPECT_EQ(r.moving_called_still, 0) << estimator;
    }
}

TEST(Navigator, BoardCruiseThatLooksStillIsNoStopEvenWhenTheEstimatorsTiltIsOff) {
    // What the plausibility test is for: at a steady 2 m/s the specific force is gravity alone and
    // the detector says still; for min_still_to_override_s the speed must keep it from being a
    // stop, whatever the estimator's tilt (the test's own tilt is the corner rest's).
    for (const char* estimator : {"madgwick", "tilt"}) {
        for (const double cross_axis : {0.0, 0.02, -0.02}) {
            const BoardLegResult r = run_board_leg(estimator, cross_axis, 1.2);
            EXPECT_EQ(r.moving_called_still, 0) << estimator << " cross-axis " << cross_axis;
            EXPECT_GE(r.first_stationary_s, r.stop_s) << estimator << " cross-axis " << cross_axis;
        }
    }
}

TEST(Navigator, OnlyTheBoardProfileAssumesALevelStart) {
    EXPECT_GT(strapdown_params(Vehicle::board, 20.0).level_start_max_tilt_rad, 0.0);
    EXPECT_EQ(strapdown_params(Vehicle::foot, 20.0).level_start_max_tilt_rad, 0.0);
    EXPECT_EQ(strapdown_params(Vehicle::free, 20.0).level_start_max_tilt_rad, 0.0);
    // ... and only a board with its magnetometer defaults to a single-sample estimator.
    EXPECT_EQ(default_estimator_for(Vehicle::board, true), "tilt");
    EXPECT_EQ(default_estimator_for(Vehicle::board, false), "madgwick");
    EXPECT_EQ(default_estimator_for(Vehicle::foot, true), "madgwick");
    EXPECT_EQ(default_estimator_for(Vehicle::free, true), "madgwick");
}

}  // namespace
}  // namespace reckon
