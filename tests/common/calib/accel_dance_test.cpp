#include "common/calib/accel_dance.hpp"

#include "common/calib/calibration_error.hpp"
#include "common/calib/calibration_procedure.hpp"
#include "common/nav/gravity.hpp"
#include "synthetic_imu.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace reckon {
namespace accel_dance_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

constexpr double kPi = std::numbers::pi;

/// A hand-held figure-eight like the simulator's calib-mag (common/sim/calibration_motion.hpp):
/// the nose sweeps a 1:2 Lissajous curve (yaw +-1 rad, pitch +-pitch_rad) while the person turns
/// round and the board rolls over about its nose (roll_rad > 0: by that much either way only,
/// < 0: all the way round), every period stretched by `slowness`. Still and level for rest_s first.
struct Dance {
    double rest_s = 3.0;
    double slowness = 1.0;
    double pitch_rad = 1.2;
    double roll_rad = -1.0;
    double duration_s = 90.0;
    double rate_hz = 50.0;
    /// The hand's own acceleration (world frame): three smooth random sinusoids per axis of
    /// 0.3-1.2 Hz, this RMS in all [m/s^2].
    double hand_rms_mps2 = 0.0;
    /// The sensor's place relative to the point the hand turns it about, in the body frame [m].
    Eigen::Vector3d lever_arm_m{0, 0, 0};
};

Eigen::Quaterniond dance_attitude(const Dance& d, double t) {
    const double u = std::max(0.0, t - d.rest_s) / d.slowness;
    const double x = std::min(1.0, u / 2.0);
    const double ramp = x * x * (3.0 - 2.0 * x);  // eases in over 2 s of the dance, smoothly
    const double w8 = 2.0 * kPi / 6.0;
    const double yaw = ramp * (2.0 * kPi * u / 41.0 + 1.0 * std::sin(w8 * u));
    const double pitch = ramp * d.pitch_rad * std::sin(2.0 * w8 * u);
    const double roll = d.roll_rad < 0.0 ? 2.0 * kPi * u / 11.0 * ramp : ramp * d.roll_rad * std::sin(2.0 * kPi * u / 11.0);
    return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) *
           Eigen::Quaterniond(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY())) *
           Eigen::Quaterniond(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

/// The dance read by a sensor with accelerometer a_meas = a * f + o and the MPU-9250's noise.
std::vector<ImuSample> record(const Dance& d, const Eigen::Matrix3d& a, const Eigen::Vector3d& o, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const calib_test::SensorErrors noise = calib_test::mpu9250_noise();
    struct Wave {
        double amp, w, phase;
    };
    std::vector<Wave> hand[3];
    for (auto& axis : hand) {
        for (int k = 0; k < 3; ++k) {
            // RMS of a sinusoid is amp / sqrt 2; nine of them share hand_rms.
            axis.push_back({d.hand_rms_mps2 * std::sqrt(2.0 / 9.0), 2.0 * kPi * (0.3 + 0.9 * uniform(rng)),
                            2.0 * kPi * uniform(rng)});
        }
    }
    std::vector<ImuSample> out;
    const double dt = 1.0 / d.rate_hz, h = 1e-4;
    for (int i = 0; i <= static_cast<int>(d.duration_s * d.rate_hz); ++i) {
        const double t = i * dt;
        const Eigen::Quaterniond q = dance_attitude(d, t);
        const Eigen::AngleAxisd turn(dance_attitude(d, t - h).conjugate() * dance_attitude(d, t + h));
        const Eigen::Vector3d w_body = turn.axis() * turn.angle() / (2.0 * h);
        Eigen::Vector3d hand_acc = Eigen::Vector3d::Zero();
        if (t > d.rest_s) {
            for (int ax = 0; ax < 3; ++ax) {
                for (const Wave& wv : hand[ax]) hand_acc[ax] += wv.amp * std::sin(wv.w * (t - d.rest_s) + wv.phase);
            }
        }
        // The sensor at q r from the fixed centre of the turn: its acceleration (q r)''.
        const double hl = 1e-3;
        const Eigen::Vector3d lever_acc = (dance_attitude(d, t + hl) * d.lever_arm_m - 2.0 * (q * d.lever_arm_m) +
                                           dance_attitude(d, t - hl) * d.lever_arm_m) /
                                          (hl * hl);
        const Eigen::Vector3d f = q.conjugate() * (hand_acc + lever_acc + Eigen::Vector3d(0, 0, kStandardGravity_mps2));
        ImuSample s;
        s.t_s = t;
        s.gyro_rads = w_body + noise.gyro_noise_rads * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
        s.acc_mps2 = a * f + o + noise.acc_noise_mps2 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
        out.push_back(s);
    }
    return out;
}

const Eigen::Vector3d kOffset{0.31, -0.22, 0.47};

// Scale and cross-axis errors as a datasheet unit may have them (not symmetric).
Eigen::Matrix3d unit_errors() {
    Eigen::Matrix3d a;
    a << 1.021, 0.012, -0.018,  //
        0.004, 0.976, 0.015,    //
        -0.008, 0.019, 1.011;
    return a;
}

// What the fit can see of A: its symmetric part (A A^T)^(1/2) (the rest is a rotation).
Eigen::Matrix3d symmetric_part(const Eigen::Matrix3d& a) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(a * a.transpose());
    return es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
}

