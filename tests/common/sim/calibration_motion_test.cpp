// The calibration motions: six distinct still orientations; tumbling through every direction.
#include "common/sim/calibration_motion.hpp"
#include "common/sim/experiments.hpp"
#include "common/sim/simulated_imu.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace reckon::sim {
namespace {

TEST(AccelCalibrationMotion, SixDistinctStillOrientationsEachAxisUpAndDown) {
    AccelCalibrationParams six;
    six.tilted_poses = false;
    const AccelCalibrationMotion m(six);
    ASSERT_EQ(m.holds(), 6u);
    EXPECT_NEAR(m.duration_s(), 6 * 5.0 + 5 * 3.0, 1e-12);
    std::vector<Eigen::Vector3d> ups;
    for (std::size_t k = 0; k < m.holds(); ++k) {
        const Eigen::Vector3d up = m.up_axis_body(k);
        // A signed unit axis of the body.
        EXPECT_NEAR(up.cwiseAbs().maxCoeff(), 1.0, 1e-12) << k;
        EXPECT_NEAR(up.cwiseAbs().sum(), 1.0, 1e-12) << k;
        for (const auto& other : ups) EXPECT_GT((up - other).norm(), 1.0) << k;
        ups.push_back(up);
        // Still for the whole hold, in that orientation, at the origin.
        for (double t = m.hold_start_s(k) + 0.01; t < m.hold_end_s(k); t += 0.25) {
            const TruePose p = m.at(t);
            EXPECT_FALSE(p.moving) << k << " t " << t;
            EXPECT_LT(p.gyro_rads.norm(), 1e-12);
            EXPECT_LT(p.pos_m.norm(), 1e-12);
            EXPECT_LT((p.q_body_to_enu.conjugate() * Eigen::Vector3d::UnitZ() - up).norm(), 1e-9);
        }
        EXPECT_GE(m.hold_end_s(k) - m.hold_start_s(k), 5.0);
    }
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& u : ups) sum += u;
    EXPECT_LT(sum.norm(), 1e-9);  // each axis up once and down once
    // It starts level, and moves between holds.
    EXPECT_LT((m.up_axis_body(0) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
    EXPECT_TRUE(m.at(m.hold_end_s(0) + 1.5).moving);
    EXPECT_GT(m.at(m.hold_end_s(0) + 1.5).gyro_rads.norm(), 0.5);
}

TEST(AccelCalibrationMotion, ThenTheCubesEdgesAndCornersUpWithShortTurns) {
    const AccelCalibrationMotion m;  // the default, as calib-accel
    const AccelCalibrationMotion six([] {
        AccelCalibrationParams p;
        p.tilted_poses = false;
        return p;
    }());
    ASSERT_EQ(m.holds(), 26u);
    EXPECT_NEAR(m.duration_s(), 26 * 5.0 + 25 * 3.0, 1e-12);
    for (std::size_t k = 0; k < 6; ++k) {  // the six faces first, as before
        EXPECT_LT((m.up_axis_body(k) - six.up_axis_body(k)).norm(), 1e-12) << k;
        EXPECT_EQ(m.hold_start_s(k), six.hold_start_s(k));
    }
    int edges = 0, corners = 0;
    for (std::size_t k = 6; k < m.holds(); ++k) {
        const Eigen::Vector3d up = m.up_axis_body(k);
        const Eigen::Vector3d scaled = up / up.cwiseAbs().maxCoeff();  // components 0 or +-1
        const int nonzero = static_cast<int>((scaled.cwiseAbs().array() > 0.5).count());
        EXPECT_LT((scaled - scaled.array().round().matrix()).norm(), 1e-9) << k;
        edges += nonzero == 2;
        corners += nonzero == 3;
        for (std::size_t j = 0; j < k; ++j) EXPECT_GT((up - m.up_axis_body(j)).norm(), 0.5) << k << " " << j;
        // Turns under 120 deg; still at the origin through the hold.
        EXPECT_LT(std::acos(std::clamp(up.dot(m.up_axis_body(k - 1)), -1.0, 1.0)), 2.1) << k;
        const TruePose p = m.at(0.5 * (m.hold_start_s(k) + m.hold_end_s(k)));
        EXPECT_FALSE(p.moving);
        EXPECT_LT((p.q_body_to_enu.conjugate() * Eigen::Vector3d::UnitZ() - up).norm(), 1e-9) << k;
    }
    EXPECT_EQ(edges, 12);
    EXPECT_EQ(corners, 8);
}

TEST(AccelCalibrationMotion, IdealAccelerometerReadsGravityAlongEachUpAxis) {
    const auto e = *make_experiment("calib-accel");
    const auto& m = dynamic_cast<const AccelCalibrationMotion&>(*e.trajectory);
    SimulatedImu imu(e.trajectory, ImuErrorModel::ideal(), 20.0, 1);
    for (int k = 0; k <= static_cast<int>(e.trajectory->duration_s() * 20.0); ++k) {
        const ImuSample s = imu.next();
        for (std::size_t h = 0; h < m.holds(); ++h) {
            if (s.t_s > m.hold_start_s(h) && s.t_s < m.hold_end_s(h)) {
                EXPECT_LT((s.acc_mps2 - 9.80665 * m.up_axis_body(h)).norm(), 1e-9) << s.t_s;
            }
        }
    }
}

TEST(MagCalibrationMotion, CoversTheSphereOfDirectionsInPlace) {
    const auto e = *make_experiment("calib-mag");
    const Trajectory& m = *e.trajectory;
    EXPECT_EQ(e.length_m, 0.0);
    const Eigen::Vector3d field = ImuErrorModel{}.mag_field_enu_uT.normalized();
    std::vector<Eigen::Vector3d> seen;
    double max_rate = 0.0, max_offset = 0.0;
    for (double t = 0.0; t <= m.duration_s(); t += 0.05) {  // 20 Hz
        const TruePose p = m.at(t);
        seen.push_back(p.q_body_to_enu.conjugate() * field);
        max_rate = std::max(max_rate, p.gyro_rads.norm());
        max_offset = std::max(max_offset, p.pos_m.norm());
    }
    // Every one of 200 directions spread evenly on the sphere (a Fibonacci lattice) has a reading
    // within 20 degrees of it.
    const int n = 200;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
        const Eigen::Vector3d d(r * std::cos(golden * i), r * std::sin(golden * i), z);
        double best = 0.0;
        for (const auto& s : seen) best = std::max(best, s.dot(d));
        EXPECT_GT(best, std::cos(20.0 * std::numbers::pi / 180.0)) << "direction " << d.transpose();
    }
    EXPECT_LT(max_rate, 250.0 * std::numbers::pi / 180.0);  // inside the gyro's default range
    EXPECT_GT(max_rate, 1.0);
    EXPECT_LT(max_offset, 0.2);  // in place: the hand's figure-eight only
    // Still and level at the start; still at the end.
    EXPECT_FALSE(m.at(1.0).moving);
    EXPECT_LT(m.at(1.0).gyro_rads.norm(), 1e-12);
    EXPECT_FALSE(m.at(m.duration_s() - 0.5).moving);
    EXPECT_LT(m.at(m.duration_s() - 0.5).gyro_rads.norm(), 1e-12);
    EXPECT_LT(m.at(m.duration_s() + 100.0).gyro_rads.norm(), 1e-12);
}

}  // namespace
}  // namespace reckon::sim
