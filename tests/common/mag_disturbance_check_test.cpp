// Not trusting a disturbed magnetic field: the check (learns norm and angle to gravity, flags a
// step of a few uT, never the sensor's noise, holds), the gate between navigator and estimator
// (a disturbed reading never reaches it; tilt's heading is carried on the gyro), and the board
// pipeline on a simulated floor with steel next to a stop.
#include "common/nav/mag_aid_gate.hpp"
#include "common/nav/mag_disturbance_check.hpp"

#include "common/fusion/registry.hpp"
#include "common/math/quaternion.hpp"
#include "common/nav/navigator.hpp"
#include "common/nav/pipelines.hpp"
#include "common/sim/experiments.hpp"
#include "common/sim/magnetic_environment.hpp"
#include "common/sim/simulated_imu.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace reckon {
namespace mag_disturbance_check_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

constexpr double kDeg = std::numbers::pi / 180.0;
const Eigen::Vector3d kEarthEnu_uT = sim::ImuErrorModel{}.mag_field_enu_uT;  // 40.8 uT, dip 43.7 deg
constexpr double kDt = 0.05;  // 20 Hz

// One reading of `field_enu` at attitude q with per-axis noise, and up in the body frame.
struct Reading {
    Eigen::Vector3d mag_uT, up_b;
};
Reading reading(const Eigen::Quaterniond& q, const Eigen::Vector3d& field_enu, std::mt19937_64& g, double noise_uT) {
    std::normal_distribution<double> n(0.0, noise_uT);
    const double x = n(g), y = n(g), z = n(g);
    return {q.conjugate() * field_enu + Eigen::Vector3d(x, y, z), q.conjugate() * Eigen::Vector3d::UnitZ()};
}
Eigen::Quaterniond heading(double yaw_rad) { return from_euler_zyx({0.0, 0.0, yaw_rad}); }

// Learns at rest for 2 s at heading 0.
MagDisturbanceCheck learnt_check(std::mt19937_64& g) {
    MagDisturbanceCheck c;
    for (int k = 0; k < 40; ++k) {
        const Reading r = reading(heading(0.0), kEarthEnu_uT, g, 0.3);
        EXPECT_TRUE(c.update(r.mag_uT, r.up_b, true, k == 0 ? 0.0 : kDt));
    }
    return c;
}

TEST(MagDisturbanceCheck, LearnsTheNormAndTheAngleToGravity) {
    std::mt19937_64 g(1);
    MagDisturbanceCheck c;
    EXPECT_FALSE(c.learnt());
    const MagDisturbanceCheck learnt = learnt_check(g);
    ASSERT_TRUE(learnt.learnt());
    EXPECT_NEAR(learnt.reference_norm_uT(), kEarthEnu_uT.norm(), 0.15);
    const double angle = std::acos(kEarthEnu_uT.normalized().z());  // 90 deg + dip
    EXPECT_NEAR(learnt.reference_angle_to_up_rad(), angle, 0.2 * kDeg);
    // The tolerances follow from the sensor, not from any run: 3 sigma of 0.3 uT noise and a 1.5 %
    // calibration residual (2.0 uT on 40.8 uT), and of the angle (2.9 deg).
    EXPECT_NEAR(learnt.norm_tolerance_uT(), 3.0 * std::hypot(0.3, 0.015 * kEarthEnu_uT.norm()), 0.01);
    EXPECT_NEAR(learnt.angle_tolerance_rad() / kDeg, 2.9, 0.05);
}

