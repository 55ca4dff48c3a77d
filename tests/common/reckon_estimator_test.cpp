// Unit tests of the reckon estimator and its parts: the Butterworth low-pass, rest detection, gyro
// bias at rest and in motion, heading convergence, magnetic disturbance rejection, the
// magnetometer delay, the IMU-only variant, snapshots and odd steps.
// GCC 12 reports Eigen temporaries returned through std::function<Vector3d(double)> as
// uninitialised (a known false positive of its SRA pass); the values are initialised.
// A rate lambda must name its return type (-> Eigen::Vector3d) when it returns an arithmetic
// expression: `0.5 * tumble(t)` alone returns an Eigen expression that refers to the temporary
// tumble(t), destroyed before std::function converts it (two tests read garbage that way).
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include "common/fusion/butterworth.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/mag_delay_estimator.hpp"
#include "common/fusion/mag_rejection.hpp"
#include "common/fusion/reckon_estimator.hpp"
#include "common/fusion/rest_detector.hpp"
#include "common/math/quaternion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <deque>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace reckon {
namespace reckon_estimator_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

constexpr double kDeg = std::numbers::pi / 180.0;
const Eigen::Vector3d kFieldEnu_uT(0.0, 19.0, -45.0);  // north and down, |B| ~ 49 uT, dip ~ -67 deg

