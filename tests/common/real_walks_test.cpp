#include "common/data/imu_csv.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/nav/pipelines.hpp"
#include "tests/support/test_data.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>
#include <string>

namespace reckon {
namespace {

// The foot-mounted walks of tests/data/real (see its README), navigated as
// `navigate --vehicle foot --no-mag` does: the foot profile, the IMU-only estimator.
constexpr const char* kFootAlgorithm = "madgwick";

ImuRecording read_walk(const std::string& file) { return parse_imu_csv(testing::read_test_data("real/" + file)); }

std::vector<NavState> navigate_foot(const ImuRecording& rec) {
    auto pipeline = make_pipeline("strapdown", build_estimator(kFootAlgorithm, false), Vehicle::foot,
                                  estimate_rate_hz(rec.samples));
    return navigate_recording(*pipeline, rec.samples);
}

TEST(RealWalks, PyShoeTrialWithinFifteenCentimetresArmse) {
    const ImuRecording rec = read_walk("pyshoe_walk_a.csv.gz");
    ASSERT_EQ(rec.position_truth.size(), rec.samples.size());
    const std::vector<NavState> track = navigate_foot(rec);
    // The truth is in a z-down frame with yaw 0 at the start: mirror y, then fit the rotation
    // about the start point that best aligns the estimate (least squares, closed form).
    std::vector<Eigen::Vector2d> est, truth;
    std::optional<Eigen::Vector2d> start;
    for (std::size_t i = 0; i < track.size(); ++i) {
        if (!rec.position_truth[i]) continue;
        const Eigen::Vector2d t(rec.position_truth[i]->x(), -rec.position_truth[i]->y());
        if (!start) start = t;
        truth.push_back(t - *start);
        est.push_back(track[i].pos_m.head<2>());
    }
    ASSERT_GT(truth.size(), 1000u);
    double dot = 0.0, cross = 0.0;
    for (std::size_t i = 0; i < est.size(); ++i) {
        dot += est[i].dot(truth[i]);
        cross += est[i].x() * truth[i].y() - est[i].y() * truth[i].x();
    }
    const Eigen::Rotation2Dd align(std::atan2(cross, dot));
    double armse = 0.0;  // PyShoe's metric: mean over time of sqrt(mean over x, y of err^2)
    for (std::size_t i = 0; i < est.size(); ++i) armse += std::sqrt((align * est[i] - truth[i]).squaredNorm() / 2.0);
    armse /= static_cast<double>(est.size());
    EXPECT_LE(armse, 0.15);  // measured 0.051 m (PyShoe's own LSTM detector: 0.043 m)
    EXPECT_GT(armse, 0.0);
}

TEST(RealWalks, XioShortWalkClosesWithinHalfAPercent) {
    const ImuRecording rec = read_walk("xio_gait_short_walk.csv.gz");
    const std::vector<NavState> track = navigate_foot(rec);
    double distance_m = 0.0;
    for (std::size_t i = 1; i < track.size(); ++i) distance_m += (track[i].pos_m - track[i - 1].pos_m).norm();
    EXPECT_GT(distance_m, 20.0);  // about 25 m walked: the walk was tracked at all
    EXPECT_LT(distance_m, 30.0);
    // The loop ends where it started.
    EXPECT_LE(track.back().pos_m.norm(), 0.005 * distance_m);  // measured 0.092 m of 24.3 m (0.38 %)
}

}  // namespace
}  // namespace reckon
