#include "common/fusion/madgwick.hpp"
#include "common/fusion/registry.hpp"
#include "common/math/quaternion.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <random>

namespace reckon {
namespace madgwick_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

constexpr double kDeg = std::numbers::pi / 180.0;
const Eigen::Vector3d kFieldEnu_uT(0.0, 29.453, -28.176);

ImuSample still_sample(const Eigen::Quaterniond& truth, std::mt19937& rng, double acc_noise = 0.03,
                       double mag_noise = 0.25) {
    std::normal_distribution<double> n(0.0, 1.0);
    ImuSample s;
    s.acc_mps2 = truth.conjugate() * Eigen::Vector3d(0, 0, 9.81) + acc_noise * Eigen::Vector3d(n(rng), n(rng), n(rng));
    s.mag_uT = truth.conjugate() * kFieldEnu_uT + mag_noise * Eigen::Vector3d(n(rng), n(rng), n(rng));
    return s;
}

// Inclination error: angle between the true and estimated world "up" seen in body axes.
double inclination_error_rad(const Eigen::Quaterniond& est, const Eigen::Quaterniond& truth) {
    const Eigen::Vector3d a = est.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d b = truth.conjugate() * Eigen::Vector3d::UnitZ();
    return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

TEST(Madgwick, StaticMargConvergesToTrueAttitudeFromIdentity) {
    std::mt19937 rng(1);
    const Eigen::Quaterniond truth = from_euler_zyx({25 * kDeg, -15 * kDeg, 130 * kDeg});
    Madgwick m;
    m.reset(Eigen::Quaterniond::Identity());  // far from the truth: the gradient must get there
    for (int i = 0; i < 100 * 120; ++i) m.update(still_sample(truth, rng), 0.01);
    EXPECT_LT(angular_distance_rad(m.orientation(), truth), 1.0 * kDeg);
    EXPECT_NEAR(m.orientation().norm(), 1.0, 1e-9);
}

TEST(Madgwick, StaticImuConvergesToTrueInclination) {
    std::mt19937 rng(2);
    const Eigen::Quaterniond truth = from_euler_zyx({-35 * kDeg, 20 * kDeg, 0.0});
    Madgwick m(MadgwickParams::imu_only());
    m.reset(Eigen::Quaterniond::Identity());
    for (int i = 0; i < 100 * 60; ++i) m.update(still_sample(truth, rng), 0.01);
    EXPECT_LT(inclination_error_rad(m.orientation(), truth), 0.5 * kDeg);
    EXPECT_FALSE(m.uses_magnetometer());
}

TEST(Madgwick, FirstSampleInitialisesWithoutReset) {
    std::mt19937 rng(3);
    const Eigen::Quaterniond truth = from_euler_zyx({10 * kDeg, 5 * kDeg, -120 * kDeg});
    Madgwick m;
    EXPECT_TRUE(m.flags().initialising);
    m.update(still_sample(truth, rng, 0.0, 0.0), 0.01);
    EXPECT_FALSE(m.flags().initialising);
    EXPECT_LT(angular_distance_rad(m.orientation(), truth), 1e-6);
}

TEST(Madgwick, TracksAKnownRotationAboutZ) {
    // 90 deg/s about body z for 4 s on a level board: the yaw must follow the gyro, with the
    // magnetometer agreeing.
    Madgwick m;
    m.reset(Eigen::Quaterniond::Identity());
    const double rate = 90 * kDeg;
    for (int i = 1; i <= 400; ++i) {
        const double t = i * 0.01;
        const Eigen::Quaterniond truth = rotation_about_z(rate * t);
        ImuSample s;
        s.gyro_rads = {0, 0, rate};
        s.acc_mps2 = truth.conjugate() * Eigen::Vector3d(0, 0, 9.81);
        s.mag_uT = truth.conjugate() * kFieldEnu_uT;
        m.update(s, 0.01);
        ASSERT_LT(angular_distance_rad(m.orientation(), truth), 1.0 * kDeg) << "t = " << t;
    }
}

TEST(Madgwick, OutputIsEnuHeadingFromMagneticNorth) {
    // Facing east (body x = east, yaw 0) the field's horizontal part is on body +y.
    std::mt19937 rng(4);
    Madgwick m;
    m.update(still_sample(Eigen::Quaterniond::Identity(), rng, 0.0, 0.0), 0.01);
    EXPECT_NEAR(yaw_rad(m.orientation()), 0.0, 1e-6);
    const Eigen::Quaterniond north = rotation_about_z(90 * kDeg);
    Madgwick m2;
    m2.update(still_sample(north, rng, 0.0, 0.0), 0.01);
    EXPECT_NEAR(yaw_rad(m2.orientation()), 90 * kDeg, 1e-6);
}

TEST(Madgwick, NonFiniteInputLeavesStateAlone) {
    std::mt19937 rng(5);
    const Eigen::Quaterniond truth = from_euler_zyx({0.2, 0.1, 0.5});
    Madgwick m;
    m.update(still_sample(truth, rng), 0.01);
    const Eigen::Quaterniond before = m.orientation();
    ImuSample bad = still_sample(truth, rng);
    bad.gyro_rads.x() = std::numeric_limits<double>::quiet_NaN();
    m.update(bad, 0.01);
    EXPECT_TRUE(m.flags().input_rejected);
    EXPECT_EQ(m.orientation().coeffs(), before.coeffs());
    bad = still_sample(truth, rng);
    bad.acc_mps2.z() = std::numeric_limits<double>::infinity();
    m.update(bad, 0.01);
    EXPECT_TRUE(m.flags().input_rejected);
    EXPECT_EQ(m.orientation().coeffs(), before.coeffs());
    m.update(still_sample(truth, rng), 0.01);
    EXPECT_FALSE(m.flags().input_rejected);
}

TEST(Madgwick, MissingMagnetometerIsAnImuUpdateNotZeros) {
    std::mt19937 rng(6);
    const Eigen::Quaterniond truth = rotation_about_z(40 * kDeg);
    Madgwick m;
    m.reset(truth);
    ImuSample s = still_sample(truth, rng);
    s.mag_uT.reset();
    for (int i = 0; i < 500; ++i) m.update(s, 0.01);
    EXPECT_TRUE(m.flags().mag_ignored);
    EXPECT_LT(angular_distance_rad(m.orientation(), truth), 0.5 * kDeg);  // heading held by the gyro
}

TEST(Madgwick, ZeroAccelerometerMeansGyroOnly) {
    Madgwick m;
    m.reset(Eigen::Quaterniond::Identity());
    ImuSample s;
    s.gyro_rads = {0, 0, 1.0};
    for (int i = 0; i < 100; ++i) m.update(s, 0.01);
    EXPECT_TRUE(m.flags().acc_ignored);
    EXPECT_NEAR(yaw_rad(m.orientation()), 1.0, 1e-3);
}

TEST(Registry, BuildsMadgwickByNameAndRefusesUnknown) {
    auto marg = make_estimator("madgwick");
    ASSERT_NE(marg, nullptr);
    EXPECT_EQ(marg->name(), "madgwick");
    EXPECT_TRUE(marg->uses_magnetometer());
    auto imu = make_estimator("madgwick", false);
    ASSERT_NE(imu, nullptr);
    EXPECT_FALSE(imu->uses_magnetometer());
    EXPECT_EQ(make_estimator("no-such-filter"), nullptr);
    EXPECT_FALSE(estimator_names().empty());
}

}  // namespace madgwick_test
}  // namespace reckon