double inclination_error_rad(const Eigen::Quaterniond& est, const Eigen::Quaterniond& truth) {
    const Eigen::Vector3d a = est.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d b = truth.conjugate() * Eigen::Vector3d::UnitZ();
    return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

// Heading error: the angle about the vertical of est * truth^-1.
double heading_error_rad(const Eigen::Quaterniond& est, const Eigen::Quaterniond& truth) {
    const Eigen::Quaterniond e = est * truth.conjugate();
    return std::abs(2.0 * std::atan2(std::abs(e.z()), std::abs(e.w())));
}

// A simulated IMU following the body rate `rate(t)` from `q0`, with noise, a constant gyro bias,
// an optional magnetometer delay and a hook that may change the field.
struct Simulation {
    double dt_s = 0.01;
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    Eigen::Vector3d gyro_bias_rads = Eigen::Vector3d::Zero();
    double gyro_noise_rads = 0.002, acc_noise_mps2 = 0.03, mag_noise_uT = 0.3;
    double mag_delay_s = 0.0;
    Eigen::Vector3d lever_arm_m = Eigen::Vector3d::Zero();  ///< accelerometer offset from the centre of rotation
    std::function<Eigen::Vector3d(double)> rate = [](double) { return Eigen::Vector3d::Zero(); };
    std::function<Eigen::Vector3d(double)> field_enu = [](double) { return kFieldEnu_uT; };
    std::mt19937 rng{42};
    double t = 0.0;
    std::deque<Eigen::Quaterniond> history;

    Eigen::Vector3d noise(double s) {
        std::normal_distribution<double> n(0.0, s);
        return {n(rng), n(rng), n(rng)};
    }
    // Advances one step and returns the reading at the new time.
    ImuSample step() {
        const Eigen::Vector3d w = rate(t);
        q = integrate_body_rate(q, w, dt_s);
        t += dt_s;
        history.push_front(q);
        const std::size_t lag = static_cast<std::size_t>(std::lround(mag_delay_s / dt_s));
        while (history.size() > lag + 1) history.pop_back();
        const Eigen::Quaterniond q_mag = history.back();  // the attitude lag samples ago
        ImuSample s;
        s.t_s = t;
        s.gyro_rads = w + gyro_bias_rads + noise(gyro_noise_rads);
        // A point at lever_arm_m from the centre of rotation also feels w' x r + w x (w x r).
        const Eigen::Vector3d w_new = rate(t), w_dot = (w_new - w) / dt_s;
        const Eigen::Vector3d lever_acc = w_dot.cross(lever_arm_m) + w_new.cross(w_new.cross(lever_arm_m));
        s.acc_mps2 = q.conjugate() * Eigen::Vector3d(0, 0, 9.81) + lever_acc + noise(acc_noise_mps2);
        s.mag_uT = q_mag.conjugate() * field_enu(t) + noise(mag_noise_uT);
        return s;
    }
    // Runs `seconds` through `est`, calling `check` after every step.
    void run(Estimator& est, double seconds, const std::function<void(const Estimator&)>& check = {}) {
        const int n = static_cast<int>(std::lround(seconds / dt_s));
        for (int i = 0; i < n; ++i) {
            est.update(step(), dt_s);
            if (check) check(est);
        }
    }
};

// A tumbling motion that visits many attitudes.
Eigen::Vector3d tumble(double t) {
    return {0.9 * std::sin(0.7 * t), 0.7 * std::cos(0.45 * t), 0.8 * std::sin(0.31 * t + 1.0)};
}

TEST(Butterworth2, HasUnitGainAndSettlesToAConstant) {
    const auto c = Butterworth2Coefficients::for_time_constant(3.0, 0.01);
    // The cutoff is pre-warped: |H| = 1/sqrt(2) exactly at f_c = sqrt(2) / (2 pi tau).
    const double fc_hz = std::numbers::sqrt2 / (2.0 * std::numbers::pi * 3.0);
    const std::complex<double> z1 = std::polar(1.0, -2.0 * std::numbers::pi * fc_hz * 0.01);  // z^-1
    const std::complex<double> h = c.b0 * (1.0 + z1) * (1.0 + z1) / (1.0 + c.a1() * z1 + c.a2 * z1 * z1);
    EXPECT_NEAR(std::abs(h), std::sqrt(0.5), 1e-9);
    // A constant is an exact fixed point, and a step settles to exactly its value (a DC gain off
    // by rounding, as direct form II has at these poles, would leave an offset of ~1e-11).
    LowPass2<1> lp;
    lp.set_steady(Eigen::Matrix<double, 1, 1>(2.5));
    for (int i = 0; i < 1000; ++i) lp.step(Eigen::Matrix<double, 1, 1>(2.5), c, 0.01, 3.0);
    EXPECT_EQ(lp.out(0), 2.5);
    LowPass2<1> from_zero;
    from_zero.set_steady(Eigen::Matrix<double, 1, 1>(0.0));
    for (int i = 0; i < 200000; ++i) from_zero.step(Eigen::Matrix<double, 1, 1>(2.5), c, 0.01, 3.0);
    EXPECT_NEAR(from_zero.out(0), 2.5, 1e-13);
}

TEST(Butterworth2, StepResponseIsThatOfASecondOrderButterworth) {
    // f_c = sqrt(2) / (2 pi tau): omega_c tau = sqrt(2), the poles are (-1 +- i) / tau, and the
    // step response of 1 / (s^2 / wc^2 + sqrt(2) s / wc + 1) is
    // 1 - e^(-t/tau) (cos(t/tau) + sin(t/tau)): 0.4917 at tau, its peak 1 + e^-pi (4.3 %
    // overshoot) at pi tau, and still 1 + 6.3e-5 at 10 tau (it rings about 1 as it decays).
    const double tau = 1.0, dt = 0.001;
    const auto analytic = [&](double t) { return 1.0 - std::exp(-t / tau) * (std::cos(t / tau) + std::sin(t / tau)); };
    const auto c = Butterworth2Coefficients::for_time_constant(tau, dt);
    LowPass2<1> lp;
    lp.set_steady(Eigen::Matrix<double, 1, 1>(0.0));
    double peak = 0.0, worst = 0.0;
    for (int i = 1; i <= 10000; ++i) {
        const double y = lp.step(Eigen::Matrix<double, 1, 1>(1.0), c, dt, tau)(0);
        peak = std::max(peak, y);
        // The bilinear transform integrates by trapezoids: the step between samples 0 and 1
        // acts at their midpoint.
        worst = std::max(worst, std::abs(y - analytic((i - 0.5) * dt)));
    }
    EXPECT_LT(worst, 1e-6);
    EXPECT_NEAR(peak, 1.0 + std::exp(-std::numbers::pi), 1e-6);
    EXPECT_NEAR(lp.out(0), analytic(10.0 * tau), 1e-7);
}

TEST(Butterworth2, WarmUpAveragesThenContinuesSmoothly) {
    const auto c = Butterworth2Coefficients::for_time_constant(0.5, 0.01);
    LowPass2<1> lp;
    std::mt19937 rng(1);
    std::normal_distribution<double> n(3.0, 0.5);
    double sum = 0.0;
    for (int i = 1; i <= 49; ++i) {
        const double x = n(rng);
        sum += x;
        EXPECT_NEAR(lp.step(Eigen::Matrix<double, 1, 1>(x), c, 0.01, 0.5)(0), sum / i, 1e-12);
    }
    EXPECT_FALSE(lp.warm);
    lp.step(Eigen::Matrix<double, 1, 1>(3.0), c, 0.01, 0.5);
    EXPECT_TRUE(lp.warm);
}

TEST(Butterworth2, ExtremeStepsStayFinite) {
    for (double dt : {1e-6, 0.01, 1.0, 100.0}) {
        const auto c = Butterworth2Coefficients::for_time_constant(0.05, dt);
        LowPass2<1> lp;
        lp.set_steady(Eigen::Matrix<double, 1, 1>(0.0));
        for (int i = 0; i < 100; ++i) lp.step(Eigen::Matrix<double, 1, 1>(1.0), c, dt, 0.05);
        EXPECT_TRUE(std::isfinite(lp.out(0))) << dt;
        EXPECT_NEAR(lp.out(0), 1.0, dt < 1e-3 ? 1.0 : 0.05) << dt;
    }
}

TEST(RestDetector, FindsRestAndRefusesMotionAndSlowTurns) {
    RestDetectorParams p;
    const auto c = Butterworth2Coefficients::for_time_constant(p.filter_tau_s, 0.01);
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0.0, 1.0);
    auto run = [&](const std::function<Eigen::Vector3d(double)>& gyro, double seconds) {
        RestDetector d;
        bool rest = false;
        for (int i = 0; i < static_cast<int>(seconds / 0.01); ++i) {
            const Eigen::Vector3d g = gyro(i * 0.01) + 0.002 * Eigen::Vector3d(n(rng), n(rng), n(rng));
            const Eigen::Vector3d a = Eigen::Vector3d(0.1, -0.2, 9.8) + 0.03 * Eigen::Vector3d(n(rng), n(rng), n(rng));
            rest = d.update(g, a, 0.01, p, c);
        }
        return rest;
    };
    const Eigen::Vector3d bias(0.004, -0.003, 0.006);  // 0.2-0.35 deg/s
    EXPECT_TRUE(run([&](double) { return bias; }, 3.0));
    EXPECT_FALSE(run([&](double) { return bias; }, 1.2));  // not yet: min_time_s = 1.5 s
    EXPECT_FALSE(run([&](double t) { return Eigen::Vector3d(0.5 * std::sin(3.0 * t), 0.0, 0.0); }, 5.0));
    EXPECT_FALSE(run([&](double) { return Eigen::Vector3d(0.0, 0.0, 5.0 * kDeg); }, 5.0));  // a steady slow turn
}

