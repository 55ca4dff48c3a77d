// The single-sample (acc + mag) estimators and ROLEQ: exact recovery on noise-free readings over
// all attitudes (every heading including +-180 deg, large tilts, the closed forms' half-turn
// singularities), sign continuity, absent/implausible/degenerate magnetometer, zero
// accelerometer, the fixed-dip mode, and the pieces the solvers share.
#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/flae.hpp"
#include "common/fusion/roleq.hpp"
#include "common/fusion/static_estimator.hpp"
#include "common/fusion/tilt.hpp"
#include "common/fusion/wahba.hpp"
#include "common/math/quaternion.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace reckon {
namespace static_estimators_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

constexpr double kDeg = std::numbers::pi / 180.0;
const Eigen::Vector3d kFieldEnu_uT(0.0, 29.453, -28.176);  // Funchal-like, dip 43.73 deg down

const std::vector<std::string> kStatic = {"davenport", "famc", "flae", "oleq", "quest", "saam", "tilt"};

ImuSample exact_reading(const Eigen::Quaterniond& truth, const Eigen::Vector3d& field_enu = kFieldEnu_uT) {
    ImuSample s;
    s.acc_mps2 = truth.conjugate() * Eigen::Vector3d(0, 0, 9.81);
    s.mag_uT = truth.conjugate() * field_enu;
    return s;
}

Eigen::Quaterniond random_attitude(std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

// The attitudes where closed forms break: every half turn about a principal or diagonal axis of
// ENU and NWU (q_w = 0 or another component 0), level at every heading, pitch near +-90 deg.
std::vector<Eigen::Quaterniond> hard_attitudes() {
    std::vector<Eigen::Quaterniond> out;
    for (double yaw = -180.0; yaw <= 180.0; yaw += 15.0) {
        for (double pitch : {-89.999, -60.0, 0.0, 45.0, 89.999}) {
            for (double roll : {-180.0, -90.0, -0.001, 0.0, 30.0, 179.999}) {
                out.push_back(from_euler_zyx({roll * kDeg, pitch * kDeg, yaw * kDeg}));
            }
        }
    }
    for (double yaw : {179.999, -179.999, 90.0 + 179.999, 90.0 - 180.0}) out.push_back(rotation_about_z(yaw * kDeg));
    const double c = std::sqrt(0.5);
    for (const Eigen::Vector3d& axis : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1),
                                       Eigen::Vector3d(c, c, 0), Eigen::Vector3d(c, -c, 0), Eigen::Vector3d(c, 0, c),
                                       Eigen::Vector3d(0, c, c), Eigen::Vector3d(1, 1, 1).normalized()}) {
        out.emplace_back(0.0, axis.x(), axis.y(), axis.z());
        out.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi - 1e-7, axis)));
    }
    return out;
}

