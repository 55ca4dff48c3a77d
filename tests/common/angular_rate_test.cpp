#include "common/fusion/angular_rate.hpp"

#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/fuse_run.hpp"
#include "recursive_test_support.hpp"
#include "reference_harness.hpp"

#include <gtest/gtest.h>

namespace reckon {
namespace {

using testing::kDeg;

TEST(AngularRate, IntegratesAConstantRateExactlyEvenWithLargeSteps) {
    // 1 rad/s about a skew axis in 0.5 s steps: the exponential map is exact, a first-order
    // step would be off by ~ (ω Δt)^3 / 24 per step.
    AngularRate f;
    const Eigen::Quaterniond q0 = from_euler_zyx({0.3, -0.2, 1.1});
    f.reset(q0);
    const Eigen::Vector3d w = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
    ImuSample s;
    s.gyro_rads = w;
    for (int i = 0; i < 20; ++i) f.update(s, 0.5);
    const Eigen::Quaterniond expected = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(10.0, w));
    EXPECT_LT(angular_distance_rad(f.orientation(), expected), 1e-9);
}

TEST(AngularRate, NeverReadsTheAccelerometerOrMagnetometer) {
    std::mt19937 rng(1);
    AngularRate a, b;
    a.reset(Eigen::Quaterniond::Identity());
    b.reset(Eigen::Quaterniond::Identity());
    for (int i = 0; i < 200; ++i) {
        ImuSample s = testing::reading(from_euler_zyx({0.4, 0.2, 0.1}), rng, {0.1, 0.2, -0.3});
        a.update(s, 0.01);
        s.acc_mps2 = {0.0, 0.0, 0.0};  // a dead accelerometer changes nothing
        s.mag_uT.reset();
        b.update(s, 0.01);
    }
    EXPECT_TRUE(a.flags().acc_ignored);
    EXPECT_TRUE(a.flags().mag_ignored);
    EXPECT_EQ(a.orientation().coeffs(), b.orientation().coeffs());
    EXPECT_FALSE(a.uses_magnetometer());
}

TEST(AngularRate, WithoutAUsableAccelerometerIntegratesFromIdentityAndSkipsNonPositiveSteps) {
    AngularRate f;
    ImuSample s;
    s.gyro_rads = {0.0, 0.0, 1.0};  // no accelerometer reading: nothing to start from yet
    f.update(s, 0.0);
    EXPECT_TRUE(f.flags().initialising);
    EXPECT_LT(angular_distance_rad(f.orientation(), Eigen::Quaterniond::Identity()), 1e-15);
    f.update(s, -0.01);
    f.update(s, std::numeric_limits<double>::quiet_NaN());
    EXPECT_LT(angular_distance_rad(f.orientation(), Eigen::Quaterniond::Identity()), 1e-15);
    f.update(s, 0.5);
    EXPECT_NEAR(yaw_rad(f.orientation()), 0.5, 1e-12);
    EXPECT_NEAR(yaw_rad(f.orientation()) / kDeg, 28.6479, 1e-3);
}

// Issue 15: from the identity the integration started 159 deg off on a sequence that does not
// start level and north. It starts from the first sample's accelerometer and magnetometer.
TEST(AngularRate, StartsFromTheFirstSamplesAccelerometerAndMagnetometer) {
    std::mt19937 rng(3);
    const Eigen::Quaterniond truth = from_euler_zyx({0.5, -0.35, 2.6});  // rolled, pitched, facing south-west
    AngularRate f;
    f.update(testing::reading(truth, rng), 0.0);
    EXPECT_FALSE(f.flags().initialising);
    EXPECT_FALSE(f.flags().mag_ignored);
    EXPECT_LT(angular_distance_rad(f.orientation(), truth) / kDeg, 1.0);
    // From then on only the gyro counts: the next samples' acc and mag change nothing.
    const Eigen::Quaterniond start = f.orientation();
    ImuSample s = testing::reading(from_euler_zyx({0.0, 0.0, 0.0}), rng);
    s.gyro_rads.setZero();
    f.update(s, 0.01);
    EXPECT_TRUE(f.flags().acc_ignored);
    EXPECT_TRUE(f.flags().mag_ignored);
    EXPECT_EQ(f.orientation().coeffs(), start.coeffs());
}

TEST(AngularRate, StartsFromTheTiltAloneWithoutAPlausibleFieldOrWhenToldTo) {
    std::mt19937 rng(4);
    const Eigen::Quaterniond truth = from_euler_zyx({0.4, 0.2, 1.9});
    ImuSample s = testing::reading(truth, rng);
    for (int variant = 0; variant < 2; ++variant) {
        AngularRateParams p;
        ImuSample first = s;
        if (variant == 0) {
            first.mag_uT = Eigen::Vector3d(0.0, 400.0, 0.0);  // a magnet, not the earth
        } else {
            p.start_from_magnetometer = false;
        }
        AngularRate f(p);
        f.update(first, 0.0);
        EXPECT_TRUE(f.flags().mag_ignored);
        EXPECT_LT(testing::inclination_error_rad(f.orientation(), truth) / kDeg, 1.0);
        EXPECT_NEAR(yaw_rad(f.orientation()), 0.0, 1e-9) << "tilt only: yaw 0";
    }
}

// The AHRS reference sequence (tests/data/ahrs) starts rolled, pitched and turned 88.6 deg from
// the identity. Started from the identity, angular-rate scored 77.5 deg total RMSE on it; from its
// first sample it starts within a degree of the truth (measured 0.96 deg: the first sample's
// accelerometer sees its own motion and noise) and scores 18.2 deg, what the gyro's drift leaves.
TEST(AngularRate, StartsWithinADegreeOfTheTruthOnTheReferenceSequence) {
    const ImuRecording& rec = testing::reference_inputs();
    const auto truth = testing::reference_truth();
    ASSERT_GT(angular_distance_rad(truth.front(), Eigen::Quaterniond::Identity()) / kDeg, 80.0);
    auto est = build_estimator("angular-rate", false);
    const auto q = run_estimator(*est, rec.samples, 100.0);
    EXPECT_LT(angular_distance_rad(q.front(), truth.front()) / kDeg, 1.5);
}

// A reset() start (fuse --param q0, the reference fidelity test's truth) is kept: the first
// sample does not overwrite it.
TEST(AngularRate, ResetStartIsKept) {
    std::mt19937 rng(5);
    const Eigen::Quaterniond q0 = from_euler_zyx({-0.2, 0.1, -1.0});
    AngularRate f;
    f.reset(q0);
    f.update(testing::reading(from_euler_zyx({0.6, 0.0, 2.0}), rng, Eigen::Vector3d::Zero(), 0.0, 0.0, 0.0), 0.0);
    EXPECT_LT(angular_distance_rad(f.orientation(), q0), 1e-15);
}

}  // namespace
}  // namespace reckon