TEST(ReckonEstimator, LearnsAGyroBiasAtRest) {
    Simulation sim;
    sim.q = from_euler_zyx({10 * kDeg, -20 * kDeg, 70 * kDeg});
    sim.gyro_bias_rads = Eigen::Vector3d(0.6, -0.4, 0.9) * kDeg;
    ReckonEstimator est;
    sim.run(est, 20.0);
    EXPECT_TRUE(est.rest_detected());
    EXPECT_LT((est.gyro_bias_rads() - sim.gyro_bias_rads).norm(), 0.02 * kDeg);
    EXPECT_LT(angular_distance_rad(est.orientation(), sim.q), 1.0 * kDeg);
}

TEST(ReckonEstimator, LearnsTheHorizontalGyroBiasInMotion) {
    // No rest at all: only the inclination correction can reveal the bias. Tumbling turns every
    // body axis horizontal now and then, so all three components become observable.
    Simulation sim;
    sim.rate = tumble;
    sim.gyro_bias_rads = Eigen::Vector3d(0.8, -0.6, 0.5) * kDeg;
    ReckonParams p = ReckonParams::imu_only();
    p.rest_bias_estimation = false;
    ReckonEstimator est(p);
    sim.run(est, 300.0);
    EXPECT_LT((est.gyro_bias_rads() - sim.gyro_bias_rads).norm(), 0.25 * sim.gyro_bias_rads.norm());
}

TEST(ReckonEstimator, FastMotionDoesNotCorruptTheBiasLearntAtRest) {
    // BROAD trial 29: the bias learnt at rest (-0.21 deg/s about z) was pulled to -1.5 deg/s within
    // a minute of fast motion, although the gyro's true offset had not changed (the rests before
    // and after agree, and so does the gyro against the optical truth); the heading then lagged
    // by that error times tau_mag. The motion measurement comes from the accelerometer, whose
    // non-gravitational part (here the centripetal and tangential force of a 7 cm lever arm, a
    // board turned in the hand, at several rad/s) does not average out within tau_acc. It must
    // be averaged over much longer. Measured: 0.011 deg/s at worst (the rest estimate's own
    // error); 0.059 deg/s when the motion learning took 3.5 s.
    Simulation sim;
    sim.gyro_bias_rads = Eigen::Vector3d(0.3, -0.2, -0.2) * kDeg;
    sim.lever_arm_m = Eigen::Vector3d(0.06, 0.04, 0.02);
    sim.rate = [](double t) -> Eigen::Vector3d {
        if (t < 30.0) return Eigen::Vector3d::Zero();
        return {4.0 * std::sin(2.1 * t), 3.0 * std::sin(1.3 * t + 0.5), 5.0 * std::sin(1.7 * t + 1.0)};
    };
    ReckonEstimator est;
    sim.run(est, 30.0);
    ASSERT_LT((est.gyro_bias_rads() - sim.gyro_bias_rads).norm(), 0.03 * kDeg);
    double worst = 0.0;
    sim.run(est, 90.0, [&](const Estimator&) {
        worst = std::max(worst, (est.gyro_bias_rads() - sim.gyro_bias_rads).norm());
    });
    EXPECT_LT(worst, 0.03 * kDeg);
}

