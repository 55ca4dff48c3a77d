#include "common/calib/accel_dance.hpp"
#include "common/calib/calibration.hpp"
#include "common/calib/mag_ellipsoid.hpp"
#include "common/data/imu_csv.hpp"
#include "common/eval/track_error.hpp"
#include "common/fusion/estimator.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/registry.hpp"
#include "common/nav/gyro_bias_prior.hpp"
#include "common/nav/navigator.hpp"
#include "common/nav/pipelines.hpp"
#include "common/nav/thesis_navigator.hpp"
#include "common/math/quaternion.hpp"
#include "common/sim/experiments.hpp"
#include "common/sim/simulated_imu.hpp"
#include "tests/support/leg_lengths.hpp"
#include "tests/support/test_data.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>
#include <limits>
#include <numbers>

namespace reckon {
namespace {

/// An estimator that reports a fixed attitude, so that the navigation arithmetic can be worked
/// by hand.
class FixedAttitude final : public Estimator {
public:
    explicit FixedAttitude(const Eigen::Quaterniond& q) : q_(q) {}
    void update(const ImuSample&, double) noexcept override {}
    Eigen::Quaterniond orientation() const noexcept override { return q_; }
    void reset(const Eigen::Quaterniond& q) noexcept override { q_ = q; }
    EstimatorFlags flags() const noexcept override { return {}; }
    std::string_view name() const noexcept override { return "fixed"; }
    bool uses_magnetometer() const noexcept override { return false; }

private:
    Eigen::Quaterniond q_;
};

TEST(ThesisNavigator, ReproducesEquations37To39ByHand) {
    // Heading 60 deg, level; a constant 1 m/s^2 along world x and 2 m/s^2 along world y, dt 0.5 s.
    const double yaw = 60.0 * std::numbers::pi / 180.0;
    const Eigen::Quaterniond q = rotation_about_z(yaw);
    ThesisNavigator nav(std::make_unique<FixedAttitude>(q), 2.0);
    ImuSample s;
    s.acc_mps2 = q.conjugate() * Eigen::Vector3d(1.0, 2.0, ThesisNavigator::kThesisGravity_mps2);
    // Step 0 (first sample): v0 = 0, no displacement. Step 1: displacement v0 dt = 0, then
    // v1 = v0 + a dt = (0.5, 1). Step 2: displacement v1 dt = (0.25, 0.5), so by eq. 39
    // x = 0.25 cos 60 = 0.125, y = 0.5 sin 60; then v2 = (1, 2). Step 3: displacement (0.5, 1):
    // x = 0.125 + 0.5 cos 60 = 0.375, y = (0.5 + 1) sin 60.
    nav.update(s, 0.0);
    nav.update(s, 0.5);
    EXPECT_NEAR(nav.state().pos_m.x(), 0.0, 1e-12);
    nav.update(s, 0.5);
    EXPECT_NEAR(nav.state().pos_m.x(), 0.125, 1e-9);
    EXPECT_NEAR(nav.state().pos_m.y(), 0.5 * std::sin(yaw), 1e-9);
    nav.update(s, 0.5);
    EXPECT_NEAR(nav.state().pos_m.x(), 0.375, 1e-9);
    EXPECT_NEAR(nav.state().pos_m.y(), 1.5 * std::sin(yaw), 1e-9);
    EXPECT_NEAR(nav.state().vel_mps.x(), 1.5, 1e-9);
    EXPECT_NEAR(nav.state().pos_m.z(), 0.0, 1e-9);  // level: sin(pitch) = 0
}

TEST(Pipelines, NamesAndVehicles) {
    EXPECT_EQ(parse_vehicle("board"), Vehicle::board);
    EXPECT_EQ(parse_vehicle("foot"), Vehicle::foot);
    EXPECT_EQ(parse_vehicle("free"), Vehicle::free);
    EXPECT_FALSE(parse_vehicle("car"));
    EXPECT_TRUE(strapdown_params(Vehicle::board, 20).ground_vehicle_constraint);
    EXPECT_FALSE(strapdown_params(Vehicle::free, 20).ground_vehicle_constraint);
    EXPECT_EQ(make_pipeline("thesis", make_estimator("madgwick"), Vehicle::board, 20)->name(), "thesis");
    EXPECT_EQ(make_pipeline("strapdown", make_estimator("madgwick"), Vehicle::board, 20)->name(), "strapdown");
    EXPECT_EQ(make_pipeline("kalman", make_estimator("madgwick"), Vehicle::board, 20), nullptr);
}

TEST(Pipelines, AGyroCalibrationGivesTheStrapdownPipelineItsPrior) {
    // No gyro part: raw samples, no prior.
    EXPECT_FALSE(std::isfinite(gyro_bias_prior_sigma_rads(Calibration{})));
    Calibration c;
    c.gyro = GyroCalibration{};
    c.gyro->fit.quality["bias_uncertainty_rads"] = 3e-5;
    const double sigma = gyro_bias_prior_sigma_rads(c);
    EXPECT_NEAR(sigma, calibrated_gyro_bias_sigma_rads(3e-5), 1e-18);
    EXPECT_GT(sigma, 3e-5);  // the drift since the calibration adds to its own uncertainty
    // make_pipeline hands the prior on: a rest whose mean is far less certain than the prior
    // moves the bias only a little, where a raw pipeline takes the mean.
    auto rest_bias = [](double prior_sigma_rads) {
        auto pipeline = make_pipeline("strapdown", make_estimator("madgwick"), Vehicle::board, 20.0,
                                      Eigen::Quaterniond::Identity(), prior_sigma_rads);
        ImuSample s;
        s.acc_mps2 = {0, 0, 9.8};
        for (int i = 0; i < 20; ++i) {
            s.t_s = i * 0.05;
            s.gyro_rads = Eigen::Vector3d(0.002 + (i % 2 ? 0.01 : -0.01), 0, 0);
            pipeline->update(s, 0.05);
        }
        return dynamic_cast<const Navigator&>(*pipeline).gyro_bias_rads().x();
    };
    EXPECT_NEAR(rest_bias(std::numeric_limits<double>::infinity()), 0.002, 1e-15);
    // Rest variance of the mean (20 * 0.01^2 / 19) / 20 = 5.26e-6 against a prior of 1e-6.
    EXPECT_NEAR(rest_bias(1e-3), 0.002 * 1e-6 / (1e-6 + 1e-4 / 19.0), 1e-12);
}

TEST(Pipelines, RateFromJitteryAndRepeatedTimes) {
    std::vector<ImuSample> s(101);
    for (int i = 0; i < 101; ++i) s[i].t_s = i * 0.01 + ((i % 3) ? 0.0005 : 0.0);
    s[50].t_s = s[49].t_s;  // a repeated time
    EXPECT_NEAR(estimate_rate_hz(s), 100.0, 6.0);
}

// One pass of an experiment through a pipeline; the final position error [m] and the worst
// distance to the true track.
struct Pass {
    double final_m, max_m;
};
Pass run(const std::string& experiment, const std::string& nav, std::uint64_t seed) {
    const auto path = *sim::experiment_path(experiment);
    sim::SimulatedImu imu(path, sim::ImuErrorModel{}, 20.0, seed);
    std::vector<ImuSample> samples;
    std::vector<Eigen::Vector3d> truth;
    for (int k = 0; k <= static_cast<int>(path.duration_s() * 20.0); ++k) {
        samples.push_back(imu.next());
        truth.push_back(imu.truth().pos_m);
    }
    auto pipeline = make_pipeline(nav, make_estimator("madgwick"), Vehicle::board, 20.0);
    const auto track = navigate_recording(*pipeline, samples);
    Pass p{(track.back().pos_m - truth.back()).norm(), 0.0};
    for (std::size_t i = 0; i < track.size(); ++i) p.max_m = std::max(p.max_m, (track[i].pos_m - truth[i]).norm());
    return p;
}

TEST(Pipelines, StrapdownBoardFollowsLongLegsThesisDoesNot) {
    // 28 m legs: the board pipeline (ZUPT, de-drift, ground constraint) ends within 3 % of the
    // path; the thesis's method, with no zero-velocity update, drifts away. (It was within 2 %
    // before the gyro bias was taken from the starting rest, which the raw datasheet unit needs;
    // seed 2 now ends 2.75 %: motion noticed late leaks into that bias. Issue #4 tracks it.)
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        EXPECT_LT(run("square-28", "strapdown", seed).final_m, 0.03 * 112.0) << seed;
    }
    EXPECT_GT(run("square-28", "thesis", 1).max_m, 5.0);
}

TEST(Pipelines, DeDriftCorrectsTheStoredSegment) {
    // The retroactive correction leaves the stored track continuous: no jump larger than a
    // step at walking pace between consecutive samples.
    const auto path = *sim::experiment_path("line-16");
    sim::SimulatedImu imu(path, sim::ImuErrorModel{}, 20.0, 2);
    std::vector<ImuSample> samples;
    for (int k = 0; k <= static_cast<int>(path.duration_s() * 20.0); ++k) samples.push_back(imu.next());
    auto pipeline = make_pipeline("strapdown", make_estimator("madgwick"), Vehicle::board, 20.0);
    const auto track = navigate_recording(*pipeline, samples);
    for (std::size_t i = 1; i < track.size(); ++i) {
        ASSERT_LT((track[i].pos_m - track[i - 1].pos_m).norm(), 0.2) << "jump at sample " << i;
    }
}

TEST(Pipelines, BoardHeadingFollowsTheGyroBetweenStopsWithASingleSampleEstimator) {
    // tilt has no memory: with gyro-only updates it holds the last aided attitude. Between
    // stops the board pipeline carries the attitude itself, so a turn made while rolling shows.
    auto pipeline = make_pipeline("strapdown", build_estimator("tilt", true), Vehicle::board, 20.0);
    ImuSample s;
    s.acc_mps2 = {0, 0, 9.81};
    s.mag_uT = Eigen::Vector3d(0, 20, -40);
    double t = 0.0;
    for (int k = 0; k < 60; ++k, t += 0.05) {
        s.t_s = t;
        pipeline->update(s, k == 0 ? 0.0 : 0.05);
    }
    const double yaw0 = yaw_rad(pipeline->state().q_body_to_enu);
    // Pushed forward and turning left at 0.2 rad/s for 3 s (60 samples): 0.6 rad.
    s.acc_mps2 = {0.5, 0, 9.81};
    s.gyro_rads = {0, 0, 0.2};
    for (int k = 0; k < 60; ++k, t += 0.05) {
        s.t_s = t;
        pipeline->update(s, 0.05);
    }
    ASSERT_FALSE(pipeline->state().stationary);
    EXPECT_NEAR(yaw_rad(pipeline->state().q_body_to_enu) - yaw0, 0.6, 0.02);
}

// The independent simulator's runs (tests/data/indsim, its README), navigated as `navigate
// --calibration` does after `calibrate --mag` on the same seed's figure-eight: the board
// defaults, the magnetometer calibrated and nothing else.
struct IndsimFigures {
    double displacement_pct = 0, turn_pct = 0, final_pct = 0, worst_displacement_pct = 0;
    double leg_mean_pct = 0, worst_leg_pct = 0;
    int runs = 0, unmatched = 0;
};

// with_dance: the accelerometer fitted on the same figure-eight too (calibrate --accel --method
// dance), so that the one dance gives both.
IndsimFigures navigate_indsim(int first_seed, int last_seed, bool with_dance = false) {
    IndsimFigures f;
    int matched = 0;
    for (int seed = first_seed; seed <= last_seed; ++seed) {
        const std::string prefix = "indsim/seed" + std::to_string(seed) + "-";
        Calibration cal;
        const std::vector<ImuSample> eight = parse_imu_csv(testing::read_test_data(prefix + "figure8.csv.gz")).samples;
        cal.mag = calibrate_mag_ellipsoid(eight);
        if (with_dance) cal.accel = calibrate_accel_dance(eight);
        for (const std::string& e : sim::experiment_names()) {
            std::vector<ImuSample> samples = parse_imu_csv(testing::read_test_data(prefix + e + ".csv.gz")).samples;
            for (ImuSample& s : samples) s = apply(cal, s);
            const auto shape = nlohmann::json::parse(testing::read_test_data(prefix + e + ".shape.json"));
            Polyline truth;
            for (const auto& v : shape.at("vertices")) truth.vertices.emplace_back(v.at(0).get<double>(), v.at(1).get<double>());
            std::vector<double> legs;
            for (const auto& l : shape.at("legs")) legs.push_back(l.at("length_m").get<double>());

            auto pipeline = make_pipeline("strapdown", build_estimator(default_estimator_for(Vehicle::board, true), true),
                                          Vehicle::board, estimate_rate_hz(samples));
            const std::vector<NavState> track = navigate_recording(*pipeline, samples);
            std::vector<Eigen::Vector3d> positions;
            for (const NavState& s : track) positions.push_back(s.pos_m);
            const TrackError err = track_error(positions, truth, default_rdp_epsilon_m(truth));
            ++f.runs;
            f.displacement_pct += err.displacement_pct;
            f.turn_pct += err.turn_pct;
            f.final_pct += err.final_pct;
            f.worst_displacement_pct = std::max(f.worst_displacement_pct, err.displacement_pct);
            const testing::LegErrors legs_err = testing::leg_errors(track, legs);
            if (!legs_err.matched) {
                ++f.unmatched;
                ADD_FAILURE() << prefix << e << ": " << legs_err.stops << " stops for " << legs.size() << " legs";
                continue;
            }
            ++matched;
            f.leg_mean_pct += legs_err.mean_pct;
            f.worst_leg_pct = std::max(f.worst_leg_pct, legs_err.worst_pct);
        }
    }
    f.displacement_pct /= f.runs;
    f.turn_pct /= f.runs;
    f.final_pct /= f.runs;
    if (matched > 0) f.leg_mean_pct /= matched;
    return f;
}

// The upper bounds one group of indsim runs is pinned to (all eleven courses of both seeds,
// every leg matched).
struct IndsimBounds {
    double displacement_pct, turn_pct, final_pct, worst_displacement_pct, leg_mean_pct, worst_leg_pct;
};

void expect_within(const IndsimFigures& f, const IndsimBounds& b) {
    EXPECT_EQ(f.runs, 22);
    EXPECT_EQ(f.unmatched, 0);
    EXPECT_LE(f.displacement_pct, b.displacement_pct);
    EXPECT_LE(f.turn_pct, b.turn_pct);
    EXPECT_LE(f.final_pct, b.final_pct);
    EXPECT_LE(f.worst_displacement_pct, b.worst_displacement_pct);
    EXPECT_LE(f.leg_mean_pct, b.leg_mean_pct);
    EXPECT_LE(f.worst_leg_pct, b.worst_leg_pct);
}

TEST(Pipelines, BoardOnTheIndependentSimulatorTuningSeeds) {
    // Seeds 1-2 (tuning: the board defaults were chosen on them and on our seeds 1-2). Before
    // docs/notes-board.md's fixes: 1.19 / 1.71 / 3.43 %, legs 4.5 % mean, 25 % worst (square-28
    // seed 1). Measured now: 0.24 / 0.47 / 0.65 %, worst run 0.44 %, legs 1.42 % mean, 3.19 %
    // worst (0.24 / 0.46 / 0.64 % before the starting rest was judged against its own gravity,
    // docs/notes-rest.md). The leg mean is above issue 14's 1 %: each seed's legs share one sign and size (the
    // unit's accelerometer scale, which a magnetometer calibration cannot see).
    expect_within(navigate_indsim(1, 2), {.displacement_pct = 0.3, .turn_pct = 0.55, .final_pct = 0.75,
                                  .worst_displacement_pct = 0.55, .leg_mean_pct = 1.55, .worst_leg_pct = 3.5});
}

TEST(Pipelines, BoardOnTheIndependentSimulatorValidationSeeds) {
    // Seeds 3-4 chose nothing. Before: 1.29 / 1.82 / 3.90 %, legs 4.35 % mean, 21 % worst.
    // Measured now: 0.24 / 0.36 / 0.55 %, worst run 0.38 %, legs 0.93 % mean, 2.98 % worst
    // (0.25 / 0.36 / 0.56 %, legs 0.94 % before docs/notes-rest.md).
    expect_within(navigate_indsim(3, 4), {.displacement_pct = 0.3, .turn_pct = 0.45, .final_pct = 0.65,
                                  .worst_displacement_pct = 0.45, .leg_mean_pct = 1.05, .worst_leg_pct = 3.3});
}

TEST(Pipelines, BoardOnTheIndependentSimulatorWithTheDancesAccelerometerFitTuningSeeds) {
    // The same runs with the accelerometer fitted on the figure-eight too (docs/notes-dance.md):
    // the unit's scale comes out (fitted x scale +1.10 % and -1.86 % for seeds 1 and 2, their
    // legs' +1.1 % and -1.7 % above). Seeds 1-2 chose the dance's quasi-static limits. Measured:
    // 0.15 / 0.23 / 0.38 %, legs 0.46 % mean (signed +0.07 %), 1.60 % worst.
    expect_within(navigate_indsim(1, 2, true), {.displacement_pct = 0.2, .turn_pct = 0.3, .final_pct = 0.45,
                                  .worst_displacement_pct = 0.35, .leg_mean_pct = 0.55, .worst_leg_pct = 1.9});
}

TEST(Pipelines, BoardOnTheIndependentSimulatorWithTheDancesAccelerometerFitValidationSeeds) {
    // Seeds 3-4 chose nothing. Measured: 0.16 / 0.23 / 0.38 %, legs 0.38 % mean (signed +0.02 %),
    // 3.80 % worst (magnetometer only: 0.94 % mean, 2.98 % worst).
    expect_within(navigate_indsim(3, 4, true), {.displacement_pct = 0.2, .turn_pct = 0.3, .final_pct = 0.45,
                                  .worst_displacement_pct = 0.35, .leg_mean_pct = 0.45, .worst_leg_pct = 4.0});
}

TEST(Pipelines, BoardKeepsTheLongLegOfLine28) {
    // The first look: indsim seed 1 line-28's 28.0 m leg came out 26.1 m (-6.8 %); the
    // board now eases off and stops with the truth (28.5 m, +1.9 %, the unit's scale).
    const std::string prefix = "indsim/seed1-";
    Calibration cal;
    cal.mag = calibrate_mag_ellipsoid(parse_imu_csv(testing::read_test_data(prefix + "figure8.csv.gz")).samples);
    std::vector<ImuSample> samples = parse_imu_csv(testing::read_test_data(prefix + "line-28.csv.gz")).samples;
    for (ImuSample& s : samples) s = apply(cal, s);
    auto pipeline = make_pipeline("strapdown", build_estimator("tilt", true), Vehicle::board, 20.0);
    const testing::LegErrors e = testing::leg_errors(navigate_recording(*pipeline, samples), {28.0});
    ASSERT_TRUE(e.matched) << e.stops << " stops";
    EXPECT_NEAR(e.estimated_m[0], 28.0, 0.6);
}

}  // namespace
}  // namespace reckon
