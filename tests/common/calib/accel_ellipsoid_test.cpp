#include "common/calib/accel_ellipsoid.hpp"

#include "common/calib/calibration_error.hpp"
#include "synthetic_imu.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace reckon {
namespace accel_ellipsoid_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

using calib_test::SyntheticImu;

// The body directions of a cube's 6 faces, 12 edges and 8 corners.
std::vector<Eigen::Vector3d> cube_directions() {
    std::vector<Eigen::Vector3d> d;
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z)
                if (x != 0 || y != 0 || z != 0) d.push_back(Eigen::Vector3d(x, y, z).normalized());
    return d;
}

// Holds the sensor still 4 s with each direction up (turned about the vertical a little more
// each time, as a hand would), with 2 s turns between, at 100 Hz, exact but for the noise; the
// accelerometer then reads A a + o.
std::vector<ImuSample> record(const std::vector<Eigen::Vector3d>& up_body, const Eigen::Matrix3d& a,
                              const Eigen::Vector3d& o, unsigned seed) {
    calib_test::SensorErrors e = calib_test::mpu9250_noise();
    SyntheticImu imu(e, 100.0, seed);
    for (std::size_t i = 0; i < up_body.size(); ++i) {
        const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7 * static_cast<double>(i), Eigen::Vector3d::UnitZ())) *
                                     Eigen::Quaterniond::FromTwoVectors(up_body[i], Eigen::Vector3d::UnitZ());
        if (i == 0) imu.hold(q, 4.0);
        else {
            imu.turn_to(q, 2.0);
            imu.hold(q, 4.0);
        }
    }
    std::vector<ImuSample> s = imu.samples();
    for (ImuSample& x : s) x.acc_mps2 = a * x.acc_mps2 + o;
    return s;
}

const Eigen::Vector3d kOffset{0.31, -0.22, 0.47};

Eigen::Matrix3d symmetric_errors() {
    Eigen::Matrix3d a;
    a << 1.021, 0.012, -0.008,  //
        0.012, 0.976, 0.015,    //
        -0.008, 0.015, 1.011;
    return a;
}

Eigen::Matrix3d sqrt_spd(const Eigen::Matrix3d& m) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
    return es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
}

std::string refusal(const std::vector<ImuSample>& samples) {
    try {
        calibrate_accel_ellipsoid(samples);
    } catch (const CalibrationRefused& e) {
        return e.what();
    }
    return "(accepted)";
}

TEST(AccelEllipsoid, RecoversOffsetAndFullSymmetricMatrix) {
    const Eigen::Matrix3d a = symmetric_errors();
    const AccelCalibration cal = calibrate_accel_ellipsoid(record(cube_directions(), a, kOffset, 1));
    // 400 still samples per pose of 0.025 m/s^2 noise: the pose means are good to about 0.0013.
    EXPECT_LT((cal.offset_mps2 - kOffset).cwiseAbs().maxCoeff(), 0.004) << cal.offset_mps2.transpose();
    EXPECT_LT((cal.scale - a).cwiseAbs().maxCoeff(), 4e-4) << "\n" << cal.scale;
    EXPECT_TRUE(cal.scale.isApprox(cal.scale.transpose(), 1e-12));
    EXPECT_EQ(cal.fit.method, "ellipsoid");
    EXPECT_DOUBLE_EQ(cal.fit.quality.at("poses"), 26.0);
    EXPECT_DOUBLE_EQ(cal.fit.quality.at("orientations"), 26.0);
    EXPECT_LT(cal.fit.quality.at("pose_residual_rms_mps2"), 0.003);
    EXPECT_LT(cal.fit.quality.at("max_pose_residual_mps2"), 0.006);
    EXPECT_NEAR(cal.fit.quality.at("residual_rms_mps2"), 0.025, 0.005);  // the noise along gravity
    EXPECT_NEAR(cal.fit.quality.at("max_cross_axis_percent"), 1.5, 0.05);
    EXPECT_GT(cal.fit.quality.at("conditioning"), 1e-3);
    EXPECT_GT(cal.fit.samples, 26u * 300u);
    // Calibrated, a pose it has not seen reads g (the mean of 4 s, to 0.002).
    const std::vector<ImuSample> other = record({Eigen::Vector3d(1, -2, 2).normalized()}, a, kOffset, 2);
    Calibration c;
    c.accel = cal;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const ImuSample& s : other) mean += apply(c, s).acc_mps2 / static_cast<double>(other.size());
    EXPECT_NEAR(mean.norm(), kStandardGravity_mps2, 0.004);
}

