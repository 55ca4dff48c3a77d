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

// `source`: navigate's default for the foot, the bias from the leading and trailing rests
// (docs/notes-foot.md, "Gyro bias from every rest"); `start` is the live node's.
std::vector<NavState> navigate_foot(const ImuRecording& rec, GyroBiasSource source = GyroBiasSource::rests,
                                    double gyro_bias_prior_sigma_rads = std::numeric_limits<double>::infinity()) {
    return navigate_offline("strapdown", build_estimator(kFootAlgorithm, false), Vehicle::foot, rec.samples, source,
                            Eigen::Quaterniond::Identity(), gyro_bias_prior_sigma_rads);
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

TrackError navigate_pyshoe(const std::string& file, GyroBiasSource source = GyroBiasSource::rests,
                           double gyro_bias_prior_sigma_rads = std::numeric_limits<double>::infinity()) {
    const ImuRecording rec = read_walk(file);
    if (rec.position_truth.size() != rec.samples.size()) throw std::runtime_error(file + ": no truth column");
    return pyshoe_error(rec, navigate_foot(rec, source, gyro_bias_prior_sigma_rads));
}

// Each PyShoe trial pinned at its measured ARMSE with a margin of about 20 % (docs/notes-foot.md),
// navigated as `navigate --vehicle foot` does by default: the gyro bias from the leading and
// trailing rests ("Gyro bias from every rest"; the figure with the starting rest alone, the
// live node's rule, in brackets). Tuning trials (the foot detector's window, floor and threshold
// were chosen on them): walk_a and run_a. The previous fixed-threshold detector measured 0.051
// and 0.135 m; PyShoe's own LSTM detector 0.043 and 0.051 m.

TEST(RealWalks, PyShoeWalkATuning) {
    const TrackError e = navigate_pyshoe("pyshoe_walk_a.csv.gz");
    ASSERT_GT(e.points, 1000u);
    // Measured 0.0263 m (0.0270 m before the rests were weighed by their batch means; starting
    // rest only: 0.0279 m).
    EXPECT_LE(e.armse_m, 0.032);
    EXPECT_GT(e.armse_m, 0.0);
}

TEST(RealWalks, PyShoeRunATuning) {
    const TrackError e = navigate_pyshoe("pyshoe_run_a.csv.gz");
    ASSERT_GT(e.points, 1000u);
    EXPECT_LE(e.armse_m, 0.039);  // measured 0.0322 m (starting rest only: 0.0320 m)
}

// Validation trials: never used to choose a parameter.

TEST(RealWalks, PyShoeFastRunBValidationNoLongerDiverges) {
    // The fixed threshold found 5 stances in 26 strides here (a fast run's stance is shaken
    // by 1-2 m/s^2 and rolls at 0.2-0.5 rad/s) and the track diverged: ARMSE 4.6 m.
    const TrackError e = navigate_pyshoe("pyshoe_run_b.csv.gz");
    ASSERT_GT(e.points, 1000u);
    // Measured 0.0665 m (starting rest only: 0.0380 m; PyShoe's LSTM detector: 0.049 m): its
    // trailing rest is 0.17 s (36 readings) of a foot still settling, and its leading one 0.76 s
    // of a foot that is not quite still either. Weighed by their batch means (three batches for
    // the trailing one, too few to see its trend) the short one counts for more than it did
    // when both were weighed by their wander (0.0470 m; docs/notes-foot14.md).
    EXPECT_LE(e.armse_m, 0.08);
}

TEST(RealWalks, PyShoeShuffleAValidation) {
    const TrackError e = navigate_pyshoe("pyshoe_shuffle_a.csv.gz");
    ASSERT_GT(e.points, 1000u);
    // Measured 0.0230 m (0.0220 m with the rests weighed by their wander; starting rest only
    // 0.0378 m; fixed threshold 0.31 m; LSTM 0.040 m).
    EXPECT_LE(e.armse_m, 0.027);
}

TEST(RealWalks, PyShoeWalkBValidation) {
    // The recording starts with the foot already turning by 1-2 deg/s: no rest at its start
    // passes the detector, and the starting-rest rule (the live node's) takes its bias from that
    // creep, off by 1.4 deg/s about the vertical. Offline the final rest gives it.
    const TrackError e = navigate_pyshoe("pyshoe_walk_b.csv.gz");
    ASSERT_GT(e.points, 1000u);
    EXPECT_LE(e.armse_m, 0.09);  // measured 0.0744 m (fixed threshold 0.18 m; LSTM 0.077 m)
    EXPECT_LE(e.armse_m, 0.15);  // the target
}

TEST(RealWalks, PyShoeWalkBValidationWithTheLiveStartingRestRule) {
    // `--bias-from start`, what the node can do live: pinned so that it does not get worse
    // unnoticed (above the 0.15 m; docs/notes-foot.md).
    const TrackError e = navigate_pyshoe("pyshoe_walk_b.csv.gz", GyroBiasSource::start);
    EXPECT_LE(e.armse_m, 0.35);  // measured 0.291 m
}

// The PyShoe IMU is factory-calibrated (a LORD MicroStrain 3DM-GX3-25 per tests/data/real's
// README): its samples arrive with the bias taken off to within the datasheet's gyro bias
// stability, 0.2 deg/s, the prior the navigator weighs a starting rest against
// (NavigatorParams::gyro_bias_prior_sigma_rads). walk_b's starting "rest" fails the white-noise
// test of its block means and is weighed down (docs/notes-foot.md, "Starting-rest gyro bias");
// the tuning trials' true rests pass it and keep their means.
constexpr double kPyShoeGyroBiasSigma_rads = 0.2 * std::numbers::pi / 180.0;

TEST(RealWalks, PyShoeWithTheCalibratedImusPrior) {
    EXPECT_LE(navigate_pyshoe("pyshoe_walk_a.csv.gz", GyroBiasSource::start, kPyShoeGyroBiasSigma_rads).armse_m, 0.035);  // 0.0283 m
    EXPECT_LE(navigate_pyshoe("pyshoe_run_a.csv.gz", GyroBiasSource::start, kPyShoeGyroBiasSigma_rads).armse_m, 0.04);    // 0.0320 m
    // With the starting-rest rule (the live node's; offline, the rests give walk_b 0.074 m).
    // Validation: walk_b 0.291 -> 0.228 m, still above the 0.15 m; shuffle_a 0.038 -> 0.033 m.
    EXPECT_LE(navigate_pyshoe("pyshoe_walk_b.csv.gz", GyroBiasSource::start, kPyShoeGyroBiasSigma_rads).armse_m, 0.26);
    EXPECT_LE(navigate_pyshoe("pyshoe_shuffle_a.csv.gz", GyroBiasSource::start, kPyShoeGyroBiasSigma_rads).armse_m, 0.04);
    EXPECT_LE(navigate_pyshoe("pyshoe_run_b.csv.gz", GyroBiasSource::start, kPyShoeGyroBiasSigma_rads).armse_m, 0.045);  // 0.0367 m
}

TEST(RealWalks, NoPyShoeTrialDiverges) {
    // Diverging: a track whose error keeps growing once stances are missed (run_b with the fixed
    // threshold: 4.6 m ARMSE). The median over the last quarter, not the worst moment: the VICON
    // truth holds and then jumps where the markers were occluded (0.8 m once in walk_a). Under
    // the starting-rest rule walk_b's error grows with the heading drift its start bias causes
    // (0.56 m late); with the bias from its final rest, 0.11 m.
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
    // The loop ends where it started. Measured 0.132 m of 24.3 m (0.544 %: 0.097 m, 0.398 %
    // horizontally), above the 0.5 %. Its 13.5 s starting rest now knows the bias to its
    // batch means (0.014-0.033 deg/s) and its 0.34 s final rest, a foot still settling at 1 deg/s
    // per second, counts 0.3-6 % against it; weighed by their wander both counted about alike
    // (0.585 %, 0.443 % horizontally). With the starting rest alone 0.563 % (0.416 %); the
    // fixed threshold 0.38 % (docs/notes-foot14.md).
    EXPECT_LE(track.back().pos_m.norm(), 0.0065 * distance_m);
    EXPECT_LE(track.back().pos_m.head<2>().norm(), 0.0048 * distance_m);
}

}  // namespace
}  // namespace reckon