TEST(ReckonEstimator, HeadingConvergesFromAWrongStart) {
    Simulation sim;
    sim.q = from_euler_zyx({5 * kDeg, 10 * kDeg, 40 * kDeg});
    ReckonEstimator est;
    est.reset(rotation_about_z(50 * kDeg) * sim.q);  // 50 deg off in heading
    sim.run(est, 5.0);
    EXPECT_LT(heading_error_rad(est.orientation(), sim.q), 1.0 * kDeg);
    // And later in motion it stays there.
    sim.rate = tumble;
    double worst = 0.0;
    sim.run(est, 60.0, [&](const Estimator& e) { worst = std::max(worst, heading_error_rad(e.orientation(), sim.q)); });
    EXPECT_LT(worst, 1.5 * kDeg);
}

TEST(ReckonEstimator, RejectsAMagneticDisturbance) {
    // 40 s undisturbed while turning (the reference field is learnt), then for 20 s the field is
    // 30 % stronger and turned 40 deg in the horizontal plane, while the sensor keeps turning.
    const auto disturbed = [](double t) { return t >= 40.0 && t < 60.0; };
    auto field = [&](double t) -> Eigen::Vector3d {
        Eigen::Vector3d b_uT = kFieldEnu_uT;
        if (disturbed(t)) b_uT = 1.3 * (rotation_about_z(40 * kDeg) * b_uT);
        return b_uT;
    };
    auto run = [&](bool rejection, double& worst_during, bool& flagged) {
        Simulation sim;
        sim.rate = [](double t) -> Eigen::Vector3d { return 0.5 * tumble(t); };
        sim.field_enu = field;
        ReckonParams p;
        p.mag_disturbance_rejection = rejection;
        ReckonEstimator est(p);
        worst_during = 0.0;
        flagged = true;
        sim.run(est, 60.0, [&](const Estimator&) {
            if (!disturbed(sim.t)) return;
            worst_during = std::max(worst_during, heading_error_rad(est.orientation(), sim.q));
            if (sim.t > 40.5) flagged = flagged && est.mag_disturbed();
        });
    };
    double worst = 0.0, worst_without = 0.0;
    bool flagged = false, unused = false;
    run(true, worst, flagged);
    run(false, worst_without, unused);
    EXPECT_TRUE(flagged);
    EXPECT_LT(worst, 1.5 * kDeg);
    EXPECT_GT(worst_without, 10.0 * kDeg);  // the same disturbance, not rejected, pulls the heading
}

TEST(ReckonEstimator, AcceptsANewHomogeneousFieldAfterAWhile) {
    // The sensor moves to a place where the field is stronger and dips less, for good: while it
    // turns there, the new field becomes the reference and the heading is corrected again.
    const Eigen::Vector3d new_field(0.0, 30.0, -40.0);
    Simulation sim;
    sim.rate = [](double t) -> Eigen::Vector3d { return 0.6 * tumble(t); };
    sim.field_enu = [&](double t) {
        Eigen::Vector3d b_uT = t < 30.0 ? kFieldEnu_uT : new_field;
        return b_uT;
    };
    ReckonEstimator est;
    sim.run(est, 35.0);
    EXPECT_TRUE(est.mag_disturbed());
    sim.run(est, 40.0);
    EXPECT_FALSE(est.mag_disturbed());
    EXPECT_NEAR(est.state().mag.ref_norm_uT, new_field.norm(), 0.5);
    // The heading is now held by the new field: turn the estimate off and watch it come back.
    ReckonState s = est.state();
    s.q_heading = rotation_about_z(10 * kDeg) * s.q_heading;
    est.set_state(s);
    sim.run(est, 40.0);
    EXPECT_LT(heading_error_rad(est.orientation(), sim.q), 1.0 * kDeg);
}

TEST(ReckonEstimator, EstimatesAndCompensatesTheMagnetometerDelay) {
    // A magnetometer 16 ms late while the sensor tumbles fast: uncompensated, the field lags by
    // rate x delay and pulls the heading. The delay shows in the vertical field component only
    // while the earth-frame rotation axis changes: about a fixed axis (a constant body rate) it
    // merely turns the field by a constant angle, which looks like another homogeneous field.
    auto run = [](bool estimate, double& delay, double& heading_rms) {
        Simulation sim;
        sim.dt_s = 0.004;
        sim.mag_delay_s = 0.016;
        sim.rate = [](double t) { return Eigen::Vector3d(2.5 * std::sin(1.3 * t), 3.0 * std::cos(0.9 * t), 2.0 * std::sin(0.7 * t + 1.0)); };
        ReckonParams p;
        p.mag_delay_estimation = estimate;
        ReckonEstimator est(p);
        double sum = 0.0;
        int n = 0;
        sim.run(est, 90.0, [&](const Estimator& e) {
            if (sim.t < 60.0) return;
            const double h = heading_error_rad(e.orientation(), sim.q);
            sum += h * h;
            ++n;
        });
        delay = est.mag_delay_s();
        heading_rms = std::sqrt(sum / n);
    };
    double delay = 0.0, rms = 0.0, delay_off = 0.0, rms_off = 0.0;
    run(true, delay, rms);
    run(false, delay_off, rms_off);
    // Measured: 13.7 ms, heading RMS 0.34 deg (2.0 deg uncompensated). The estimate falls short of
    // the true 16 ms because the vertical reference still absorbs part of the slowly varying
    // regressor; the compensation is what matters for the heading.
    EXPECT_NEAR(delay, 0.016, 0.003);
    EXPECT_EQ(delay_off, 0.0);
    EXPECT_LT(rms, 0.5 * kDeg);
    EXPECT_GT(rms_off, 2.0 * rms);
}