// Rotation angle between two attitudes, precise near zero (2 acos |dot| bottoms out at ~3e-8).
double distance_rad(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
    const Eigen::Quaterniond d = a.conjugate() * b;
    return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

// Twist about the world vertical (the heading part of a swing-twist split), in (-pi, pi].
double heading_rad(const Eigen::Quaterniond& q) { return 2.0 * std::atan2(q.z(), q.w()); }

double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

double inclination_error_rad(const Eigen::Quaterniond& est, const Eigen::Quaterniond& truth) {
    const Eigen::Vector3d a = est.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d b = truth.conjugate() * Eigen::Vector3d::UnitZ();
    return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

class StaticEstimatorTest : public ::testing::TestWithParam<std::string> {
protected:
    std::unique_ptr<Estimator> make(const ParamValues& overrides = {}) const {
        return build_estimator(GetParam(), true, overrides);
    }
};

TEST_P(StaticEstimatorTest, RegistryEntryIsStatic) {
    const EstimatorInfo* info = find_estimator(GetParam());
    ASSERT_NE(info, nullptr);
    EXPECT_FALSE(info->recursive);
    EXPECT_EQ(info->gyro, SensorUse::none);
    EXPECT_EQ(info->magnetometer, GetParam() == "tilt" ? SensorUse::optional : SensorUse::required);
    EXPECT_EQ(make()->name(), GetParam());
}

TEST_P(StaticEstimatorTest, RecoversRandomAttitudesExactly) {
    auto est = make();
    std::mt19937 rng(11);
    double worst = 0.0;
    for (int i = 0; i < 20000; ++i) {
        const Eigen::Quaterniond truth = random_attitude(rng);
        est->update(exact_reading(truth), 0.01);
        ASSERT_FALSE(est->flags().mag_ignored);
        worst = std::max(worst, distance_rad(est->orientation(), truth));
    }
    EXPECT_LT(worst, 1e-7 * kDeg) << "worst " << worst / kDeg << " deg";
}

TEST_P(StaticEstimatorTest, RecoversTheClosedFormsSingularAttitudesExactly) {
    auto est = make();
    double worst = 0.0;
    std::string where;
    for (const Eigen::Quaterniond& truth : hard_attitudes()) {
        est->update(exact_reading(truth), 0.01);
        ASSERT_TRUE(est->orientation().coeffs().allFinite());
        const double e = distance_rad(est->orientation(), truth);
        if (e > worst) worst = e, where = std::to_string(truth.w()) + " " + std::to_string(truth.x()) + " " +
                                       std::to_string(truth.y()) + " " + std::to_string(truth.z());
    }
    EXPECT_LT(worst, 1e-6 * kDeg) << "worst " << worst / kDeg << " deg at q = " << where;
}

TEST_P(StaticEstimatorTest, DoesNotDependOnTheSensorUnits) {
    // The AHRS library's Davenport weighs raw vectors, so the magnetometer's unit picks the
    // answer; ours uses directions only.
    std::mt19937 rng(12);
    auto a = make();
    auto b = make();
    for (int i = 0; i < 200; ++i) {
        ImuSample s = exact_reading(random_attitude(rng));
        std::normal_distribution<double> n(0.0, 1.0);
        s.acc_mps2 += 0.3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
        *s.mag_uT += 2.0 * Eigen::Vector3d(n(rng), n(rng), n(rng));
        a->update(s, 0.01);
        ImuSample scaled = s;
        scaled.acc_mps2 /= 9.81;   // g instead of m/s^2
        *scaled.mag_uT *= 2.5;     // still a plausible field strength
        b->update(scaled, 0.01);
        EXPECT_LT(distance_rad(a->orientation(), b->orientation()), 1e-9);
    }
}

TEST_P(StaticEstimatorTest, SignIsContinuousThroughFullTurns) {
    // Two full turns about a tilted axis: every half turn of every component is crossed.
    auto est = make();
    const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    Eigen::Quaterniond previous;
    for (int i = 0; i <= 1440; ++i) {
        const Eigen::Quaterniond truth(Eigen::AngleAxisd(i * 0.5 * kDeg, axis));
        est->update(exact_reading(truth * from_euler_zyx({0.2, -0.4, 0.0})), 0.01);
        const Eigen::Quaterniond q = est->orientation();
        if (i == 0) {
            EXPECT_GE(q.w(), 0.0);  // the first output of a fresh estimator has w >= 0
        } else {
            ASSERT_GT(q.coeffs().dot(previous.coeffs()), 0.99) << "step " << i;
        }
        previous = q;
    }
}

TEST_P(StaticEstimatorTest, ResetSetsTheOutput) {
    auto est = make();
    EXPECT_TRUE(est->flags().initialising);
    const Eigen::Quaterniond q0 = from_euler_zyx({0.3, 0.2, -2.0});
    est->reset(q0);
    EXPECT_FALSE(est->flags().initialising);
    EXPECT_LT(distance_rad(est->orientation(), q0), 1e-12);
    // The next output keeps the sign of the reset attitude even when that had w < 0.
    est->reset(Eigen::Quaterniond(-q0.coeffs()));
    est->update(exact_reading(q0), 0.01);
    EXPECT_GT(est->orientation().coeffs().dot(-q0.coeffs()), 0.999);
}

TEST_P(StaticEstimatorTest, AbsentOrImplausibleMagnetometerKeepsThePreviousHeading) {
    auto est = make();
    const Eigen::Quaterniond before = from_euler_zyx({0.1, -0.2, 2.5});
    est->update(exact_reading(before), 0.01);
    const double heading_before = heading_rad(est->orientation());

    const Eigen::Quaterniond tilted = from_euler_zyx({-0.6, 0.4, 2.9});
    for (int variant = 0; variant < 4; ++variant) {
        ImuSample s = exact_reading(tilted);
        if (variant == 0) s.mag_uT.reset();
        if (variant == 1) *s.mag_uT *= 20.0;  // ~800 uT: a magnet, not the Earth
        if (variant == 2) *s.mag_uT *= 0.1;   // ~4 uT: a shield or a dead sensor
        if (variant == 3) (*s.mag_uT)(1) = std::numeric_limits<double>::quiet_NaN();
        auto e = make();
        e->update(exact_reading(before), 0.01);
        e->update(s, 0.01);
        EXPECT_TRUE(e->flags().mag_ignored) << "variant " << variant;
        EXPECT_FALSE(e->flags().input_rejected) << "variant " << variant;
        // Tilt from this sample, heading (twist about up) from the previous output.
        EXPECT_LT(inclination_error_rad(e->orientation(), tilted), 1e-9) << "variant " << variant;
        EXPECT_NEAR(wrap(heading_rad(e->orientation()) - heading_before), 0.0, 1e-9) << "variant " << variant;
    }
}

TEST_P(StaticEstimatorTest, FieldParallelToGravityIsTreatedAsAbsent) {
    auto est = make();
    const Eigen::Quaterniond q = from_euler_zyx({0.2, 0.1, 1.0});
    est->update(exact_reading(q), 0.01);
    for (const double sign : {1.0, -1.0}) {
        ImuSample s = exact_reading(q, Eigen::Vector3d(0.0, 0.0, -40.0 * sign));  // field straight down/up
        est->update(s, 0.01);
        EXPECT_TRUE(est->flags().mag_ignored);
        EXPECT_TRUE(est->orientation().coeffs().allFinite());
        EXPECT_LT(distance_rad(est->orientation(), q), 1e-9);
    }
}

TEST_P(StaticEstimatorTest, ZeroAccelerometerLeavesTheOutputAlone) {
    auto est = make();
    const Eigen::Quaterniond q = from_euler_zyx({0.2, 0.1, 1.0});
    est->update(exact_reading(q), 0.01);
    ImuSample s = exact_reading(q);
    s.acc_mps2.setZero();  // free fall, or a dead sensor
    est->update(s, 0.01);
    EXPECT_TRUE(est->flags().acc_ignored);
    EXPECT_FALSE(est->flags().input_rejected);
    EXPECT_LT(distance_rad(est->orientation(), q), 1e-12);

    // A fresh estimator fed zero acceleration has nothing to go on: identity, still initialising.
    auto fresh = make();
    fresh->update(s, 0.01);
    EXPECT_TRUE(fresh->flags().initialising);
    EXPECT_TRUE(fresh->orientation().coeffs().allFinite());
}

TEST_P(StaticEstimatorTest, IgnoresGyroAndTimeStep) {
    auto a = make();
    auto b = make();
    const ImuSample s = exact_reading(from_euler_zyx({0.3, -0.2, 0.7}));
    ImuSample spun = s;
    spun.gyro_rads = {3.0, -2.0, 5.0};
    a->update(s, 0.01);
    b->update(spun, 7.0);
    EXPECT_LT(distance_rad(a->orientation(), b->orientation()), 1e-15);
}

INSTANTIATE_TEST_SUITE_P(Static, StaticEstimatorTest, ::testing::ValuesIn(kStatic),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

// The eigen-solvers with a fixed reference dip: with noisy readings the reference pair no longer
// matches the measured pair, the weights matter, and QUEST, FLAE and OLEQ must all land on
// Davenport's eigenvector (the exact optimum of Wahba's problem).
TEST(WahbaSolvers, AgreeOnTheOptimumWithAFixedDipAndUnequalWeights) {
    std::mt19937 rng(21);
    std::normal_distribution<double> n(0.0, 1.0);
    const ParamValues fixed = {{"dip_from_sample", 0.0}, {"magnetic_dip", 43.73}, {"acc_weight", 0.8}, {"mag_weight", 0.3}};
    auto davenport = build_estimator("davenport", true, fixed);
    std::vector<std::unique_ptr<Estimator>> others;
    for (const char* name : {"quest", "flae", "oleq"}) others.push_back(build_estimator(name, true, fixed));
    double worst = 0.0, mismatch = 0.0;
    for (int i = 0; i < 5000; ++i) {
        ImuSample s = exact_reading(random_attitude(rng));
        s.acc_mps2 += 1.0 * Eigen::Vector3d(n(rng), n(rng), n(rng));  // linear acceleration
        *s.mag_uT += 3.0 * Eigen::Vector3d(n(rng), n(rng), n(rng));    // disturbance
        davenport->update(s, 0.01);
        for (auto& e : others) {
            e->update(s, 0.01);
            worst = std::max(worst, distance_rad(e->orientation(), davenport->orientation()));
        }
        // The fixed dip makes the answer differ from the accelerometer-first one.
        mismatch = std::max(mismatch, inclination_error_rad(davenport->orientation(),
                                                            orientation_from_acc_mag(s.acc_mps2, *s.mag_uT)));
    }
    EXPECT_LT(worst, 1e-8 * kDeg) << "worst " << worst / kDeg << " deg";
    EXPECT_GT(mismatch, 0.5 * kDeg);
}

TEST(WahbaSolvers, WithTheTrueFixedDipRecoverExactReadingsExactly) {
    std::mt19937 rng(22);
    for (const char* name : {"davenport", "quest", "flae", "oleq"}) {
        auto est = build_estimator(name, true, {{"dip_from_sample", 0.0}, {"magnetic_dip", 43.7302}});
        double worst = 0.0;
        for (int i = 0; i < 2000; ++i) {
            const Eigen::Quaterniond truth = random_attitude(rng);
            est->update(exact_reading(truth), 0.01);
            worst = std::max(worst, distance_rad(est->orientation(), truth));
        }
        // 43.7302 deg is the field's dip to 1e-4 deg; the answer is off by a fraction of that.
        EXPECT_LT(worst, 1e-3 * kDeg) << name << ": worst " << worst / kDeg << " deg";
    }
}

TEST(WahbaPieces, DavenportMatrixIsTheGainQuadraticForm) {
    std::mt19937 rng(23);
    std::normal_distribution<double> n(0.0, 1.0);
    const Eigen::Vector3d up = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const Eigen::Vector3d mag = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const ObservationPair obs = acc_mag_observations(up, mag, 0.7, 0.4, magnetic_dip(false, 60.0));
    const Eigen::Matrix4d k = davenport_matrix(obs);
    for (int i = 0; i < 100; ++i) {
        const Eigen::Quaterniond q = random_attitude(rng);
        const Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
        const double gain = 0.7 * obs.acc.world.dot(q * up) + 0.4 * obs.mag.world.dot(q * mag);
        EXPECT_NEAR(v.dot(k * v), gain, 1e-12);
    }
}

TEST(WahbaPieces, MeasuredDipMatchesTheFieldsInclination) {
    const Eigen::Quaterniond q = from_euler_zyx({0.4, -0.3, 2.0});
    const ImuSample s = exact_reading(q);
    const Eigen::Vector3d r =
        magnetic_dip(true, 0.0).world_direction(s.acc_mps2.normalized(), s.mag_uT->normalized());
    EXPECT_LT((r - kFieldEnu_uT.normalized()).norm(), 1e-12);
}

TEST(WahbaPieces, BodyHalfTurnIsUndone) {
    std::mt19937 rng(24);
    for (int axis = 0; axis < 3; ++axis) {
        const Eigen::Quaterniond q = random_attitude(rng);
        const Eigen::Vector3d v(0.3, -0.7, 0.2);
        // If q maps v to world w, the solution for the turned body maps the turned v to w too.
        const Eigen::Quaterniond p = undo_body_half_turn(Eigen::Quaterniond::Identity(), axis);  // the turn
        const Eigen::Quaterniond turned = q * p.conjugate();
        EXPECT_LT((turned * body_half_turn(v, axis) - q * v).norm(), 1e-12);
        EXPECT_LT(distance_rad(undo_body_half_turn(turned, axis), q), 1e-12);
    }
}

TEST(WahbaPieces, TiltWithHeadingKeepsTheTwistAboutTheVertical) {
    const Eigen::Quaterniond previous = from_euler_zyx({0.3, 0.2, -2.2});
    const Eigen::Quaterniond truth = from_euler_zyx({-0.5, 0.6, 0.4});
    const Eigen::Vector3d up_b = truth.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Quaterniond q = tilt_with_heading_of(previous, up_b);
    EXPECT_LT((q * up_b - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
    EXPECT_NEAR(wrap(heading_rad(q) - heading_rad(previous)), 0.0, 1e-12);
    // Upside down: still finite and still consistent with the reading.
    const Eigen::Quaterniond flipped = tilt_with_heading_of(Eigen::Quaterniond::Identity(), -Eigen::Vector3d::UnitZ());
    EXPECT_TRUE(flipped.coeffs().allFinite());
    EXPECT_LT((flipped * -Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
}

TEST(Flae, QuarticRootIsTheLargestEigenvalue) {
    // FLAE's characteristic quartic of random symmetric traceless matrices, including the
    // structured ones of two observations, against the self-adjoint eigen-solver.
    std::mt19937 rng(25);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < 5000; ++i) {
        Eigen::Matrix4d m;
        if (i % 2 == 0) {
            const Eigen::Matrix4d a = Eigen::Matrix4d::NullaryExpr([&] { return n(rng); });
            m = a + a.transpose();
            m -= (m.trace() / 4.0) * Eigen::Matrix4d::Identity();
        } else {
            const Eigen::Vector3d up = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
            const Eigen::Vector3d mag = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
            m = davenport_matrix(acc_mag_observations(up, mag, 0.5, 0.5, magnetic_dip(i % 4 == 1, 40.0)));
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(m);
        const double p = -0.5 * (m * m).trace();
        const double q = -(m * m * m).trace() / 3.0;
        const double largest = largest_real_quartic_root(p, q, m.determinant());
        EXPECT_NEAR(largest, eig.eigenvalues()(3), 1e-6 * std::max(1.0, std::abs(eig.eigenvalues()(3)))) << i;
    }
}

TEST(Tilt, ImuOnlyVariantHasYawZero) {
    Tilt tilt(TiltParams{false});
    EXPECT_FALSE(tilt.uses_magnetometer());
    const EulerZyx e{0.4, -0.7, 2.0};
    ImuSample s = exact_reading(from_euler_zyx(e));
    tilt.update(s, 0.01);
    EXPECT_TRUE(tilt.flags().mag_ignored);
    EXPECT_LT(distance_rad(tilt.orientation(), from_euler_zyx({e.roll_rad, e.pitch_rad, 0.0})), 1e-12);
    // The magnetometer is not read even when present; yaw stays 0 after a MARG-like history.
    tilt.reset(from_euler_zyx({0.0, 0.0, 1.0}));
    tilt.update(s, 0.01);
    EXPECT_NEAR(to_euler_zyx(tilt.orientation()).yaw_rad, 0.0, 1e-12);
}

TEST(Tilt, PitchOfNinetyDegreesStaysExact) {
    auto tilt = build_estimator("tilt");
    for (double yaw : {-170.0, -30.0, 0.0, 80.0, 180.0}) {
        for (double pitch : {-90.0, 90.0}) {
            const Eigen::Quaterniond truth = from_euler_zyx({0.0, pitch * kDeg, yaw * kDeg});
            tilt->update(exact_reading(truth), 0.01);
            EXPECT_LT(distance_rad(tilt->orientation(), truth), 1e-9) << pitch << " " << yaw;
        }
    }
}

// ROLEQ: recursive (gyro prediction + one OLEQ step per sample).
ImuSample moving_reading(const Eigen::Quaterniond& truth, const Eigen::Vector3d& gyro) {
    ImuSample s = exact_reading(truth);
    s.gyro_rads = gyro;
    return s;
}

TEST(Roleq, RegistryEntryIsRecursiveAndNeedsTheMagnetometer) {
    const EstimatorInfo* info = find_estimator("roleq");
    ASSERT_NE(info, nullptr);
    EXPECT_TRUE(info->recursive);
    EXPECT_EQ(info->gyro, SensorUse::required);
    EXPECT_EQ(info->magnetometer, SensorUse::required);
    EXPECT_FALSE(info->has_imu_variant());
    EXPECT_THROW(build_estimator("roleq", false), std::invalid_argument);
}

TEST(Roleq, FirstSampleInitialisesFromOleq) {
    Roleq r;
    const Eigen::Quaterniond truth = from_euler_zyx({0.3, -0.5, 2.9});
    r.update(exact_reading(truth), 0.0);
    EXPECT_FALSE(r.flags().initialising);
    EXPECT_LT(distance_rad(r.orientation(), truth), 1e-9);
}

TEST(Roleq, ConvergesFromAFarStartAndTracksARotation) {
    Roleq r;
    r.reset(from_euler_zyx({1.0, -0.8, -2.5}));
    const Eigen::Vector3d w(0.2, -0.1, 0.6);
    Eigen::Quaterniond truth = from_euler_zyx({0.1, 0.2, 0.3});
    for (int i = 0; i < 1000; ++i) {
        truth = integrate_body_rate(truth, w, 0.01);
        r.update(moving_reading(truth, w), 0.01);
    }
    EXPECT_LT(distance_rad(r.orientation(), truth), 1e-6);
}

TEST(Roleq, WithoutMagnetometerTheGyroCarriesTheHeading) {
    Roleq r;
    Eigen::Quaterniond truth = from_euler_zyx({0.1, 0.2, 0.3});
    r.reset(truth);
    const Eigen::Vector3d w(0.0, 0.0, 0.5);
    for (int i = 0; i < 200; ++i) {
        truth = integrate_body_rate(truth, w, 0.01);
        ImuSample s = moving_reading(truth, w);
        s.mag_uT.reset();
        r.update(s, 0.01);
        EXPECT_TRUE(r.flags().mag_ignored);
    }
    EXPECT_LT(distance_rad(r.orientation(), truth), 1e-9);
}

TEST(Roleq, WithoutAccelerometerOnlyTheGyroPropagates) {
    Roleq r;
    Eigen::Quaterniond truth = from_euler_zyx({0.1, 0.2, 0.3});
    r.reset(truth);
    const Eigen::Vector3d w(0.3, 0.0, 0.2);
    ImuSample s = moving_reading(truth, w);
    s.acc_mps2.setZero();
    r.update(s, 0.1);
    EXPECT_TRUE(r.flags().acc_ignored);
    EXPECT_LT(distance_rad(r.orientation(), integrate_body_rate(truth, w, 0.1)), 1e-12);
}

// The paper's field reference is the site's: it then constrains the tilt as the accelerometer
// does. Learnt from the data, the reference dip must settle on the site's (here 68 deg, not the
// 43.73 deg default of the fixed mode) and, under a linear acceleration that swings to and fro,
// keep the tilt closer to the truth than a reference that takes each sample's own dip.
TEST(Roleq, LearnsTheSiteDipAndSoResistsLinearAcceleration) {
    const Eigen::Vector3d berlin_uT(0.0, 18.0, -44.55);  // dip atan(44.55 / 18) = 68.0 deg
    const double dip_deg = std::atan2(44.55, 18.0) / kDeg;
    const Eigen::Quaterniond truth = from_euler_zyx({0.2, -0.3, 1.1});
    Roleq learnt;
    RoleqParams per_sample_params;
    per_sample_params.dip_time_constant_s = 0.0;
    Roleq per_sample(per_sample_params);
    learnt.reset(truth);
    per_sample.reset(truth);
    double tilt_learnt = 0.0, tilt_per_sample = 0.0;
    for (int i = 0; i < 6000; ++i) {
        ImuSample s = exact_reading(truth, berlin_uT);
        s.acc_mps2 += Eigen::Vector3d((i / 50) % 2 == 0 ? 1.5 : -1.5, 0.0, 0.0);  // 1 Hz square wave, body x
        learnt.update(s, 0.01);
        per_sample.update(s, 0.01);
        if (i >= 5000) {
            tilt_learnt = std::max(tilt_learnt, inclination_error_rad(learnt.orientation(), truth));
            tilt_per_sample = std::max(tilt_per_sample, inclination_error_rad(per_sample.orientation(), truth));
        }
    }
    // The acceleration tilts the measured "up" by +-8.7 deg, which lowers the mean of
    // up . field by 1 - cos(8.7 deg) (second order, never zero-mean): ~1 deg of dip here.
    EXPECT_NEAR(learnt.reference_dip_deg(), dip_deg, 1.5);
    EXPECT_LT(tilt_learnt, 0.8 * tilt_per_sample) << tilt_learnt / kDeg << " vs " << tilt_per_sample / kDeg << " deg";
}

TEST(Roleq, FixedDipModeMatchesTheLibrarysEnuCall) {
    auto r = build_estimator("roleq", true, {{"dip_from_sample", 0.0}, {"magnetic_dip", 43.73}});
    const Eigen::Quaterniond truth = from_euler_zyx({-0.2, 0.1, -1.0});
    r->reset(from_euler_zyx({0.0, 0.0, 0.0}));
    for (int i = 0; i < 500; ++i) r->update(exact_reading(truth), 0.01);
    EXPECT_LT(distance_rad(r->orientation(), truth), 1e-3 * kDeg);
}

// Every MARG estimator of this family and of the recursive one (the "reckon" estimators have
// their own tests): a field reading that is implausible (a magnet, a dead sensor, a NaN) is the
// same as no reading at all, flagged, and never read as zeros or as a direction.
TEST(MargEstimators, ImplausibleFieldIsTreatedExactlyAsAbsent) {
    for (const EstimatorInfo& info : estimator_registry()) {
        if (info.magnetometer == SensorUse::none || std::string_view(info.name).starts_with("reckon")) continue;
        for (int variant = 0; variant < 3; ++variant) {
            auto absent = build_estimator(info.name, true);
            auto implausible = build_estimator(info.name, true);
            Eigen::Quaterniond truth = from_euler_zyx({0.2, -0.1, 0.9});
            const Eigen::Vector3d w(0.1, -0.2, 0.3);
            for (int i = 0; i < 200; ++i) {
                truth = integrate_body_rate(truth, w, 0.01);
                ImuSample s = moving_reading(truth, w);
                ImuSample bad = s;
                if (i >= 100 && i % 3 != 0) {
                    s.mag_uT.reset();
                    if (variant == 0) *bad.mag_uT *= 20.0;  // ~800 uT
                    if (variant == 1) *bad.mag_uT *= 0.1;   // ~4 uT
                    if (variant == 2) (*bad.mag_uT)(2) = std::numeric_limits<double>::quiet_NaN();
                }
                const double dt = i == 0 ? 0.0 : 0.01;
                absent->update(s, dt);
                implausible->update(bad, dt);
                ASSERT_EQ(implausible->flags().mag_ignored, absent->flags().mag_ignored) << info.name << " " << i;
                if (!s.mag_uT) {
                    ASSERT_TRUE(implausible->flags().mag_ignored) << info.name << " " << i;
                }
                ASSERT_FALSE(implausible->flags().input_rejected) << info.name << " " << i;
                ASSERT_EQ(implausible->orientation().coeffs(), absent->orientation().coeffs())
                    << info.name << " variant " << variant << " sample " << i;
            }
        }
    }
}

}  // namespace static_estimators_test
}  // namespace reckon