std::string refusal(const std::vector<ImuSample>& samples) {
    try {
        calibrate_accel_dance(samples);
    } catch (const CalibrationRefused& e) {
        return e.what();
    }
    return "(accepted)";
}

TEST(AccelDance, RecoversOffsetAndTheSymmetricMatrixFromASlowDance) {
    Dance d;
    d.slowness = 2.0;  // half the simulator's pace: 0.9 rad/s median
    const Eigen::Matrix3d a = unit_errors();
    const AccelCalibration cal = calibrate_accel_dance(record(d, a, kOffset, 1));
    EXPECT_EQ(cal.fit.method, "dance");
    // Measured: 9e-5 on the matrix, 0.9 mm/s^2 on the offset (0.025 m/s^2 of noise per sample).
    EXPECT_LT((cal.scale - symmetric_part(a)).cwiseAbs().maxCoeff(), 1e-3) << "\n" << cal.scale;
    EXPECT_LT((cal.offset_mps2 - kOffset).cwiseAbs().maxCoeff(), 0.01) << cal.offset_mps2.transpose();
    EXPECT_LT(cal.fit.quality.at("residual_rms_mps2"), 0.03);  // the noise
    EXPECT_GT(cal.fit.quality.at("quasi_static_samples"), 1000.0);
    EXPECT_LE(cal.fit.quality.at("worst_axis_angle_deg"), 60.0);
    for (const char* figure : {"coverage_percent", "direction_eigen_ratio", "conditioning", "max_cross_axis_percent"}) {
        EXPECT_TRUE(cal.fit.quality.count(figure)) << figure;
    }
}

TEST(AccelDance, TheSimulatorsPaceStillGivesTheScalesFromItsSlowerHalf) {
    // The simulator's own pace (1.8 rad/s median): only the samples under 2 rad/s are used, half
    // of them. Measured: 7e-4 on the matrix, 1.6 mm/s^2 on the offset.
    const Dance d;
    const Eigen::Matrix3d a = unit_errors();
    const AccelCalibration cal = calibrate_accel_dance(record(d, a, kOffset, 2));
    EXPECT_LT((cal.scale - symmetric_part(a)).cwiseAbs().maxCoeff(), 1e-3) << "\n" << cal.scale;
    EXPECT_LT((cal.offset_mps2 - kOffset).cwiseAbs().maxCoeff(), 0.01) << cal.offset_mps2.transpose();
    EXPECT_LT(cal.fit.quality.at("quasi_static_samples"), 0.8 * 90.0 * 50.0);
}

TEST(AccelDance, AHandsLinearAccelerationStaysWithinBound) {
    // 0.3 m/s^2 RMS of hand motion in every direction (a lively hand), uncorrelated with the
    // orientation: a reading's radius moves by a . g_hat (0.17 m/s^2 RMS: noise to the fit, but
    // slow, so it averages down only with the number of hand strokes) and by |a|^2 / 2g on
    // average, 0.0046 m/s^2 (0.05 % of g) in every direction alike. At half the simulator's
    // pace, measured over seeds 3-6: 8e-4 to 1.2e-3 on the matrix, the x/z ratio within 1.3e-3;
    // the offset trades against the lever arm (the mean of w x (w x r) is a constant), 0.14 m/s^2
    // here, 0.004 without the lever arm. At the simulator's pace the same hand costs 0.5-1.7 % of
    // scale (half the samples, half the strokes): docs/notes-dance.md.
    Dance d;
    d.slowness = 2.0;
    d.hand_rms_mps2 = 0.3;
    const Eigen::Matrix3d a = unit_errors();
    const AccelCalibration cal = calibrate_accel_dance(record(d, a, kOffset, 3));
    EXPECT_LT((cal.scale - symmetric_part(a)).cwiseAbs().maxCoeff(), 3e-3) << "\n" << cal.scale;
    EXPECT_LT((cal.offset_mps2 - kOffset).cwiseAbs().maxCoeff(), 0.2) << cal.offset_mps2.transpose();
    const Eigen::Matrix3d sym = symmetric_part(a);
    EXPECT_NEAR(cal.scale(0, 0) / cal.scale(2, 2), sym(0, 0) / sym(2, 2), 2e-3);
    AccelDanceParams no_lever;
    no_lever.fit_lever_arm = false;
    const AccelCalibration fixed = calibrate_accel_dance(record(d, a, kOffset, 3), no_lever);
    EXPECT_LT((fixed.scale - sym).cwiseAbs().maxCoeff(), 3e-3) << "\n" << fixed.scale;
    EXPECT_LT((fixed.offset_mps2 - kOffset).cwiseAbs().maxCoeff(), 0.03) << fixed.offset_mps2.transpose();
}