TEST(MagDisturbanceCheck, FlagsAStepOfAFewMicroteslaAlongTheFieldOrAcrossIt) {
    std::mt19937_64 g(2);
    const Eigen::Vector3d along = 3.0 * kEarthEnu_uT.normalized();
    // Across the field in the vertical plane through it: the norm barely moves, the dip by 4 deg.
    const Eigen::Vector3d north_h = Eigen::Vector3d(0, 1, 0);
    const Eigen::Vector3d across = 3.0 * (north_h - north_h.dot(kEarthEnu_uT.normalized()) * kEarthEnu_uT.normalized()).normalized();
    for (const Eigen::Vector3d& step : {along, Eigen::Vector3d(-along), across}) {
        MagDisturbanceCheck c = learnt_check(g);
        for (int k = 0; k < 20; ++k) {
            const Reading r = reading(heading(1.0), kEarthEnu_uT + step, g, 0.3);
            EXPECT_FALSE(c.update(r.mag_uT, r.up_b, true, kDt)) << step.transpose() << " reading " << k;
        }
    }
    // In motion (no gravity direction) only the norm can be judged: the step along is still seen.
    MagDisturbanceCheck c = learnt_check(g);
    const Reading r = reading(heading(1.0), kEarthEnu_uT + along, g, 0.0);
    EXPECT_FALSE(c.update(r.mag_uT, std::nullopt, false, kDt));
}

TEST(MagDisturbanceCheck, NeverFlagsTheSensorNoiseAtAnyAttitude) {
    std::mt19937_64 g(3);
    MagDisturbanceCheck c = learnt_check(g);
    std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
    int flagged = 0;
    for (int k = 0; k < 20 * 600; ++k) {  // ten minutes at 20 Hz
        // Any heading, and tilts of up to 20 deg: norm and angle to gravity do not depend on them.
        const Eigen::Quaterniond q = from_euler_zyx({0.35 * std::sin(0.01 * k), 0.35 * std::cos(0.013 * k), angle(g)});
        const Reading r = reading(q, kEarthEnu_uT, g, 0.3);
        flagged += !c.update(r.mag_uT, r.up_b, k % 3 == 0, kDt);
    }
    EXPECT_EQ(flagged, 0);
    EXPECT_NEAR(c.reference_norm_uT(), kEarthEnu_uT.norm(), 0.15);
}

TEST(MagDisturbanceCheck, HoldsAFlagUntilTheFieldHasBeenBackForTheHoldTime) {
    std::mt19937_64 g(4);
    MagDisturbanceCheck c = learnt_check(g);
    const Eigen::Vector3d step = 5.0 * kEarthEnu_uT.normalized();
    auto feed = [&](const Eigen::Vector3d& extra) {
        const Reading r = reading(heading(0.0), kEarthEnu_uT + extra, g, 0.0);
        return c.update(r.mag_uT, r.up_b, true, kDt);
    };
    EXPECT_FALSE(feed(step));
    // Back: still held for 0.5 s (10 readings), then trusted.
    const int hold = static_cast<int>(std::round(c.params().hold_s / kDt));
    for (int k = 1; k < hold; ++k) EXPECT_FALSE(feed(Eigen::Vector3d::Zero())) << k;
    EXPECT_TRUE(feed(Eigen::Vector3d::Zero()));
    // A marginal field that leaves the tolerance for one reading in five never flickers back.
    EXPECT_FALSE(feed(step));
    for (int k = 0; k < 100; ++k) EXPECT_FALSE(feed(k % 5 == 4 ? step : Eigen::Vector3d::Zero())) << k;
    // Disturbed readings never taught the reference.
    EXPECT_NEAR(c.reference_norm_uT(), kEarthEnu_uT.norm(), 0.15);
}

TEST(MagDisturbanceCheck, ANonFiniteReadingIsNotTrustedAndChangesNothing) {
    std::mt19937_64 g(5);
    MagDisturbanceCheck c = learnt_check(g);
    const double norm = c.reference_norm_uT();
    EXPECT_FALSE(c.update(Eigen::Vector3d(NAN, 1, 1), Eigen::Vector3d::UnitZ(), true, kDt));
    EXPECT_EQ(c.reference_norm_uT(), norm);
    const Reading r = reading(heading(0.0), kEarthEnu_uT, g, 0.0);
    EXPECT_TRUE(c.update(r.mag_uT, r.up_b, true, kDt));
}

