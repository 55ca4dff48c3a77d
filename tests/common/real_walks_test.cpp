#include "common/data/imu_csv.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/nav/pipelines.hpp"
#include "tests/support/test_data.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace reckon {
namespace {

// The foot-mounted walks of tests/data/real (see its README), navigated as
// `navigate --vehicle foot --no-mag` does: the foot profile, the IMU-only estimator.
constexpr const char* kFootAlgorithm = "madgwick";

ImuRecording read_walk(const std::string& file) { return parse_imu_csv(testing::read_test_data("real/" + file)); }

std::vector<NavState> navigate_foot(const ImuRecording& rec,
                                    double gyro_bias_prior_sigma_rads = std::numeric_limits<double>::infinity()) {
    auto pipeline = make_pipeline("strapdown", build_estimator(kFootAlgorithm, false), Vehicle::foot,
                                  estimate_rate_hz(rec.samples), Eigen::Quaterniond::Identity(),
                                  gyro_bias_prior_sigma_rads);
    return navigate_recording(*pipeline, rec.samples);
}

struct TrackError {
    double armse_m = 0.0;      ///< PyShoe's metric: mean over time of sqrt(mean over x, y of err^2)
    double late_median_m = 0.0;  ///< median horizontal error over the last quarter of the trial
    std::size_t points = 0;    ///< samples with a truth position
};

/// The PyShoe truth is in a z-down frame with yaw 0 at the start: mirror y, then fit the
/// rotation about the start point that best aligns the estimate (least squares, closed form),
/// as the README says.
TrackError pyshoe_error(const ImuRecording& rec, const std::vector<NavState>& track) {
    std::vector<Eigen::Vector2d> est, truth;
    std::optional<Eigen::Vector2d> start;
    for (std::size_t i = 0; i < track.size(); ++i) {
        if (!rec.position_truth[i]) continue;
        const Eigen::Vector2d t(rec.position_truth[i]->x(), -rec.position_truth[i]->y());
        if (!start) start = t;
        truth.push_back(t - *start);
        est.push_back(track[i].pos_m.head<2>());
    }
    TrackError e;
    e.points = est.size();
    if (est.empty()) return e;
    double dot = 0.0, cross = 0.0;
    for (std::size_t i = 0; i < est.size(); ++i) {
        dot += est[i].dot(truth[i]);
        cross += est[i].x() * truth[i].y() - est[i].y() * truth[i].x();
    }
    const Eigen::Rotation2Dd align(std::atan2(cross, dot));
    std::vector<double> late;
    for (std::size_t i = 0; i < est.size(); ++i) {
        const double err = (align * est[i] - truth[i]).norm();
        e.armse_m += err / std::sqrt(2.0);
        if (4 * i >= 3 * est.size()) late.push_back(err);
    }
    e.armse_m /= static_cast<double>(est.size());
    std::nth_element(late.begin(), late.begin() + static_cast<std::ptrdiff_t>(late.size() / 2), late.end());
    e.late_median_m = late[late.size() / 2];
    return e;
}

TrackError navigate_pyshoe(const std::string& file,
                           double gyro_bias_prior_sigma_rads = std::numeric_limits<double>::infinity()) {
    const ImuRecording rec = read_walk(file);
    if (rec.position_truth.size() != rec.samples.size()) throw std::runtime_error(file + ": no truth column");
    return pyshoe_error(rec, navigate_foot(rec, gyro_bias_prior_sigma_rads));
}

// Each PyShoe trial pinned at its measured ARMSE with a margin of about 20 % (docs/notes-foot.md).
// Tuning trials (the foot detector's window, floor and threshold were chosen on them): walk_a
// and run_a. The previous fixed-threshold detector measured 0.051 and 0.135 m; PyShoe's own LSTM
// detector 0.043 and 0.051 m.

TEST(RealWalks, PyShoeWalkATuning) {
    const TrackError e = navigate_pyshoe("pyshoe_walk_a.csv.gz");
    ASSERT_GT(e.points, 1000u);
    EXPECT_LE(e.armse_m, 0.035);  // measured 0.028 m
    EXPECT_GT(e.armse_m, 0.0);
}

TEST(RealWalks, PyShoeRunATuning) {
    const TrackError e = navigate_pyshoe("pyshoe_run_a.csv.gz");
    ASSERT_GT(e.points, 1000u);
    EXPECT_LE(e.armse_m, 0.04);  // measured 0.032 m
}

// Validation trials: never used to choose a parameter.

TEST(RealWalks, PyShoeFastRunBValidationNoLongerDiverges) {
    // The fixed threshold found 5 stances in 26 strides here (a fast run's stance is shaken
    // by 1-2 m/s^2 and rolls at 0.2-0.5 rad/s) and the track diverged: ARMSE 4.6 m.
    const TrackError e = navigate_pyshoe("pyshoe_run_b.csv.gz");
    ASSERT_GT(e.points, 1000u);
    EXPECT_LE(e.armse_m, 0.05);  // measured 0.038 m (PyShoe's LSTM detector: 0.049 m)
}

TEST(RealWalks, PyShoeShuffleAValidation) {
    const TrackError e = navigate_pyshoe("pyshoe_shuffle_a.csv.gz");
    ASSERT_GT(e.points, 1000u);
    EXPECT_LE(e.armse_m, 0.07);  // measured 0.054 m (fixed threshold 0.31 m; LSTM 0.040 m)
}

TEST(RealWalks, PyShoeWalkBValidation) {
    // Above the 0.15 m: the recording starts with the foot already turning by 1-2 deg/s,
    // and the gyro bias the pipeline takes from that "rest" is off by 1.4 deg/s about the
    // vertical; with the bias the trial's own final rest gives, the same detector scores 0.075 m
    // (docs/notes-foot.md). Pinned so that it does not get worse unnoticed.
    const TrackError e = navigate_pyshoe("pyshoe_walk_b.csv.gz");
    ASSERT_GT(e.points, 1000u);
    EXPECT_LE(e.armse_m, 0.32);  // measured 0.267 m (fixed threshold 0.18 m; LSTM 0.077 m)
}

// The PyShoe IMU is factory-calibrated (a LORD MicroStrain 3DM-GX3-25 per tests/data/real's
// README): its samples arrive with the bias taken off to within the datasheet's gyro bias
// stability, 0.2 deg/s, the prior the navigator weighs a starting rest against
// (NavigatorParams::gyro_bias_prior_sigma_rads). walk_b's starting "rest" fails the white-noise
// test of its block means and is weighed down (docs/notes-foot.md, "Starting-rest gyro bias");
// the tuning trials' true rests pass it and keep their means.
constexpr double kPyShoeGyroBiasSigma_rads = 0.2 * std::numbers::pi / 180.0;

TEST(RealWalks, PyShoeWithTheCalibratedImusPrior) {
    EXPECT_LE(navigate_pyshoe("pyshoe_walk_a.csv.gz", kPyShoeGyroBiasSigma_rads).armse_m, 0.035);  // 0.0283 m
    EXPECT_LE(navigate_pyshoe("pyshoe_run_a.csv.gz", kPyShoeGyroBiasSigma_rads).armse_m, 0.04);    // 0.0320 m
    // Validation: walk_b 0.267 -> 0.228 m, still above the 0.15 m; shuffle_a 0.038 -> 0.033 m.
    EXPECT_LE(navigate_pyshoe("pyshoe_walk_b.csv.gz", kPyShoeGyroBiasSigma_rads).armse_m, 0.26);
    EXPECT_LE(navigate_pyshoe("pyshoe_shuffle_a.csv.gz", kPyShoeGyroBiasSigma_rads).armse_m, 0.04);
    EXPECT_LE(navigate_pyshoe("pyshoe_run_b.csv.gz", kPyShoeGyroBiasSigma_rads).armse_m, 0.045);  // 0.0367 m
}

TEST(RealWalks, NoPyShoeTrialDiverges) {
    // Diverging: a track whose error keeps growing once stances are missed (run_b with the fixed
    // threshold: 4.6 m ARMSE). The median over the last quarter, not the worst moment: the VICON
    // truth holds and then jumps where the markers were occluded (0.8 m once in walk_a). walk_b's
    // error does grow, slowly, with the heading drift its start bias causes (0.56 m late).
    for (const char* file : {"pyshoe_walk_a.csv.gz", "pyshoe_walk_b.csv.gz", "pyshoe_run_a.csv.gz",
                             "pyshoe_run_b.csv.gz", "pyshoe_shuffle_a.csv.gz"}) {
        const TrackError e = navigate_pyshoe(file);
        EXPECT_LT(e.late_median_m, 1.0) << file;
        EXPECT_LT(e.armse_m, 0.5) << file;
    }
}

TEST(RealWalks, XioShortWalkLoopValidation) {
    const ImuRecording rec = read_walk("xio_gait_short_walk.csv.gz");
    const std::vector<NavState> track = navigate_foot(rec);
    double distance_m = 0.0;
    for (std::size_t i = 1; i < track.size(); ++i) distance_m += (track[i].pos_m - track[i - 1].pos_m).norm();
    EXPECT_GT(distance_m, 20.0);  // about 25 m walked: the walk was tracked at all
    EXPECT_LT(distance_m, 30.0);
    // The loop ends where it started. Measured 0.137 m of 24.3 m (0.56 %: 0.101 m horizontally,
    // 0.092 m vertically), above the 0.5 % (the fixed threshold: 0.092 m, 0.38 %).
    EXPECT_LE(track.back().pos_m.norm(), 0.0065 * distance_m);
    EXPECT_LE(track.back().pos_m.head<2>().norm(), 0.005 * distance_m);
}

}  // namespace
}  // namespace reckon