TEST(MagDelayEstimator, StaysAtItsPriorWithoutRotation) {
    MagDelayParams p;
    p.prior_s = 0.005;
    MagDelayEstimator d;
    const Eigen::Vector3d m = kFieldEnu_uT.normalized();
    for (int i = 0; i < 10000; ++i) d.update(m, Eigen::Vector3d::Zero(), 0.01, p, 0.0005);
    EXPECT_DOUBLE_EQ(d.delay_s(p), 0.005);
    EXPECT_NEAR(d.vertical, m.z(), 1e-12);
}

TEST(ReckonEstimator, ImuOnlyVariantKeepsTheInclinationAndFollowsTheGyro) {
    Simulation sim;
    sim.rate = tumble;
    sim.gyro_bias_rads = Eigen::Vector3d(0.3, 0.2, -0.4) * kDeg;
    ReckonEstimator est(ReckonParams::imu_only());
    EXPECT_FALSE(est.uses_magnetometer());
    sim.run(est, 10.0);  // (the start is not at rest: the bias is learnt in motion only)
    double worst = 0.0;
    sim.run(est, 120.0, [&](const Estimator& e) { worst = std::max(worst, inclination_error_rad(e.orientation(), sim.q)); });
    // 1.13 deg measured: the motion-only bias learning takes about 100 s (VQF's noise model, see
    // FastMotionDoesNotCorruptTheBiasLearntAtRest), and until then the unlearnt part of a
    // 0.54 deg/s bias tilts the estimate by about bias x tau_acc (1.6 deg at most). It was
    // below 1 deg when the motion learning took 3.5 s and followed every acceleration.
    EXPECT_LT(worst, 1.5 * kDeg);
    EXPECT_TRUE(est.flags().mag_ignored);
}

TEST(ReckonEstimator, SnapshotReplaysExactly) {
    Simulation sim;
    sim.rate = tumble;
    ReckonEstimator est;
    sim.run(est, 20.0);
    const ReckonState snapshot = est.state();
    std::vector<ImuSample> next;
    for (int i = 0; i < 500; ++i) next.push_back(sim.step());
    for (const auto& s : next) est.update(s, 0.01);
    const Eigen::Quaterniond first = est.orientation();
    est.set_state(snapshot);
    for (const auto& s : next) est.update(s, 0.01);
    EXPECT_EQ(est.orientation().coeffs(), first.coeffs());
}

TEST(ReckonEstimator, DoesNotDependOnTheSamplingRate) {
    // The same motion at 100 Hz and 400 Hz: coefficients are derived per step, so the two agree.
    auto final_error = [](double dt, Eigen::Vector3d& bias) {
        Simulation sim;
        sim.dt_s = dt;
        sim.gyro_bias_rads = Eigen::Vector3d(0.5, -0.5, 0.3) * kDeg;
        sim.rate = [](double t) -> Eigen::Vector3d { return t < 20.0 ? Eigen::Vector3d::Zero() : tumble(t); };
        ReckonEstimator est;
        sim.run(est, 80.0);
        bias = est.gyro_bias_rads();
        return angular_distance_rad(est.orientation(), sim.q);
    };
    Eigen::Vector3d b100, b400;
    EXPECT_LT(final_error(0.01, b100), 1.0 * kDeg);
    EXPECT_LT(final_error(0.0025, b400), 1.0 * kDeg);
    EXPECT_LT((b100 - b400).norm(), 0.05 * kDeg);
}

TEST(ReckonEstimator, OddStepsAndMissingReadings) {
    Simulation sim;
    sim.q = from_euler_zyx({0.2, -0.1, 1.0});
    ReckonEstimator est;
    sim.run(est, 5.0);
    const Eigen::Quaterniond before = est.orientation();
    // A zero, negative or non-finite step does not propagate the gyro, even when it turns fast.
    ImuSample s = sim.step();
    s.gyro_rads = Eigen::Vector3d(3.0, 0.0, 0.0);
    for (double dt : {0.0, -0.01, std::numeric_limits<double>::quiet_NaN()}) {
        est.update(s, dt);
        EXPECT_LT(angular_distance_rad(est.orientation(), before), 0.2 * kDeg) << dt;
        EXPECT_FALSE(est.flags().input_rejected);
    }
    // Without magnetometer readings the heading is held by the gyro.
    for (int i = 0; i < 200; ++i) {
        ImuSample r = sim.step();
        r.mag_uT.reset();
        est.update(r, 0.01);
        EXPECT_TRUE(est.flags().mag_ignored);
    }
    EXPECT_LT(angular_distance_rad(est.orientation(), sim.q), 1.0 * kDeg);
    // An implausible reading (a magnet on the sensor) is ignored like an absent one.
    ImuSample r = sim.step();
    r.mag_uT = Eigen::Vector3d(800.0, 0.0, 0.0);
    est.update(r, 0.01);
    EXPECT_TRUE(est.flags().mag_ignored);
    EXPECT_LT(angular_distance_rad(est.orientation(), sim.q), 1.0 * kDeg);
}

