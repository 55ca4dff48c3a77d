#include "common/math/quaternion.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace reckon {
namespace quaternion_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Quaternion, EulerRoundTripAwayFromGimbalLock) {
    for (double roll : {-170.0, -45.0, 0.0, 30.0, 179.0}) {
        for (double pitch : {-80.0, -10.0, 0.0, 45.0, 85.0}) {
            for (double yaw : {-179.0, -90.0, 0.0, 60.0, 135.0}) {
                const EulerZyx e{roll * kDeg, pitch * kDeg, yaw * kDeg};
                const EulerZyx back = to_euler_zyx(from_euler_zyx(e));
                EXPECT_NEAR(back.roll_rad, e.roll_rad, 1e-9);
                EXPECT_NEAR(back.pitch_rad, e.pitch_rad, 1e-9);
                EXPECT_NEAR(back.yaw_rad, e.yaw_rad, 1e-9);
            }
        }
    }
}

TEST(Quaternion, ZyxMeansYawThenPitchThenRollAboutEnuAxes) {
    // Yaw 90 deg alone turns body x (forward) to north.
    const Eigen::Vector3d fwd = from_euler_zyx({0, 0, 90 * kDeg}) * Eigen::Vector3d::UnitX();
    EXPECT_NEAR((fwd - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
    // Pitch +90 deg tips the nose down (right-handed about y): body x goes to -z.
    const Eigen::Vector3d nose = from_euler_zyx({0, 90 * kDeg, 0}) * Eigen::Vector3d::UnitX();
    EXPECT_NEAR((nose + Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
}

TEST(Quaternion, PitchClampedAtGimbalLockGivesNoNan) {
    Eigen::Quaterniond q = from_euler_zyx({0, 90 * kDeg, 0});
    q.coeffs() *= 1.0000001;  // slightly off unit, as after float accumulation
    const EulerZyx e = to_euler_zyx(q);
    EXPECT_TRUE(std::isfinite(e.pitch_rad));
    EXPECT_NEAR(e.pitch_rad, 90 * kDeg, 1e-3);
}

TEST(Quaternion, IntegrateBodyRateIsExactForConstantRate) {
    const Eigen::Vector3d w(0.3, -0.2, 1.1);
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    for (int i = 0; i < 100; ++i) q = integrate_body_rate(q, w, 0.01);
    const Eigen::Quaterniond expected(Eigen::AngleAxisd(w.norm() * 1.0, w.normalized()));
    EXPECT_LT(angular_distance_rad(q, expected), 1e-12);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
}

TEST(Quaternion, IntegrateZeroRateIsIdentityStep) {
    const Eigen::Quaterniond q = from_euler_zyx({0.1, 0.2, 0.3});
    EXPECT_LT(angular_distance_rad(integrate_body_rate(q, Eigen::Vector3d::Zero(), 0.05), q), 1e-15);
}

TEST(Quaternion, AngularDistanceTreatsMinusQAsSame) {
    const Eigen::Quaterniond q = from_euler_zyx({0.1, 0.2, 0.3});
    Eigen::Quaterniond neg = q;
    neg.coeffs() = -neg.coeffs();
    EXPECT_NEAR(angular_distance_rad(q, neg), 0.0, 1e-7);
    EXPECT_NEAR(angular_distance_rad(q, rotation_about_z(0.5) * q), 0.5, 1e-9);
}

TEST(Quaternion, TriadRecoversAnyAttitudeFromAccAndMag) {
    const Eigen::Vector3d field_enu(0.0, 29.453, -28.176);
    for (double yaw : {-170.0, -100.0, 0.0, 45.0, 91.0, 179.0}) {
        for (double roll : {-60.0, 0.0, 70.0}) {
            const Eigen::Quaterniond truth = from_euler_zyx({roll * kDeg, 20 * kDeg, yaw * kDeg});
            const Eigen::Vector3d acc = truth.conjugate() * Eigen::Vector3d(0, 0, 9.81);
            const Eigen::Vector3d mag = truth.conjugate() * field_enu;
            EXPECT_LT(angular_distance_rad(orientation_from_acc_mag(acc, mag), truth), 1e-9)
                << "yaw " << yaw << " roll " << roll;
        }
    }
}

TEST(Quaternion, TiltFromAccHasZeroYaw) {
    const Eigen::Quaterniond truth = from_euler_zyx({0.3, -0.4, 0.0});
    const Eigen::Vector3d acc = truth.conjugate() * Eigen::Vector3d(0, 0, 9.81);
    EXPECT_LT(angular_distance_rad(orientation_from_acc(acc), truth), 1e-12);
}

TEST(Quaternion, YawOfRotationAboutZ) {
    EXPECT_NEAR(yaw_rad(rotation_about_z(1.0)), 1.0, 1e-12);
    EXPECT_NEAR(yaw_rad(rotation_about_z(-2.5)), -2.5, 1e-12);
}

}  // namespace quaternion_test
}  // namespace reckon
