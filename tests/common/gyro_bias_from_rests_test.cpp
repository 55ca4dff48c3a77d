#include "common/fusion/estimator_registry.hpp"
#include "common/nav/gyro_bias_from_rests.hpp"
#include "common/nav/pipelines.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace reckon {
namespace {

constexpr double kRate_hz = 200.0;

struct Walk {
    double start_rest_s = 0.0;  ///< a true rest first
    double creep_s = 0.0;       ///< then the foot creeping into its first step for this long
    double strides = 10;        ///< one stride a second: 0.6 s swing, 0.4 s stance
    double end_rest_s = 3.0;    ///< and a final rest
    /// Lag-1 autocorrelation of the gyro noise (AR(1) at the sample rate, same variance): a real
    /// IMU's internal low-pass filter (x-io's NGIMU at 400 Hz reads 0.9); 0: white.
    double gyro_noise_correlation = 0.0;
    /// The first `settle_s` of the final rest the foot still settles: a rate about x and y that
    /// falls from this value to 0 (x-io's final rest: 0.3 deg/s on average) [rad/s].
    double settle_rads = 0.0;
    double settle_s = 0.0;
};

// A foot-mounted IMU at 200 Hz with MPU-9250-class noise: an optional true rest, an optional creep
// (the rate about z and x growing from 0 to 0.03 and 0.01 rad/s: per sample as still as a rest,
// 1-2 deg/s), strides, a final rest; the gyro reads `bias(t)` on top of the motion.
std::vector<ImuSample> make_walk(const Walk& w, const std::function<Eigen::Vector3d(double)>& bias) {
    std::mt19937 rng(7);
    std::normal_distribution<double> gyro_noise(0.0, 0.002), acc_noise(0.0, 0.02);
    std::vector<ImuSample> out;
    const double walk_start = w.start_rest_s + w.creep_s;
    const double walk_end = walk_start + w.strides;
    const double end = walk_end + w.end_rest_s;
    const double rho = w.gyro_noise_correlation;
    Eigen::Vector3d correlated{0, 0, 0};
    for (int i = 0; i * (1.0 / kRate_hz) < end; ++i) {
        const double t = i / kRate_hz;
        Eigen::Vector3d gyro{0, 0, 0};
        if (t >= walk_end && t < walk_end + w.settle_s) {
            const double u = (t - walk_end) / w.settle_s;
            gyro = Eigen::Vector3d(w.settle_rads * (1.0 - u), w.settle_rads * (1.0 - u), 0.0);
        }
        Eigen::Vector3d acc{0, 0, 9.81};
        if (t >= w.start_rest_s && t < walk_start) {
            const double u = (t - w.start_rest_s) / w.creep_s;
            gyro = Eigen::Vector3d(0.01 * u, 0.0, 0.03 * u);
        } else if (t >= walk_start && t < walk_end) {
            const double phase = std::fmod(t - walk_start, 1.0);
            if (phase < 0.6) {
                const double s = std::sin(std::numbers::pi * phase / 0.6);
                gyro = Eigen::Vector3d(0.3 * s, 4.0 * s, 0.2 * s);
                acc = Eigen::Vector3d(6.0 * std::sin(2.0 * std::numbers::pi * phase / 0.6), 0.0, 9.81 + 4.0 * s);
            }
        }
        ImuSample s;
        s.t_s = t;
        const Eigen::Vector3d white(gyro_noise(rng), gyro_noise(rng), gyro_noise(rng));
        correlated = rho * correlated + std::sqrt(1.0 - rho * rho) * white;  // = white for rho 0
        s.gyro_rads = gyro + bias(t) + correlated;
        s.acc_mps2 = acc + Eigen::Vector3d(acc_noise(rng), acc_noise(rng), acc_noise(rng));
        out.push_back(s);
    }
    return out;
}

NavigatorParams foot_params() { return strapdown_params(Vehicle::foot, kRate_hz); }

TEST(GyroBiasFromRests, CreepingStartTakesTheBiasFromTheFinalRest) {
    // walk_b's case: the recording begins with the foot already creeping. Its "rest" reads the
    // creep's mean on top of the bias; the final rest reads the bias alone.
    const Eigen::Vector3d b(0.004, -0.006, 0.008);
    Walk w;
    w.creep_s = 0.5;
    const std::vector<ImuSample> samples = make_walk(w, [&](double) { return b; });
    const auto leading = edge_rest_gyro_bias(samples, foot_params(), false);
    ASSERT_TRUE(leading);
    // The starting rest alone (today's rule, the live node's) is off by most of the creep.
    EXPECT_GT(std::abs(leading->mean_rads.z() - b.z()), 0.005);
    // Its block means wander: the still test refutes it, and it knows the bias only within that.
    EXPECT_FALSE(leading->white);
    const auto bias = gyro_bias_from_rests(samples, foot_params());
    ASSERT_TRUE(bias);
    ASSERT_EQ(bias->rests().size(), 2u);
    EXPECT_TRUE(bias->rests()[1].white);
    for (const double t : {0.0, 5.0, samples.back().t_s}) {
        EXPECT_LT((bias->at(t) - b).cwiseAbs().maxCoeff(), 0.0005) << t;
    }
}

TEST(GyroBiasFromRests, LongRestOfCorrelatedNoiseOutweighsAShortSettlingOne) {
    // The x-io loop's case: a 10 s starting rest whose readings are correlated (an IMU's own
    // filter, lag-1 autocorrelation 0.9) and a 0.5 s final rest in which the foot still settles
    // (0.3 deg/s on x and y on average; with the last stance before it, 0.85 s of "rest"). Both
    // fail the white-noise test; weighed by their wander alone (the rule before) the long rest
    // seemed to know the bias to 0.0017 rad/s, barely better than the short one, and the bias
    // came out 0.0005 rad/s off. The long rest knows it to about 0.0002 rad/s (its batch means'
    // scatter / 10): it must win, at the end of the walk as at its start.
    const Eigen::Vector3d b(0.003, -0.002, 0.001);
    Walk w;
    w.start_rest_s = 10.0;
    w.strides = 20;
    w.end_rest_s = 0.5;
    w.gyro_noise_correlation = 0.9;
    w.settle_rads = 0.0105;
    w.settle_s = 0.5;
    const std::vector<ImuSample> samples = make_walk(w, [&](double) { return b; });
    const auto bias = gyro_bias_from_rests(samples, foot_params());
    ASSERT_TRUE(bias);
    ASSERT_EQ(bias->rests().size(), 2u);
    EXPECT_FALSE(bias->rests()[0].white);  // correlated readings fail the white-noise test
    // The long rest knows the bias far better than the short one does about the settling axes.
    const Eigen::Vector3d& settling = bias->rests()[1].mean_variance_rads2;
    EXPECT_LT(bias->rests()[0].mean_variance_rads2.maxCoeff(), 0.05 * std::min(settling.x(), settling.y()));
    for (const double t : {0.0, 20.0, samples.back().t_s}) {
        EXPECT_LT((bias->at(t) - b).cwiseAbs().maxCoeff(), 0.0003) << t;  // measured 0.00015 (before: 0.00049)
    }
}

TEST(GyroBiasFromRests, DriftingBiasIsInterpolatedBetweenCleanRests) {
    // A bias that drifts by 0.003 rad/s over a 100 s walk between two clean 4 s rests: the
    // starting rest alone keeps its start value to the end; the two rests follow the drift.
    const Eigen::Vector3d b0(0.002, 0.001, -0.004);
    const Eigen::Vector3d drift(0.0, 0.0, 0.003);
    Walk w;
    w.start_rest_s = 4.0;
    w.strides = 100;
    w.end_rest_s = 4.0;
    const double end = w.start_rest_s + w.strides + w.end_rest_s;
    const auto truth = [&](double t) -> Eigen::Vector3d { return b0 + drift * (t / end); };
    const std::vector<ImuSample> samples = make_walk(w, truth);
    const auto bias = gyro_bias_from_rests(samples, foot_params());
    ASSERT_TRUE(bias);
    ASSERT_EQ(bias->rests().size(), 2u);
    EXPECT_TRUE(bias->rests()[0].white);
    EXPECT_TRUE(bias->rests()[1].white);
    // Each end follows its own rest, and in between the estimate moves with the drift: within
    // a fifth of the drift so far at a quarter, half and three quarters of the walk (the bias
    // is weighed as a random walk, so between rests it leans towards the nearer one, less than
    // a straight line would).
    for (const double t : {0.0, 0.25 * end, 0.5 * end, 0.75 * end, end}) {
        const double err = std::abs(bias->at(t).z() - truth(t).z());
        EXPECT_LT(err, 0.2 * drift.z()) << t;
        EXPECT_LT(std::abs(bias->at(t).x() - b0.x()), 0.0003) << t;
    }
    EXPECT_NEAR(bias->at(end).z() - bias->at(0.0).z(), drift.z(), 0.3 * drift.z());
}

TEST(GyroBiasFromRests, WeighsRestsByHowWellTheyKnowTheBiasAndByTime) {
    RestGyroBias early;
    early.start_t_s = 0.0;
    early.end_t_s = 2.0;
    early.mean_rads = Eigen::Vector3d::Constant(1.0);
    early.mean_variance_rads2 = Eigen::Vector3d::Constant(1.0);
    RestGyroBias late = early;
    late.start_t_s = 100.0;
    late.end_t_s = 102.0;
    late.mean_rads = Eigen::Vector3d::Constant(3.0);
    late.mean_variance_rads2 = Eigen::Vector3d::Constant(3.0);
    // No walk: inverse-variance weights 3:1 at every time.
    const GyroBiasFromRests still({early, late}, std::numeric_limits<double>::infinity(), 0.0);
    EXPECT_NEAR(still.at(50.0).x(), 1.5, 1e-12);
    EXPECT_NEAR(still.at(-5.0).x(), 1.5, 1e-12);
    // A walk of 1 per second: at t the weights are 1 / (1 + |t - 2|) and 1 / (3 + |100 - t|).
    const GyroBiasFromRests walking({early, late}, std::numeric_limits<double>::infinity(), 1.0);
    const double w1 = 1.0 / (1.0 + 48.0), w2 = 1.0 / (3.0 + 50.0);
    EXPECT_NEAR(walking.at(50.0).x(), (w1 * 1.0 + w2 * 3.0) / (w1 + w2), 1e-12);
    EXPECT_NEAR(walking.at(1.0).x(), (1.0 + 3.0 / 102.0) / (1.0 + 1.0 / 102.0), 1e-12);  // inside the early rest
    // A finite prior (calibrated samples) is one more measurement, of 0, with its variance.
    const GyroBiasFromRests with_prior({early}, 1.0, 0.0);
    EXPECT_NEAR(with_prior.at(0.0).x(), 0.5, 1e-12);
    // A rest that knows the bias exactly wins outright inside it.
    RestGyroBias exact = early;
    exact.mean_variance_rads2.setZero();
    EXPECT_NEAR(GyroBiasFromRests({exact, late}, 1.0, 0.0).at(1.0).x(), 1.0, 1e-12);
}

TEST(GyroBiasFromRests, CleanRestsThatDisagreeShowADriftAndAreInterpolated) {
    RestGyroBias early;
    early.start_t_s = 0.0;
    early.end_t_s = 2.0;
    early.mean_rads = Eigen::Vector3d::Constant(1.0);
    early.mean_variance_rads2 = Eigen::Vector3d::Constant(1e-6);
    RestGyroBias late = early;
    late.start_t_s = 100.0;
    late.end_t_s = 102.0;
    late.mean_rads = Eigen::Vector3d::Constant(3.0);
    late.mean_variance_rads2 = Eigen::Vector3d::Constant(4e-6);
    // Both pass the still test and differ by 2, far beyond their noise: the bias drifted, and
    // is interpolated (given the order they come in or not).
    const GyroBiasFromRests clean({late, early}, std::numeric_limits<double>::infinity(), 0.0);
    EXPECT_NEAR(clean.at(51.0).x(), 2.0, 1e-3);
    EXPECT_NEAR(clean.at(26.5).x(), 1.5, 1e-3);
    EXPECT_NEAR(clean.at(0.0).x(), 1.0, 1e-3);
    EXPECT_NEAR(clean.at(102.0).x(), 3.0, 1e-3);
    // One of them refuted: its disagreement is no evidence of drift (q stays the sensor's, 0
    // here): inverse-variance weights 4:1 at every time.
    late.white = false;
    const GyroBiasFromRests refuted({early, late}, std::numeric_limits<double>::infinity(), 0.0);
    EXPECT_NEAR(refuted.at(51.0).x(), 1.4, 1e-9);
    EXPECT_NEAR(refuted.at(102.0).x(), 1.4, 1e-9);
}

TEST(GyroBiasFromRests, NoRestNoSchedule) {
    // The recording starts and ends in motion: no rest to learn from, and the Navigator's own
    // starting rest stays in charge.
    Walk w;
    w.end_rest_s = 0.0;
    std::vector<ImuSample> samples = make_walk(w, [](double) { return Eigen::Vector3d(0.01, 0, 0); });
    // Start and end mid-swing (the last stride's stance is a rest too: cut it off).
    samples.erase(samples.begin(), samples.begin() + 20);
    samples.resize(samples.size() - static_cast<std::size_t>(0.7 * kRate_hz));
    EXPECT_FALSE(gyro_bias_from_rests(samples, foot_params()));
    EXPECT_FALSE(gyro_bias_from_rests({}, foot_params()));
}

TEST(GyroBiasFromRests, RestOfAnAccelerometerOffScaleIsARest) {
    // A board at 20 Hz whose accelerometer reads 2.4 % low (the MPU-9250 allows 3 %): judged
    // against standard gravity its first window would be "moving"; against its own it is still.
    const NavigatorParams p = strapdown_params(Vehicle::board, 20.0);
    const Eigen::Vector3d b(0.01, -0.07, 0.002);
    std::vector<ImuSample> samples;
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.002);
    for (int i = 0; i < 200; ++i) {
        ImuSample s;
        s.t_s = i * 0.05;
        const bool pushing = s.t_s >= 3.0 && s.t_s < 6.0;
        s.gyro_rads = b + Eigen::Vector3d(noise(rng), noise(rng), pushing ? 0.3 : noise(rng));
        s.acc_mps2 = Eigen::Vector3d(pushing ? 1.5 : noise(rng), noise(rng), 9.57 + noise(rng));
        samples.push_back(s);
    }
    const auto leading = edge_rest_gyro_bias(samples, p, false);
    ASSERT_TRUE(leading);
    EXPECT_GT(leading->end_t_s, 1.5);  // the rest lasts 3 s; its last 0.8 s (the look-back) are left out
    EXPECT_LT(leading->end_t_s, 3.0);
    EXPECT_LT((leading->mean_rads - b).cwiseAbs().maxCoeff(), 0.002);
}