TEST(ReckonEstimator, StartsFromTheFirstSampleWithTriad) {
    // Any heading, including near 180 deg where a naive formula flips.
    for (double yaw : {0.0, 90.0, 179.0, -135.0}) {
        Simulation sim;
        sim.q = from_euler_zyx({15 * kDeg, -25 * kDeg, yaw * kDeg});
        sim.mag_noise_uT = 0.0;
        sim.acc_noise_mps2 = 0.0;
        ReckonEstimator est;
        EXPECT_TRUE(est.flags().initialising);
        est.update(sim.step(), 0.0);
        EXPECT_FALSE(est.flags().initialising);
        EXPECT_LT(angular_distance_rad(est.orientation(), sim.q), 0.2 * kDeg) << yaw;
    }
}

TEST(ReckonEstimator, RegistryBuildsBothVariantsWithTheirParameters) {
    auto marg = build_estimator("reckon", true);
    auto imu = build_estimator("reckon", false);
    EXPECT_EQ(marg->name(), "reckon");
    EXPECT_TRUE(marg->uses_magnetometer());
    EXPECT_FALSE(imu->uses_magnetometer());
    auto tuned = build_estimator("reckon", true, {{"tau_acc", 2.0}, {"mag_rejection", 0.0}});
    const auto* r = dynamic_cast<const ReckonEstimator*>(tuned.get());
    ASSERT_NE(r, nullptr);
    EXPECT_DOUBLE_EQ(r->params().tau_acc_s, 2.0);
    EXPECT_FALSE(r->params().mag_disturbance_rejection);
}


// The magnetometer has its own sampling: the AK8963 gives at most 100 Hz while the IMU runs at
// 20-1000 Hz, so a reading comes on every n-th sample. Runs `sim` through `est` with a reading on
// every `every`-th sample only (the others have none, as the node's driver delivers them), calling
// `check(sample, disturbed_before)` after every update; the readings come at the same times
// whatever the IMU rate (every 10 ms when every * sim.dt_s = 0.01 s).
struct SparseMagnetometer {
    Simulation sim;
    int every = 1;
    long steps = 0;

    SparseMagnetometer(double imu_hz, int every_nth) : every(every_nth) { sim.dt_s = 1.0 / imu_hz; }

    void run(ReckonEstimator& est, double seconds,
             const std::function<void(const ImuSample&, bool disturbed_before)>& check = {}) {
        const long n = std::lround(seconds / sim.dt_s);
        for (long i = 0; i < n; ++i) {
            ImuSample s = sim.step();
            if (++steps % every != 0) s.mag_uT.reset();
            const bool disturbed_before = est.mag_disturbed();
            est.update(s, sim.dt_s);
            if (check) check(s, disturbed_before);
        }
    }
};

// The three configurations of one scene: 100 Hz with a reading on every sample, 200 Hz with one on
// every 2nd, 1000 Hz with one on every 10th (the AK8963's 100 Hz under the fastest IMU rate).
struct MagRate {
    double imu_hz;
    int every;
};
constexpr MagRate kMagRates[] = {{100.0, 1}, {200.0, 2}, {1000.0, 10}};
// Two readings at 100 Hz, plus rounding of the summed steps.
constexpr double kMagTimeTolerance_s = 0.021;