TEST(AccelEllipsoid, RotationPartIsNotObservableTheSymmetricPartIs) {
    // A = S R: the still poses see only A A^T = S^2, so the fit returns S and the calibrated
    // frame is turned by R (here 1 deg about (1, 2, 3)), the readings' norms are right.
    const Eigen::Matrix3d r = Eigen::AngleAxisd(std::numbers::pi / 180.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const Eigen::Matrix3d a = symmetric_errors() * r;
    const AccelCalibration cal = calibrate_accel_ellipsoid(record(cube_directions(), a, kOffset, 3));
    EXPECT_LT((cal.scale - sqrt_spd(a * a.transpose())).cwiseAbs().maxCoeff(), 4e-4) << "\n" << cal.scale;
    EXPECT_LT((cal.scale.inverse() * a - r).cwiseAbs().maxCoeff(), 5e-4);
    EXPECT_LT((cal.offset_mps2 - kOffset).cwiseAbs().maxCoeff(), 0.004);
}

TEST(AccelEllipsoid, RefusesTooFewOrientations) {
    const std::vector<Eigen::Vector3d> six = {Eigen::Vector3d::UnitZ(),  Eigen::Vector3d::UnitX(),  Eigen::Vector3d::UnitY(),
                                              -Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()};
    const std::string why = refusal(record(six, symmetric_errors(), kOffset, 4));
    EXPECT_NE(why.find("only 6 distinct still orientations found (6 still periods), need 12: "), std::string::npos) << why;
    EXPECT_NE(why.find("edges and corners of a cube"), std::string::npos) << why;
    // The same six held twice are still six orientations.
    std::vector<Eigen::Vector3d> twice = six;
    twice.insert(twice.end(), six.begin(), six.end());
    const std::string again = refusal(record(twice, symmetric_errors(), kOffset, 5));
    EXPECT_NE(again.find("only 6 distinct still orientations found (12 still periods)"), std::string::npos) << again;
}

TEST(AccelEllipsoid, RefusesOrientationsAllOnOneSide) {
    // Fourteen poses, all within 50 deg of z up: the z offset and the z scale cannot be told apart.
    std::vector<Eigen::Vector3d> up;
    up.push_back(Eigen::Vector3d::UnitZ());
    for (int i = 0; i < 8; ++i) {
        const double az = i * std::numbers::pi / 4.0;
        up.push_back(Eigen::Vector3d(std::sin(0.87) * std::cos(az), std::sin(0.87) * std::sin(az), std::cos(0.87)));
    }
    for (int i = 0; i < 5; ++i) {
        const double az = 0.3 + i * 2.0 * std::numbers::pi / 5.0;
        up.push_back(Eigen::Vector3d(std::sin(0.45) * std::cos(az), std::sin(0.45) * std::sin(az), std::cos(0.45)));
    }
    const std::string why = refusal(record(up, symmetric_errors(), kOffset, 6));
    EXPECT_NE(why.find("all on one side"), std::string::npos) << why;
}

TEST(AccelEllipsoid, RefusesMotionAndAKnockedPose) {
    // Shaken all the time: no still period.
    std::vector<ImuSample> moving = record(cube_directions(), symmetric_errors(), kOffset, 7);
    for (ImuSample& s : moving) {
        s.gyro_rads += Eigen::Vector3d(0.3, -0.2, 0.25) * std::sin(40.0 * s.t_s);
        s.acc_mps2 += Eigen::Vector3d(1.0, 0.5, -0.7) * std::sin(33.0 * s.t_s);
    }
    const std::string why = refusal(moving);
    EXPECT_NE(why.find("no still period of 2.0 s or more found: hold the sensor still"), std::string::npos) << why;

    // One pose (the tenth, 54-58 s) still but reading 0.3 m/s^2 too much along gravity (the
    // board was pushed down on it); the fit cannot absorb that with the other 25 poses.
    std::vector<ImuSample> knocked = record(cube_directions(), symmetric_errors(), kOffset, 8);
    for (ImuSample& s : knocked) {
        if (s.t_s > 54.0 && s.t_s < 58.0) s.acc_mps2 += 0.3 * s.acc_mps2.normalized();
    }
    const std::string off = refusal(knocked);
    EXPECT_NE(off.find("off the others' ellipsoid"), std::string::npos) << off;
    EXPECT_NE(off.find("it moved or was knocked"), std::string::npos) << off;
}

}  // namespace accel_ellipsoid_test
}  // namespace reckon