TEST(AccelDance, TheLeverArmOfAHandTurningTheBoardAboutItsEndIsFitted) {
    // At the simulator's pace, turned about a point 0.106 m from the sensor (the wrist): the
    // sensor reads up to 1 m/s^2 of centripetal and tangential acceleration. Measured: fitted, r
    // comes out 0.107 m, the matrix within 9e-4, the offset within 9 mm/s^2; left out, the matrix
    // is off by 1.3e-2.
    Dance d;
    d.lever_arm_m = Eigen::Vector3d(-0.1, 0.03, 0.02);
    const Eigen::Matrix3d a = unit_errors();
    const std::vector<ImuSample> samples = record(d, a, kOffset, 10);
    const AccelCalibration cal = calibrate_accel_dance(samples);
    EXPECT_NEAR(cal.fit.quality.at("lever_arm_m"), d.lever_arm_m.norm(), 0.01);
    EXPECT_LT((cal.scale - symmetric_part(a)).cwiseAbs().maxCoeff(), 1.5e-3) << "\n" << cal.scale;
    EXPECT_LT((cal.offset_mps2 - kOffset).cwiseAbs().maxCoeff(), 0.02) << cal.offset_mps2.transpose();
    AccelDanceParams no_lever;
    no_lever.fit_lever_arm = false;
    const AccelCalibration fixed = calibrate_accel_dance(samples, no_lever);
    EXPECT_GT((fixed.scale - symmetric_part(a)).cwiseAbs().maxCoeff(), 0.01) << "\n" << fixed.scale;
}

TEST(AccelDance, TheAxisAlignedModelLeavesTheCrossAxisTermsInTheResidual) {
    Dance d;
    d.slowness = 2.0;
    const std::vector<ImuSample> samples = record(d, unit_errors(), kOffset, 4);
    AccelDanceParams diagonal;
    diagonal.shape = EllipsoidShape::axis_aligned;
    const AccelCalibration full = calibrate_accel_dance(samples);
    const AccelCalibration diag = calibrate_accel_dance(samples, diagonal);
    EXPECT_TRUE(diag.scale.isDiagonal());
    EXPECT_EQ(diag.fit.quality.at("max_cross_axis_percent"), 0.0);
    // 1-2 % cross-axis terms are 0.1-0.2 m/s^2 on a reading; the full model fits to the noise.
    EXPECT_GT(diag.fit.quality.at("residual_rms_mps2"), 2.0 * full.fit.quality.at("residual_rms_mps2"));
}

TEST(AccelDance, ADanceOverOneHemisphereIsRefusedNamingTheAxis) {
    // Never upside down: pitch and roll within +-0.7 rad, so -z never comes near up.
    Dance d;
    d.slowness = 2.0;
    d.pitch_rad = 0.7;
    d.roll_rad = 0.7;
    const std::string why = refusal(record(d, unit_errors(), kOffset, 5));
    EXPECT_NE(why.find("-z axis came no closer than"), std::string::npos) << why;
    EXPECT_NE(why.find("each axis up and down"), std::string::npos) << why;
}

TEST(AccelDance, AStillRecordingIsRefused) {
    calib_test::SyntheticImu imu(calib_test::mpu9250_noise(), 50.0, 6);
    imu.hold(calib_test::axis_up(2, 1), 60.0);
    const std::string why = refusal(imu.samples());
    EXPECT_NE(why.find("axis came no closer than"), std::string::npos) << why;
}

TEST(AccelDance, ADanceTooFastIsRefusedAsTooFewQuasiStaticSamples) {
    // Three times the simulator's pace, and no rest: the rate stays above 2 rad/s but for a few
    // moments.
    Dance d;
    d.rest_s = 0.0;
    d.slowness = 0.33;
    d.duration_s = 30.0;
    const std::string why = refusal(record(d, unit_errors(), kOffset, 7));
    EXPECT_NE(why.find("quasi-static samples"), std::string::npos) << why;
}

TEST(AccelDance, ANonFiniteReadingIsRefused) {
    Dance d;
    d.slowness = 2.0;
    std::vector<ImuSample> samples = record(d, unit_errors(), kOffset, 8);
    samples[500].acc_mps2.y() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NE(refusal(samples).find("not finite"), std::string::npos);
}

TEST(AccelDance, IsTheLastAccelerometerMethodAndGoesThroughCalibratePart) {
    const auto methods = calibration_methods(CalibrationPart::accel);
    ASSERT_FALSE(methods.empty());
    EXPECT_EQ(methods.front(), "six-position");  // the default is unchanged
    EXPECT_EQ(methods.back(), "dance");
    Dance d;
    d.slowness = 2.0;
    Calibration c;
    const std::string report = calibrate_part(CalibrationPart::accel, "dance", record(d, unit_errors(), kOffset, 9), "eight.csv", c);
    ASSERT_TRUE(c.accel.has_value());
    EXPECT_EQ(c.accel->fit.source, "eight.csv");
    EXPECT_NE(report.find("accel: dance over "), std::string::npos) << report;
    EXPECT_NE(report.find("worst_axis_angle_deg"), std::string::npos) << report;
}

}  // namespace accel_dance_test
}  // namespace reckon
