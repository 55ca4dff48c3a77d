#include "common/fusion/mahony.hpp"

#include "common/fusion/estimator_registry.hpp"
#include "recursive_test_support.hpp"

#include <gtest/gtest.h>

namespace reckon {
namespace {

using testing::kDeg;

TEST(Mahony, IntegralTermEstimatesTheGyroBias) {
    // The reference sequence's gyro bias on a still, tilted and turned sensor: the integral term
    // b̂ must converge to it (every axis is observed with both references), and the attitude
    // must then be unbiased.
    std::mt19937 rng(1);
    const Eigen::Vector3d bias = Eigen::Vector3d(0.5, -0.45, 0.55) * kDeg;
    const Eigen::Quaterniond truth = from_euler_zyx({20 * kDeg, -30 * kDeg, 140 * kDeg});
    Mahony f;
    f.reset(truth);
    for (int i = 0; i < 100 * 120; ++i) f.update(testing::reading(truth, rng, bias), 0.01);
    EXPECT_LT((f.gyro_bias_rads() - bias).norm(), 0.02 * kDeg) << f.gyro_bias_rads().transpose() / kDeg;
    EXPECT_LT(angular_distance_rad(f.orientation(), truth), 0.2 * kDeg);
}

TEST(Mahony, BiasLearningCanBeTurnedOffAndOnAgain) {
    std::mt19937 rng(4);
    const Eigen::Vector3d bias = Eigen::Vector3d(0.5, -0.45, 0.55) * kDeg;
    const Eigen::Quaterniond truth = from_euler_zyx({20 * kDeg, -30 * kDeg, 140 * kDeg});
    Mahony f;
    f.reset(truth);
    EXPECT_TRUE(f.set_gyro_bias_learning(false));
    for (int i = 0; i < 100 * 30; ++i) f.update(testing::reading(truth, rng, bias), 0.01);
    EXPECT_EQ(f.gyro_bias_rads(), Eigen::Vector3d::Zero());  // held, not learnt
    f.set_gyro_bias_learning(true);
    for (int i = 0; i < 100 * 120; ++i) f.update(testing::reading(truth, rng, bias), 0.01);
    EXPECT_LT((f.gyro_bias_rads() - bias).norm(), 0.02 * kDeg);
}

TEST(Mahony, ImuVariantLearnsTheBiasItCanObserve) {
    // Without a magnetometer only the bias components about horizontal axes are observed while
    // still: a level sensor learns x and y, not z.
    std::mt19937 rng(2);
    const Eigen::Vector3d bias = Eigen::Vector3d(0.5, -0.45, 0.55) * kDeg;
    Mahony f(MahonyParams::imu_only());
    f.reset(Eigen::Quaterniond::Identity());
    for (int i = 0; i < 100 * 120; ++i) f.update(testing::reading(Eigen::Quaterniond::Identity(), rng, bias), 0.01);
    EXPECT_NEAR(f.gyro_bias_rads().x(), bias.x(), 0.02 * kDeg);
    EXPECT_NEAR(f.gyro_bias_rads().y(), bias.y(), 0.02 * kDeg);
    EXPECT_LT(std::abs(f.gyro_bias_rads().z()), 0.02 * kDeg);  // the true 0.55 deg/s is not seen
}

TEST(Mahony, ResetClearsTheBiasEstimate) {
    std::mt19937 rng(3);
    Mahony f;
    f.reset(Eigen::Quaterniond::Identity());
    for (int i = 0; i < 2000; ++i) f.update(testing::reading(Eigen::Quaterniond::Identity(), rng, {0.01, 0, 0}), 0.01);
    ASSERT_GT(f.gyro_bias_rads().norm(), 0.005);
    f.reset(Eigen::Quaterniond::Identity());
    EXPECT_EQ(f.gyro_bias_rads().norm(), 0.0);
}

TEST(Mahony, HeadingFromMagneticNorthInEnu) {
    // Initialised from one noise-free sample facing north (yaw +90 deg in ENU), the filter holds it.
    std::mt19937 rng(4);
    const Eigen::Quaterniond north = rotation_about_z(90 * kDeg);
    Mahony f;
    f.update(testing::reading(north, rng, Eigen::Vector3d::Zero(), 0.0, 0.0, 0.0), 0.0);
    EXPECT_FALSE(f.flags().initialising);
    for (int i = 0; i < 1000; ++i) f.update(testing::reading(north, rng), 0.01);
    EXPECT_NEAR(yaw_rad(f.orientation()), 90 * kDeg, 0.3 * kDeg);
}

TEST(Mahony, ConvergesFromAWrongHeadingWithTheMagnetometer) {
    std::mt19937 rng(5);
    const Eigen::Quaterniond truth = from_euler_zyx({10 * kDeg, 5 * kDeg, -100 * kDeg});
    Mahony f;
    f.reset(from_euler_zyx({10 * kDeg, 5 * kDeg, 20 * kDeg}));
    for (int i = 0; i < 100 * 30; ++i) f.update(testing::reading(truth, rng), 0.01);
    EXPECT_LT(angular_distance_rad(f.orientation(), truth), 0.5 * kDeg);
}

TEST(Mahony, AbsentOrImplausibleFieldIsAnImuUpdate) {
    std::mt19937 rng(6);
    const Eigen::Quaterniond truth = rotation_about_z(40 * kDeg);
    Mahony f;
    f.reset(truth);
    const Eigen::Vector3d magnet_uT = truth.conjugate() * testing::kFieldEnu_uT * 10.0;  // 400 uT: not the earth
    for (int i = 0; i < 600; ++i) {
        ImuSample s = testing::reading(truth, rng);
        s.mag_uT.reset();
        if (i % 2 == 0) s.mag_uT = magnet_uT;
        f.update(s, 0.01);
        EXPECT_TRUE(f.flags().mag_ignored);
    }
    EXPECT_LT(angular_distance_rad(f.orientation(), truth), 0.5 * kDeg);
}

TEST(Mahony, RegistryDefaultsAreTheArticles) {
    const ParamValues v = resolve_params(*find_estimator("mahony"), true, {});
    EXPECT_DOUBLE_EQ(v.at("k_p"), 1.0);
    EXPECT_DOUBLE_EQ(v.at("k_i"), 0.3);
}

}  // namespace
}  // namespace reckon