TEST(GyroBiasFromRests, StillRecordingIsOneRestAndNonFiniteSamplesAreSkipped) {
    Walk w;
    w.strides = 0;
    w.end_rest_s = 2.0;
    const Eigen::Vector3d b(0.01, -0.02, 0.005);
    std::vector<ImuSample> samples = make_walk(w, [&](double) { return b; });
    samples[100].gyro_rads.x() = std::numeric_limits<double>::quiet_NaN();
    samples[200].acc_mps2.z() = std::numeric_limits<double>::infinity();
    const auto bias = gyro_bias_from_rests(samples, foot_params());
    ASSERT_TRUE(bias);
    ASSERT_EQ(bias->rests().size(), 1u);
    EXPECT_EQ(bias->rests()[0].samples, samples.size() - 2);
    EXPECT_LT((bias->at(1.0) - b).cwiseAbs().maxCoeff(), 0.0005);
}

TEST(GyroBiasFromRests, OfflineNavigationTakesTheBiasFromTheRestsOnlyWhenAsked) {
    // navigate on the creeping start: with `rests` the heading the walk ends with is the one the
    // true bias gives; with `start` (the live node's rule) it is off by the creep's mean about z
    // over the walk (about 0.007 rad/s for 13 s: 5 deg).
    const Eigen::Vector3d b(0.004, -0.006, 0.008);
    Walk w;
    w.creep_s = 0.5;
    const std::vector<ImuSample> samples = make_walk(w, [&](double) { return b; });
    const auto yaw = [](const NavState& s) {
        const Eigen::Vector3d x = s.q_body_to_enu * Eigen::Vector3d::UnitX();
        return std::atan2(x.y(), x.x());
    };
    const auto final_yaw = [&](GyroBiasSource source) {
        return yaw(navigate_offline("strapdown", build_estimator("madgwick", false), Vehicle::foot, samples, source)
                       .back());
    };
    // The truth: the same Navigator given the true bias.
    NavigatorParams p = foot_params();
    p.learn_starting_rest_gyro_bias = false;
    std::vector<ImuSample> unbiased = samples;
    for (ImuSample& s : unbiased) s.gyro_rads -= b;
    Navigator truth(build_estimator("madgwick", false), p);
    const double truth_yaw = yaw(navigate_recording(truth, unbiased).back());
    EXPECT_LT(std::abs(final_yaw(GyroBiasSource::rests) - truth_yaw), 0.005);
    EXPECT_GT(std::abs(final_yaw(GyroBiasSource::start) - truth_yaw), 0.05);
    EXPECT_EQ(default_gyro_bias_source(Vehicle::foot), GyroBiasSource::rests);
    EXPECT_EQ(parse_gyro_bias_source("start"), GyroBiasSource::start);
    EXPECT_EQ(parse_gyro_bias_source("rests"), GyroBiasSource::rests);
    EXPECT_FALSE(parse_gyro_bias_source("end"));
}

}  // namespace
}  // namespace reckon