TEST(ReckonMagnetometerRate, FirstFieldDetectionAndRejectionLastTheSameSecondsAtEveryImuRate) {
    // At rest (no rotation: the first field needs none, a later one cannot be accepted): the
    // first field is accepted after new_first_time (5 s); at 10 s the field becomes 30 % stronger
    // and turns 40 deg; it is rejected within a few low-pass time constants (0.05 s) and fully
    // for max_rejection_time (60 s), then used with the reduced gain. These are seconds, not
    // readings and not IMU samples: before the magnetometer had its own time base, 200 Hz took
    // 10 s to accept the first field and 1000 Hz 50 s (past the disturbance, which it then took
    // for the first field).
    struct Times {
        double accepted_s = -1.0, rejected_s = -1.0, released_s = -1.0;
    };
    std::vector<Times> times;
    for (const MagRate& rate : kMagRates) {
        SparseMagnetometer run(rate.imu_hz, rate.every);
        run.sim.q = from_euler_zyx({10 * kDeg, -15 * kDeg, 30 * kDeg});
        run.sim.field_enu = [](double t) -> Eigen::Vector3d {
            return t < 10.0 ? kFieldEnu_uT : Eigen::Vector3d(1.3 * (rotation_about_z(40 * kDeg) * kFieldEnu_uT));
        };
        ReckonEstimator est;
        Times tm;
        int wrong_flags = 0;
        run.run(est, 75.0, [&](const ImuSample& s, bool disturbed_before) {
            const double t = run.sim.t;
            if (!s.mag_uT) {
                // No reading: nothing was rejected, the field is unused, and the verdict of the
                // last reading stands.
                if (mag_rejected(est, s) || !est.flags().mag_ignored || est.mag_disturbed() != disturbed_before) ++wrong_flags;
                return;
            }
            if (tm.accepted_s < 0.0 && est.state().mag.ref_valid) tm.accepted_s = t;
            if (tm.rejected_s < 0.0 && t >= 10.0 && mag_rejected(est, s)) tm.rejected_s = t;
            if (tm.rejected_s >= 0.0 && tm.released_s < 0.0 && !est.flags().mag_ignored) tm.released_s = t;
            // A reading is rejected exactly while it is judged disturbed and the budget lasts.
            if (mag_rejected(est, s) != (est.mag_disturbed() && tm.released_s < 0.0)) ++wrong_flags;
        });
        EXPECT_EQ(wrong_flags, 0) << rate.imu_hz << " Hz";
        EXPECT_NEAR(tm.accepted_s, 5.0, 0.05) << rate.imu_hz << " Hz";
        EXPECT_NEAR(tm.rejected_s, 10.0, 0.1) << rate.imu_hz << " Hz";
        EXPECT_NEAR(tm.released_s - tm.rejected_s, 60.0, 0.05) << rate.imu_hz << " Hz";
        const std::string hz = std::to_string(static_cast<int>(rate.imu_hz));
        RecordProperty("accepted_s_" + hz, std::to_string(tm.accepted_s));
        RecordProperty("rejected_s_" + hz, std::to_string(tm.rejected_s));
        RecordProperty("released_s_" + hz, std::to_string(tm.released_s));
        times.push_back(tm);
    }
    for (std::size_t i = 1; i < times.size(); ++i) {
        EXPECT_NEAR(times[i].accepted_s, times[0].accepted_s, kMagTimeTolerance_s) << kMagRates[i].imu_hz << " Hz";
        EXPECT_NEAR(times[i].rejected_s, times[0].rejected_s, kMagTimeTolerance_s) << kMagRates[i].imu_hz << " Hz";
        EXPECT_NEAR(times[i].released_s, times[0].released_s, kMagTimeTolerance_s) << kMagRates[i].imu_hz << " Hz";
    }
}

TEST(ReckonMagnetometerRate, ANewHomogeneousFieldIsAcceptedAfterTheSameSecondsAtEveryImuRate) {
    // The scene of AcceptsANewHomogeneousFieldAfterAWhile: turning, the field changes for good at
    // 30 s and becomes the reference after new_time (20 s) of turning faster than 20 deg/s.
    const Eigen::Vector3d new_field(0.0, 30.0, -40.0);
    std::vector<double> accepted;
    for (const MagRate& rate : kMagRates) {
        SparseMagnetometer run(rate.imu_hz, rate.every);
        run.sim.rate = [](double t) -> Eigen::Vector3d { return 0.6 * tumble(t); };
        run.sim.field_enu = [&](double t) -> Eigen::Vector3d { return t < 30.0 ? kFieldEnu_uT : new_field; };
        ReckonEstimator est;
        double disturbed_s = -1.0, accepted_s = -1.0;
        int wrong_flags = 0;
        run.run(est, 80.0, [&](const ImuSample& s, bool disturbed_before) {
            if (!s.mag_uT) {
                if (mag_rejected(est, s) || !est.flags().mag_ignored || est.mag_disturbed() != disturbed_before) ++wrong_flags;
                return;
            }
            if (run.sim.t < 30.0) return;
            if (disturbed_s < 0.0 && est.mag_disturbed()) disturbed_s = run.sim.t;
            if (disturbed_s >= 0.0 && accepted_s < 0.0 && !est.mag_disturbed()) accepted_s = run.sim.t;
        });
        EXPECT_EQ(wrong_flags, 0) << rate.imu_hz << " Hz";
        EXPECT_NEAR(disturbed_s, 30.0, 0.1) << rate.imu_hz << " Hz";
        EXPECT_GT(accepted_s, 50.0) << rate.imu_hz << " Hz";  // 20 s of fast enough turning, at least
        EXPECT_LT(accepted_s, 75.0) << rate.imu_hz << " Hz";
        EXPECT_NEAR(est.state().mag.ref_norm_uT, new_field.norm(), 0.5) << rate.imu_hz << " Hz";
        RecordProperty("accepted_s_" + std::to_string(static_cast<int>(rate.imu_hz)), std::to_string(accepted_s));
        accepted.push_back(accepted_s);
    }
    // Only turning faster than 20 deg/s counts, and the turn rate crosses that gate dozens of times
    // in those 20 s; at each crossing one reading more or less may count, since the gyro sample
    // that goes with a reading is the rate 1 ms (1000 Hz) or 10 ms (100 Hz) earlier. Measured:
    // 50.62 s, 50.63 s, 50.59 s (before the fix: 73.45 s at 200 Hz, never within 80 s at 1000 Hz).
    for (std::size_t i = 1; i < accepted.size(); ++i) {
        EXPECT_NEAR(accepted[i], accepted[0], 0.05) << kMagRates[i].imu_hz << " Hz";
    }
}