// The gate with tilt (a single-sample estimator): rest, a 90 deg turn on the gyro, then rest in a
// disturbed field. With the gate the heading is the gyro's 90 deg; without, the disturbed field's.
double yaw_after_turn_into_steel(bool reject) {
    auto tilt = make_estimator("tilt");
    MagAidGate gate({}, reject, tilt.get());
    std::mt19937_64 g(6);
    ImuSample s;
    for (int k = 0; k < 40; ++k) {  // 2 s at rest, heading 0, clean field
        const Reading r = reading(heading(0.0), kEarthEnu_uT, g, 0.3);
        s.acc_mps2 = 9.81 * r.up_b;
        s.mag_uT = r.mag_uT;
        s.gyro_rads.setZero();
        gate.aid(*tilt, s, kDt);
    }
    EXPECT_EQ(gate.rejected_count(), 0u);
    ImuSample turn;
    turn.gyro_rads = {0, 0, 0.5 * std::numbers::pi / 2.0};  // 90 deg in 2 s
    for (int k = 0; k < 40; ++k) gate.coast(*tilt, turn, std::nullopt, kDt);
    // At rest at heading 90 deg beside steel magnetised by the earth's field: 6 uT that tip the
    // field 5 deg towards the horizontal and turn its horizontal part by 9 deg.
    const Eigen::Vector3d steel(4.87, 1.62, 3.11);
    for (int k = 0; k < 30; ++k) {
        const Reading r = reading(heading(std::numbers::pi / 2.0), kEarthEnu_uT + steel, g, 0.3);
        s.acc_mps2 = 9.81 * r.up_b;
        s.mag_uT = r.mag_uT;
        s.gyro_rads.setZero();
        gate.aid(*tilt, s, kDt);
        EXPECT_TRUE(gate.last_rejected()) << k;  // judged either way
    }
    EXPECT_EQ(gate.rejected_count(), 30u);
    const Eigen::Vector3d x = tilt->orientation() * Eigen::Vector3d::UnitX();
    return std::atan2(x.y(), x.x());
}

TEST(MagAidGate, CarriesTiltsHeadingOnTheGyroWhileTheFieldIsDisturbed) {
    EXPECT_NEAR(yaw_after_turn_into_steel(true) / kDeg, 90.0, 1.0);
    EXPECT_GT(std::abs(yaw_after_turn_into_steel(false) / kDeg - 90.0), 5.0);  // the check matters
}

TEST(MagAidGate, ARecursiveEstimatorNeverSeesARejectedReading) {
    // madgwick with the magnetometer pulls its heading towards a reading; withheld, it cannot.
    auto m = make_estimator("madgwick");
    MagAidGate gate({}, true, m.get());
    std::mt19937_64 g(7);
    ImuSample s;
    for (int k = 0; k < 400; ++k) {
        const Reading r = reading(heading(0.0), kEarthEnu_uT + (k >= 40 ? Eigen::Vector3d(6.5, 2.2, 4.1) : Eigen::Vector3d::Zero()), g, 0.3);
        s.acc_mps2 = 9.81 * r.up_b;
        s.mag_uT = r.mag_uT;
        gate.aid(*m, s, kDt);
    }
    EXPECT_EQ(gate.rejected_count(), 360u);
    const Eigen::Vector3d x = m->orientation() * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(std::atan2(x.y(), x.x()) / kDeg, 0.0, 1.0);
}

