// Properties every estimator shares, checked over the whole registry (each algorithm, and its
// IMU-only variant where it has one): unit norm, convergence at rest, tracking a rotation about
// z, and refusing non-finite input without corrupting the state.
#include "common/fusion/estimator_registry.hpp"
#include "common/math/quaternion.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace reckon {
namespace estimator_properties_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

constexpr double kDeg = std::numbers::pi / 180.0;
const Eigen::Vector3d kFieldEnu_uT(0.0, 29.453, -28.176);

struct Variant {
    const EstimatorInfo* info;
    bool use_mag;
};

bool uses_acc(const Variant& v) { return v.info->name != "angular-rate"; }
// Yaw is observable with a magnetometer, or followable with a gyro.
bool heading_followable(const Variant& v) { return v.use_mag || v.info->gyro != SensorUse::none; }

template <typename Pred>
std::vector<Variant> variants_where(Pred keep) {
    std::vector<Variant> v;
    for (const EstimatorInfo& info : estimator_registry()) {
        if (info.magnetometer != SensorUse::none && keep(Variant{&info, true})) v.push_back({&info, true});
        if (info.has_imu_variant() && keep(Variant{&info, false})) v.push_back({&info, false});
    }
    return v;
}

std::string variant_name(const ::testing::TestParamInfo<Variant>& p) {
    std::string n(p.param.info->name);
    for (char& c : n) c = c == '-' ? '_' : c;
    return n + (p.param.use_mag ? "_marg" : "_imu");
}

ImuSample reading(const Eigen::Quaterniond& truth, const Eigen::Vector3d& gyro, std::mt19937& rng, double noise) {
    std::normal_distribution<double> n(0.0, noise);
    ImuSample s;
    s.gyro_rads = gyro + Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.01;
    s.acc_mps2 = truth.conjugate() * Eigen::Vector3d(0, 0, 9.81) + Eigen::Vector3d(n(rng), n(rng), n(rng));
    s.mag_uT = truth.conjugate() * kFieldEnu_uT + Eigen::Vector3d(n(rng), n(rng), n(rng)) * 5.0;
    return s;
}

double inclination_error_rad(const Eigen::Quaterniond& est, const Eigen::Quaterniond& truth) {
    const Eigen::Vector3d a = est.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d b = truth.conjugate() * Eigen::Vector3d::UnitZ();
    return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

class EstimatorProperties : public ::testing::TestWithParam<Variant> {
protected:
    std::unique_ptr<Estimator> make() const { return build_estimator(GetParam().info->name, GetParam().use_mag); }
};
// The same fixture, instantiated over the variants a property applies to.
class AidedEstimator : public EstimatorProperties {};
class HeadingFollowingEstimator : public EstimatorProperties {};

TEST_P(EstimatorProperties, KeepsUnitNorm) {
    auto est = make();
    std::mt19937 rng(1);
    Eigen::Quaterniond truth = Eigen::Quaterniond::Identity();
    const Eigen::Vector3d w(0.4, -0.3, 0.8);
    for (int i = 0; i < 2000; ++i) {
        truth = integrate_body_rate(truth, w, 0.01);
        est->update(reading(truth, w, rng, 0.02), i == 0 ? 0.0 : 0.01);
        ASSERT_NEAR(est->orientation().norm(), 1.0, 1e-6) << "sample " << i;
    }
    EXPECT_EQ(est->uses_magnetometer(), GetParam().use_mag);
}

TEST_P(AidedEstimator, ConvergesAtRest) {
    const Eigen::Quaterniond truth = from_euler_zyx({20 * kDeg, -30 * kDeg, 110 * kDeg});
    auto est = make();
    std::mt19937 rng(2);
    for (int i = 0; i < 100 * 120; ++i) est->update(reading(truth, Eigen::Vector3d::Zero(), rng, 0.01), i == 0 ? 0.0 : 0.01);
    EXPECT_LT(inclination_error_rad(est->orientation(), truth), 1.0 * kDeg);
    if (GetParam().use_mag) {
        EXPECT_LT(angular_distance_rad(est->orientation(), truth), 2.0 * kDeg);
    }
}

TEST_P(HeadingFollowingEstimator, TracksARotationAboutZ) {
    auto est = make();
    std::mt19937 rng(3);
    const double rate = 45 * kDeg;
    est->reset(Eigen::Quaterniond::Identity());
    double worst = 0.0;
    for (int i = 0; i <= 800; ++i) {
        const Eigen::Quaterniond truth = rotation_about_z(rate * i * 0.01);
        est->update(reading(truth, {0, 0, rate}, rng, 0.0), i == 0 ? 0.0 : 0.01);
        if (i > 100) worst = std::max(worst, angular_distance_rad(est->orientation(), truth));
    }
    EXPECT_LT(worst, 2.0 * kDeg);
}

TEST_P(EstimatorProperties, RejectsNonFiniteInputWithoutCorruptingState) {
    auto est = make();
    std::mt19937 rng(4);
    const Eigen::Quaterniond truth = from_euler_zyx({0.1, 0.2, 0.3});
    for (int i = 0; i < 50; ++i) est->update(reading(truth, Eigen::Vector3d::Zero(), rng, 0.01), 0.01);
    const Eigen::Quaterniond before = est->orientation();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int field = 0; field < 3; ++field) {
        ImuSample bad = reading(truth, Eigen::Vector3d::Zero(), rng, 0.01);
        if (field == 0) bad.gyro_rads.y() = nan;
        if (field == 1) bad.acc_mps2.x() = std::numeric_limits<double>::infinity();
        if (field == 2) bad.t_s = nan, bad.acc_mps2.z() = nan;
        est->update(bad, 0.01);
        EXPECT_TRUE(est->flags().input_rejected) << "field " << field;
        EXPECT_TRUE(est->orientation().coeffs().allFinite());
        // Compared by coefficients: acos near 1 cannot resolve below ~1e-8 rad.
        EXPECT_LT((est->orientation().coeffs() - before.coeffs()).norm(), 1e-12) << "field " << field;
    }
    est->update(reading(truth, Eigen::Vector3d::Zero(), rng, 0.01), 0.01);
    EXPECT_FALSE(est->flags().input_rejected);
    EXPECT_TRUE(est->orientation().coeffs().allFinite());
}