TEST(ReckonMagnetometerRate, HeadingConvergesWithTauMagAtEveryImuRate) {
    // At rest and noise-free, the heading turned 10 deg off comes back as exp(-t / tau_mag): it is
    // within 10 deg / e after tau_mag (9 s) at every IMU rate, not after tau_mag times the
    // number of samples per reading.
    const double tau_mag_s = ReckonParams{}.tau_mag_s;
    std::vector<double> crossed;
    for (const MagRate& rate : kMagRates) {
        SparseMagnetometer run(rate.imu_hz, rate.every);
        run.sim.q = from_euler_zyx({5 * kDeg, 10 * kDeg, 40 * kDeg});
        run.sim.gyro_noise_rads = run.sim.acc_noise_mps2 = run.sim.mag_noise_uT = 0.0;
        ReckonEstimator est;
        run.run(est, 30.0);  // the start-up mean is over, the reference field learnt
        ASSERT_LT(heading_error_rad(est.orientation(), run.sim.q), 0.01 * kDeg) << rate.imu_hz << " Hz";
        ReckonState st = est.state();
        st.q_heading = rotation_about_z(10 * kDeg) * st.q_heading;
        est.set_state(st);
        const double t0 = run.sim.t;
        double crossed_s = -1.0;
        run.run(est, 2.0 * tau_mag_s, [&](const ImuSample&, bool) {
            if (crossed_s < 0.0 && heading_error_rad(est.orientation(), run.sim.q) < 10.0 * kDeg / std::exp(1.0)) {
                crossed_s = run.sim.t - t0;
            }
        });
        EXPECT_NEAR(crossed_s, tau_mag_s, 0.05) << rate.imu_hz << " Hz";
        RecordProperty("crossed_s_" + std::to_string(static_cast<int>(rate.imu_hz)), std::to_string(crossed_s));
        crossed.push_back(crossed_s);
    }
    for (std::size_t i = 1; i < crossed.size(); ++i) {
        EXPECT_NEAR(crossed[i], crossed[0], kMagTimeTolerance_s) << kMagRates[i].imu_hz << " Hz";
    }
}

TEST(ReckonMagnetometerRate, ALongGapWithoutReadingsCountsAsABoundedStep) {
    // 10 s without a reading (a magnet that overflowed the AK8963, a cable): the next reading does
    // not count as 10 s. The first field (2 s of readings before the gap) is not accepted by the
    // first reading after it, the low-pass restarts at that reading instead of ringing from a
    // filter derived for a 10 s step, the homogeneous field is never judged disturbed, and the
    // heading, turned 10 deg off during the gap, is not pulled all the way back by one reading.
    SparseMagnetometer run(100.0, 1);
    run.sim.q = from_euler_zyx({5 * kDeg, 10 * kDeg, 40 * kDeg});
    ReckonEstimator est;
    run.run(est, 2.0);
    ASSERT_FALSE(est.state().mag.ref_valid);
    for (int i = 0; i < 1000; ++i) {
        ImuSample s = run.sim.step();
        s.mag_uT.reset();
        est.update(s, run.sim.dt_s);
    }
    ReckonState st = est.state();
    st.q_heading = rotation_about_z(10 * kDeg) * st.q_heading;
    est.set_state(st);
    ImuSample s = run.sim.step();
    est.update(s, run.sim.dt_s);
    EXPECT_FALSE(est.state().mag.ref_valid);
    EXPECT_NEAR(est.state().mag.current.out.x(), s.mag_uT->norm(), 1e-6);  // the reading itself (no delay at rest)
    EXPECT_GT(heading_error_rad(est.orientation(), run.sim.q), 9.0 * kDeg);
    double first_field_s = -1.0;
    int disturbed = 0;
    const double t_gap_end = run.sim.t;
    run.run(est, 30.0, [&](const ImuSample&, bool) {
        if (first_field_s < 0.0 && est.state().mag.ref_valid) first_field_s = run.sim.t - t_gap_end;
        if (est.mag_disturbed()) ++disturbed;
    });
    EXPECT_EQ(disturbed, 0);
    EXPECT_GT(first_field_s, 2.0);  // 5 s of readings in all, at most a bounded step from the gap
    EXPECT_LT(first_field_s, 3.1);
    EXPECT_LT(heading_error_rad(est.orientation(), run.sim.q), 1.0 * kDeg);
}

}  // namespace reckon_estimator_test
}  // namespace reckon