// The board's defaults (strapdown, tilt) on square-16 with a steel object beside its second
// corner (16, 16): the mean yaw error on the leg into that stop and on the leg out of it (the
// board rests, turns 90 deg and rests again in the steel's field). Their difference is what the
// stop did to the heading.
struct SteelStop {
    double yaw_error_in_rad = 0.0, yaw_error_out_rad = 0.0;
    std::size_t rejected = 0;
};
SteelStop across_steel_stop(std::uint64_t seed, bool reject) {
    const auto e = sim::make_experiment("square-16");
    const sim::ImuErrorModel model = sim::ImuErrorModel::calibrated();
    // Soft steel magnetised by the earth's field (its moment along it), 0.85 m outside the corner:
    // 6 uT at the stop, which leaves the norm almost alone (-0.5 uT) but tips the field 5 deg
    // towards the horizontal and turns its horizontal part by 8.9 deg.
    const Eigen::Vector3d moment = 27.45 * model.mag_field_enu_uT.normalized();
    const auto env = std::make_shared<const sim::MagneticEnvironment>(
        std::vector<sim::MagneticDipole>{{Eigen::Vector3d(16.6, 16.6, 0.0), moment}}, std::nullopt);
    EXPECT_NEAR(env->world_field_uT(Eigen::Vector3d(16, 16, 0)).norm(), 6.0, 0.05);
    sim::SimulatedImu imu(e->trajectory, model, 20.0, seed);
    imu.set_magnetic_environment(env);
    NavigatorParams p = strapdown_params(Vehicle::board, 20.0);
    p.reject_disturbed_mag = reject;
    Navigator nav(make_estimator(std::string(default_estimator_for(Vehicle::board, true))), p);
    // Mean yaw error while rolling on the leg a -> b, clear of both ends.
    struct Leg {
        Eigen::Vector2d a, b;
        double sum = 0.0;
        int n = 0;
    };
    Leg in{e->vertices_m[1], e->vertices_m[2]}, out{e->vertices_m[2], e->vertices_m[3]};
    const auto samples = static_cast<int>(e->trajectory->duration_s() * 20.0);
    for (int i = 0; i <= samples; ++i) {
        const ImuSample s = imu.next();
        const NavState& st = nav.update(s, i == 0 ? 0.0 : 0.05);
        const sim::TruePose& t = imu.truth();
        if (!t.moving) continue;
        const Eigen::Vector3d xe = st.q_body_to_enu * Eigen::Vector3d::UnitX();
        const Eigen::Vector3d xt = t.q_body_to_enu * Eigen::Vector3d::UnitX();
        const double err = std::remainder(std::atan2(xe.y(), xe.x()) - std::atan2(xt.y(), xt.x()), 2.0 * std::numbers::pi);
        for (Leg* leg : {&in, &out}) {
            const Eigen::Vector2d along = (leg->b - leg->a).normalized();
            const Eigen::Vector2d rel = t.pos_m.head<2>() - leg->a;
            const double u = rel.dot(along) / (leg->b - leg->a).norm();
            const double off = std::abs(rel.x() * along.y() - rel.y() * along.x());
            if (u > 0.1 && u < 0.9 && off < 0.05) {
                leg->sum += err;
                ++leg->n;
            }
        }
    }
    EXPECT_GT(in.n, 100);
    EXPECT_GT(out.n, 100);
    return {in.n ? in.sum / in.n : 0.0, out.n ? out.sum / out.n : 0.0, nav.mag_rejected_count()};
}

TEST(NavigatorOnADisturbedFloor, HeadingAcrossTheStopNextToSteelIsCarriedOnTheGyro) {
    // The carry spans the leg into the stop, the stop and the turn (about 20 s); the calibrated
    // unit's gyro has 0.02 deg/s of residual bias (1 sigma) before the stops refine it: 0.4 deg.
    constexpr double kCarried = 1.0 * kDeg;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        const SteelStop with = across_steel_stop(seed, true);
        const SteelStop without = across_steel_stop(seed, false);
        EXPECT_LT(std::abs(with.yaw_error_out_rad - with.yaw_error_in_rad), kCarried) << "seed " << seed;
        EXPECT_GT(with.rejected, 20u) << "seed " << seed;  // the stop's readings, at least
        // Without the check the steel sets the heading of the next leg (8.9 deg, less the noise).
        EXPECT_GT(std::abs(without.yaw_error_out_rad - without.yaw_error_in_rad), 6.0 * kDeg) << "seed " << seed;
        EXPECT_EQ(without.rejected, with.rejected);  // judged and counted the same either way
    }
}

}  // namespace mag_disturbance_check_test
}  // namespace reckon