TEST_P(EstimatorProperties, MissingMagnetometerIsNotReadAsZero) {
    auto est = make();
    std::mt19937 rng(5);
    const Eigen::Quaterniond truth = rotation_about_z(60 * kDeg);
    est->reset(truth);
    for (int i = 0; i < 300; ++i) {
        ImuSample s = reading(truth, Eigen::Vector3d::Zero(), rng, 0.0);
        if (i % 2 == 1) s.mag_uT.reset();  // the magnetometer is slower than the IMU
        est->update(s, 0.01);
        ASSERT_TRUE(est->orientation().coeffs().allFinite());
    }
    if (uses_acc(GetParam())) {
        EXPECT_LT(inclination_error_rad(est->orientation(), truth), 1.0 * kDeg);
    }
}

INSTANTIATE_TEST_SUITE_P(All, EstimatorProperties, ::testing::ValuesIn(variants_where([](const Variant&) { return true; })),
                         variant_name);
// Gyro-only integration has nothing to converge to: it holds its start.
INSTANTIATE_TEST_SUITE_P(All, AidedEstimator, ::testing::ValuesIn(variants_where(uses_acc)), variant_name);
// Without gyro and magnetometer (a static tilt-only estimator) yaw is not observable.
INSTANTIATE_TEST_SUITE_P(All, HeadingFollowingEstimator, ::testing::ValuesIn(variants_where(heading_followable)),
                         variant_name);

TEST(Registry, EveryEntryIsComplete) {
    ASSERT_FALSE(estimator_registry().empty());
    for (const EstimatorInfo& info : estimator_registry()) {
        EXPECT_FALSE(info.name.empty());
        EXPECT_FALSE(info.citation.empty()) << info.name;
        EXPECT_NE(info.make, nullptr) << info.name;
        for (const ParamSpec& p : info.params) {
            EXPECT_FALSE(p.unit.empty()) << info.name << "." << p.key;
            EXPECT_GE(p.default_marg, p.min_value) << info.name << "." << p.key;
            EXPECT_LE(p.default_marg, p.max_value) << info.name << "." << p.key;
        }
        auto e = build_estimator(info.name, info.magnetometer != SensorUse::none);
        EXPECT_EQ(e->name(), info.name);
    }
}

TEST(Registry, ParameterErrorsNameTheKey) {
    auto message = [](auto&& f) {
        try {
            f();
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(message([] { build_estimator("nope"); }).find("unknown algorithm 'nope'"), std::string::npos);
    EXPECT_NE(message([] { build_estimator("madgwick", true, {{"gian", 0.1}}); }).find("'gian'"), std::string::npos);
    EXPECT_NE(message([] { build_estimator("madgwick", true, {{"gain", -1.0}}); }).find("'gain' must be within"),
              std::string::npos);
    const ParamValues v = resolve_params(*find_estimator("madgwick"), false, {});
    EXPECT_DOUBLE_EQ(v.at("gain"), 0.033);  // the IMU variant's own default
}

}  // namespace estimator_properties_test
}  // namespace reckon
