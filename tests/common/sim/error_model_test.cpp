// The MPU-9250 error model: seeds, noise, ADC, ranges, axes, per-unit errors, hard/soft iron, drift.
#include "common/sim/experiments.hpp"
#include "common/sim/simulated_imu.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

namespace reckon::sim {
namespace error_model_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

constexpr double kDeg = std::numbers::pi / 180.0;

// A board lying still and level for `duration`, or spinning about z and accelerating along x.
class TestMotion final : public Trajectory {
public:
    TestMotion(double duration_s, double spin_rads, double acc_mps2)
        : duration_(duration_s), spin_(spin_rads), acc_(acc_mps2) {}
    TruePose at(double t_s) const override {
        TruePose p;
        p.q_body_to_enu = Eigen::Quaterniond(Eigen::AngleAxisd(spin_ * t_s, Eigen::Vector3d::UnitZ()));
        p.gyro_rads = {0.0, 0.0, spin_};
        p.acc_mps2 = p.q_body_to_enu * Eigen::Vector3d(acc_, 0.0, 0.0);  // along the body's x axis
        p.moving = spin_ != 0.0 || acc_ != 0.0;
        return p;
    }
    double duration_s() const noexcept override { return duration_; }

private:
    double duration_, spin_, acc_;
};

std::shared_ptr<const Trajectory> still(double duration_s = 100.0) {
    return std::make_shared<const TestMotion>(duration_s, 0.0, 0.0);
}

std::vector<ImuSample> run(const std::shared_ptr<const Trajectory>& tr, const ImuErrorModel& m, double rate_hz,
                           std::uint64_t seed, int n) {
    SimulatedImu imu(tr, m, rate_hz, seed);
    std::vector<ImuSample> v;
    for (int i = 0; i < n; ++i) v.push_back(imu.next());
    return v;
}

double sd(const std::vector<double>& x) {
    double s = 0, s2 = 0;
    for (double v : x) {
        s += v;
        s2 += v * v;
    }
    const double n = static_cast<double>(x.size());
    return std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n)));
}

bool same(const ImuSample& a, const ImuSample& b) {
    return a.t_s == b.t_s && a.gyro_rads == b.gyro_rads && a.acc_mps2 == b.acc_mps2 && a.mag_uT == b.mag_uT;
}

TEST(ErrorModel, PresetsByName) {
    for (const auto& name : ImuErrorModel::preset_names()) EXPECT_TRUE(ImuErrorModel::preset(name)) << name;
    EXPECT_FALSE(ImuErrorModel::preset("raw"));
    const ImuErrorModel c = ImuErrorModel::calibrated(), d = ImuErrorModel{};
    EXPECT_EQ(c.gyro_residual_bias_sigma_rads, d.gyro_residual_bias_sigma_rads);
    EXPECT_EQ(c.gyro_bias_tolerance_rads, 0.0);  // the calibrated preset has no raw tolerances
    const auto a = run(still(), ImuErrorModel::calibrated(), 50.0, 4, 200), b = run(still(), ImuErrorModel{}, 50.0, 4, 200);
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(same(a[i], b[i])) << i;
    const ImuErrorModel ds = ImuErrorModel::datasheet();
    EXPECT_NEAR(ds.gyro_bias_tolerance_rads, 5.0 * kDeg, 1e-15);
    EXPECT_NEAR(ds.acc_bias_tolerance_mps2.z(), 0.080 * 9.80665, 1e-12);
}

TEST(ErrorModel, SameSeedSameSamplesOtherSeedOtherSamples) {
    const auto e = *make_experiment("square-4");
    for (const ImuErrorModel& m : {ImuErrorModel::datasheet(), ImuErrorModel::calibrated()}) {
        const auto a = run(e.trajectory, m, 100.0, 7, 2000), b = run(e.trajectory, m, 100.0, 7, 2000);
        const auto c = run(e.trajectory, m, 100.0, 8, 2000);
        int differ = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            EXPECT_TRUE(same(a[i], b[i])) << i;
            differ += !same(a[i], c[i]);
        }
        EXPECT_GT(differ, 1900);
    }
}

TEST(ErrorModel, PerUnitErrorsDependOnTheSeedAloneNotOnExperimentOrRate) {
    const ImuErrorModel m = ImuErrorModel::datasheet();
    const UnitErrors expected = draw_unit_errors(m, 42);
    for (const char* name : {"calib-mag", "calib-accel", "square-4", "spiral"}) {
        for (double rate : {20.0, 100.0, 1000.0}) {
            const SimulatedImu imu(make_experiment(name)->trajectory, m, rate, 42);
            EXPECT_EQ(imu.unit().gyro_bias_rads, expected.gyro_bias_rads) << name << " " << rate;
            EXPECT_EQ(imu.unit().acc_bias_mps2, expected.acc_bias_mps2);
            EXPECT_EQ(imu.unit().gyro_matrix, expected.gyro_matrix);
            EXPECT_EQ(imu.unit().acc_matrix, expected.acc_matrix);
            EXPECT_EQ(imu.unit().mag_hard_iron_uT, expected.mag_hard_iron_uT);
            EXPECT_EQ(imu.unit().mag_soft_iron, expected.mag_soft_iron);
        }
    }
    // Another seed is another unit: every one of its constant errors differs.
    const UnitErrors other = draw_unit_errors(m, 43);
    EXPECT_NE(other.gyro_bias_rads, expected.gyro_bias_rads);
    EXPECT_NE(other.acc_bias_mps2, expected.acc_bias_mps2);
    EXPECT_NE(other.gyro_matrix, expected.gyro_matrix);
    EXPECT_NE(other.acc_matrix, expected.acc_matrix);
    EXPECT_NE(other.mag_hard_iron_uT, expected.mag_hard_iron_uT);
    EXPECT_NE(other.mag_soft_iron, expected.mag_soft_iron);
    // And what the unit reads at rest at the start is the same whatever comes after.
    auto rest_gyro_mean = [&](const char* name) {
        const auto v = run(make_experiment(name)->trajectory, m, 100.0, 42, 250);  // first 2.5 s: still
        Eigen::Vector3d s = Eigen::Vector3d::Zero();
        for (const auto& x : v) s += x.gyro_rads;
        return Eigen::Vector3d(s / static_cast<double>(v.size()));
    };
    EXPECT_LT((rest_gyro_mean("calib-accel") - rest_gyro_mean("square-4")).norm(), 0.1 * kDeg);
    EXPECT_LT((rest_gyro_mean("square-4") - expected.gyro_bias_rads).norm(), 0.1 * kDeg);
}

TEST(ErrorModel, DatasheetUnitsStayWithinTheDatasheetTolerances) {
    const ImuErrorModel m = ImuErrorModel::datasheet();
    double max_gyro_bias = 0, max_acc_z = 0, max_scale = 0, max_cross = 0, max_hard = 0;
    for (std::uint64_t seed = 0; seed < 300; ++seed) {
        const UnitErrors u = draw_unit_errors(m, seed);
        max_gyro_bias = std::max(max_gyro_bias, u.gyro_bias_rads.cwiseAbs().maxCoeff());
        EXPECT_LE(u.acc_bias_mps2.head<2>().cwiseAbs().maxCoeff(), 0.060 * 9.80665);
        max_acc_z = std::max(max_acc_z, std::abs(u.acc_bias_mps2.z()));
        for (const Eigen::Matrix3d* t : {&u.gyro_matrix, &u.acc_matrix}) {
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 3; ++c) {
                    if (r == c) max_scale = std::max(max_scale, std::abs((*t)(r, c) - 1.0));
                    else max_cross = std::max(max_cross, std::abs((*t)(r, c) / (*t)(r, r)));
                }
            }
        }
        max_hard = std::max(max_hard, u.mag_hard_iron_uT.cwiseAbs().maxCoeff());
        EXPECT_LT((u.mag_soft_iron - u.mag_soft_iron.transpose()).norm(), 1e-15);  // symmetric
        EXPECT_LT((u.mag_soft_iron - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 0.05 + 1e-12);
        EXPECT_GT(u.mag_soft_iron.determinant(), 0.8);
    }
    // Uniform within the tolerance: the bounds are reached nearly, never passed.
    EXPECT_LE(max_gyro_bias, 5.0 * kDeg);
    EXPECT_GT(max_gyro_bias, 4.8 * kDeg);
    EXPECT_LE(max_acc_z, 0.080 * 9.80665);
    EXPECT_GT(max_acc_z, 0.075 * 9.80665);
    EXPECT_LE(max_scale, 0.03);
    EXPECT_GT(max_scale, 0.029);
    EXPECT_LE(max_cross, 0.02);
    EXPECT_GT(max_cross, 0.019);
    EXPECT_LE(max_hard, 50.0);
    EXPECT_GT(max_hard, 45.0);
}

TEST(ErrorModel, NoiseMatchesTheDatasheetDensityThroughTheDlpf) {
    ImuErrorModel m = ImuErrorModel::calibrated();
    struct Case {
        double rate_hz, gyro_bw_hz, acc_bw_hz;
    };
    // 100 Hz: the DLPF's 41 / 44.8 Hz; 20 Hz: Nyquist's 10 Hz.
    for (const Case c : {Case{100.0, 41.0, 44.8}, Case{20.0, 10.0, 10.0}}) {
        const auto v = run(still(), m, c.rate_hz, 3, 4000);
        std::vector<double> gx, az;
        for (const auto& s : v) {
            gx.push_back(s.gyro_rads.x());
            az.push_back(s.acc_mps2.z());
        }
        const double gyro_expected = 0.01 * kDeg * std::sqrt(c.gyro_bw_hz);  // 0.01 deg/s/sqrt(Hz)
        const double acc_expected = 300e-6 * 9.80665 * std::sqrt(c.acc_bw_hz);  // 300 ug/sqrt(Hz)
        EXPECT_NEAR(sd(gx), gyro_expected, 0.06 * gyro_expected) << c.rate_hz;
        EXPECT_NEAR(sd(az), acc_expected, 0.06 * acc_expected) << c.rate_hz;
    }
}

TEST(ErrorModel, ReadingsAreWholeCountsOfTheRangesLsb) {
    const auto e = *make_experiment("calib-mag");
    for (const GyroRange g : {GyroRange::dps250, GyroRange::dps500, GyroRange::dps1000, GyroRange::dps2000}) {
        for (const AccelRange a : {AccelRange::g2, AccelRange::g4, AccelRange::g8, AccelRange::g16}) {
            ImuErrorModel m = ImuErrorModel::datasheet();
            m.gyro_range = g;
            m.acc_range = a;
            m.mag_resolution = g == GyroRange::dps500 ? MagResolution::bits14 : MagResolution::bits16;
            const double g_lsb = std::numbers::pi / 180.0 / sensitivity_lsb_per_dps(g);
            const double a_lsb = 9.80665 / sensitivity_lsb_per_g(a);
            EXPECT_NEAR(m.gyro_lsb_rads(), g_lsb, 1e-18);
            EXPECT_NEAR(m.acc_lsb_mps2(), a_lsb, 1e-18);
            SimulatedImu imu(e.trajectory, m, 100.0, 5);
            for (int i = 0; i < 600; ++i) {
                const ImuSample s = imu.next();
                for (int k = 0; k < 3; ++k) {
                    const double gc = s.gyro_rads[k] / g_lsb, ac = s.acc_mps2[k] / a_lsb;
                    EXPECT_NEAR(gc, std::round(gc), 1e-6);
                    EXPECT_NEAR(ac, std::round(ac), 1e-6);
                    if (s.mag_uT) {
                        const double mc = (*s.mag_uT)[k] / m.mag_lsb_uT();
                        EXPECT_NEAR(mc, std::round(mc), 1e-6);
                    }
                }
            }
        }
    }
    EXPECT_EQ(ImuErrorModel{}.mag_lsb_uT(), 0.15);
    ImuErrorModel m14;
    m14.mag_resolution = MagResolution::bits14;
    EXPECT_EQ(m14.mag_lsb_uT(), 0.6);
}

TEST(ErrorModel, SaturatesAtFullScale) {
    // 6 rad/s = 344 deg/s about z, and 3 g along x.
    const auto fast = std::make_shared<const TestMotion>(10.0, 6.0, 3.0 * 9.80665);
    ImuErrorModel m = ImuErrorModel::ideal();
    m.adc = true;
    {
        const ImuSample s = SimulatedImu(fast, m, 100.0, 1).next();
        EXPECT_NEAR(s.gyro_rads.z(), 32767.0 / 131.0 * kDeg, 1e-12);  // +-250 deg/s
        EXPECT_NEAR(s.acc_mps2.x(), 32767.0 / 16384.0 * 9.80665, 1e-12);   // +-2 g
        EXPECT_NEAR(s.acc_mps2.z(), 9.80665, m.acc_lsb_mps2());
    }
    m.gyro_range = GyroRange::dps500;
    m.acc_range = AccelRange::g4;
    {
        const ImuSample s = SimulatedImu(fast, m, 100.0, 1).next();
        EXPECT_NEAR(s.gyro_rads.z(), 6.0, m.gyro_lsb_rads());
        EXPECT_NEAR(s.acc_mps2.x(), 3.0 * 9.80665, m.acc_lsb_mps2());
    }
    const auto backwards = std::make_shared<const TestMotion>(10.0, -6.0, -3.0 * 9.80665);
    m = ImuErrorModel::ideal();
    m.adc = true;
    const ImuSample s = SimulatedImu(backwards, m, 100.0, 1).next();
    EXPECT_NEAR(s.gyro_rads.z(), -32768.0 / 131.0 * kDeg, 1e-12);
    EXPECT_NEAR(s.acc_mps2.x(), -2.0 * 9.80665, 1e-12);
    // The AK8963 saturates at +-32760 counts (4914 uT).
    ImuErrorModel strong = ImuErrorModel::ideal();
    strong.adc = true;
    strong.mag_field_enu_uT = {6000.0, 0.0, -6000.0};
    const ImuSample ms = SimulatedImu(still(), strong, 100.0, 1).next();
    EXPECT_NEAR(ms.mag_uT->x(), 32760 * 0.15, 1e-9);
    EXPECT_NEAR(ms.mag_uT->z(), -32760 * 0.15, 1e-9);
    EXPECT_EQ(ImuErrorModel{}.mag_max_counts(), 32760.0);
}

TEST(ErrorModel, MagnetometerAxesAreTheAk8963sSwappedAndZReversed) {
    EXPECT_EQ(ak8963_to_body({1, 2, 3}), Eigen::Vector3d(2, 1, -3));
    EXPECT_EQ(body_to_ak8963(ak8963_to_body({1, 2, 3})), Eigen::Vector3d(1, 2, 3));
    const auto e = *make_experiment("calib-mag");
    for (const ImuErrorModel& base : {ImuErrorModel::ideal(), ImuErrorModel::datasheet()}) {
        ImuErrorModel chip = base;
        chip.mag_axes = MagAxes::chip;
        SimulatedImu a(e.trajectory, base, 100.0, 9), b(e.trajectory, chip, 100.0, 9);
        int compared = 0;
        for (int i = 0; i < 3000; ++i) {
            const ImuSample sa = a.next(), sb = b.next();
            ASSERT_EQ(sa.mag_uT.has_value(), sb.mag_uT.has_value());
            if (!sa.mag_uT) continue;
            EXPECT_EQ(*sb.mag_uT, body_to_ak8963(*sa.mag_uT)) << i;
            ++compared;
            EXPECT_EQ(sa.acc_mps2, sb.acc_mps2);  // accelerometer and gyro stay in the body axes
        }
        EXPECT_EQ(compared, 3000);
    }
    // Level, heading east: the body frame is ENU, so the body-frame reading is the ENU field and
    // the chip reads it with x and y swapped and z reversed.
    ImuErrorModel ideal_chip = ImuErrorModel::ideal();
    ideal_chip.mag_axes = MagAxes::chip;
    const Eigen::Vector3d f = ImuErrorModel{}.mag_field_enu_uT;
    EXPECT_LT((*SimulatedImu(still(), ImuErrorModel::ideal(), 20.0, 1).next().mag_uT - f).norm(), 1e-12);
    EXPECT_LT((*SimulatedImu(still(), ideal_chip, 20.0, 1).next().mag_uT - Eigen::Vector3d(f.y(), f.x(), -f.z())).norm(), 1e-12);
}

TEST(ErrorModel, HardAndSoftIronShowInTheRawMagnetometer) {
    const auto e = *make_experiment("calib-mag");
    auto extremes = [&](const ImuErrorModel& m, std::uint64_t seed) {
        SimulatedImu imu(e.trajectory, m, 100.0, seed);
        Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
        const int n = static_cast<int>(e.trajectory->duration_s() * 100.0);
        for (int i = 0; i < n; ++i) {
            const ImuSample s = imu.next();
            if (!s.mag_uT) continue;
            lo = lo.cwiseMin(*s.mag_uT);
            hi = hi.cwiseMax(*s.mag_uT);
        }
        return std::pair{lo, hi};
    };
    const double field = ImuErrorModel{}.mag_field_enu_uT.norm();
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        const UnitErrors u = draw_unit_errors(ImuErrorModel::datasheet(), seed);
        const auto [lo, hi] = extremes(ImuErrorModel::datasheet(), seed);
        // The thesis's min/max: the centre of the cloud is the hard iron ...
        const Eigen::Vector3d centre = 0.5 * (lo + hi);
        EXPECT_LT((centre - u.mag_hard_iron_uT).norm(), 3.0) << seed;
        EXPECT_GT(u.mag_hard_iron_uT.norm(), 10.0) << seed;
        // ... and its half-widths those of the soft-iron ellipsoid: |field| times each row's norm.
        const Eigen::Vector3d half = 0.5 * (hi - lo);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(half[k], field * u.mag_soft_iron.row(k).norm(), 0.05 * field) << seed;
    }
    // A calibrated unit's cloud is a sphere of the field's radius round the origin.
    const auto [lo, hi] = extremes(ImuErrorModel::calibrated(), 1);
    EXPECT_LT((0.5 * (lo + hi)).norm(), 2.0);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(0.5 * (hi[k] - lo[k]), field, 0.05 * field);
}

TEST(ErrorModel, BiasDriftsAsARandomWalk) {
    const ImuErrorModel m = ImuErrorModel::datasheet();
    const double t_end = 100.0, rate = 20.0;
    std::vector<double> gyro_drift, acc_drift;
    for (std::uint64_t seed = 0; seed < 60; ++seed) {
        SimulatedImu imu(still(t_end), m, rate, seed);
        for (int i = 0; i <= static_cast<int>(t_end * rate); ++i) imu.next();
        gyro_drift.push_back(imu.gyro_bias_now_rads().x() - imu.unit().gyro_bias_rads.x());
        acc_drift.push_back(imu.acc_bias_now_mps2().y() - imu.unit().acc_bias_mps2.y());
    }
    const double gyro_expected = m.gyro_bias_random_walk_rads_per_s_sqrt_s * std::sqrt(t_end);
    const double acc_expected = m.acc_bias_random_walk_mps2_per_sqrt_s * std::sqrt(t_end);
    EXPECT_NEAR(sd(gyro_drift), gyro_expected, 0.3 * gyro_expected);
    EXPECT_NEAR(sd(acc_drift), acc_expected, 0.3 * acc_expected);
    // The calibrated preset has no drift; neither does the first sample.
    SimulatedImu c(still(), ImuErrorModel::calibrated(), rate, 1);
    for (int i = 0; i < 100; ++i) c.next();
    EXPECT_EQ(c.gyro_bias_now_rads(), c.unit().gyro_bias_rads);
    SimulatedImu d(still(), m, rate, 1);
    d.next();
    EXPECT_EQ(d.gyro_bias_now_rads(), d.unit().gyro_bias_rads);
}

TEST(ErrorModel, RawUnitReadsItsBiasScaleAndCrossAxisAtRest) {
    // Level and still: acc = acc_matrix * (0, 0, g) + bias, i.e. the third column times g.
    const ImuErrorModel m = ImuErrorModel::datasheet();
    const auto v = run(still(), m, 100.0, 11, 500);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& s : v) mean += s.acc_mps2;
    mean /= static_cast<double>(v.size());
    const UnitErrors u = draw_unit_errors(m, 11);
    const Eigen::Vector3d expected = u.acc_matrix.col(2) * 9.80665 + u.acc_bias_mps2;
    EXPECT_LT((mean - expected).norm(), 0.005);
    EXPECT_GT((mean - Eigen::Vector3d(0, 0, 9.80665)).norm(), 0.05);  // far from a perfect sensor
}

TEST(ErrorModel, IdealSensorReadsTheTruthAndCalibrationMotionsDoNotShake) {
    const auto e = *make_experiment("calib-mag");
    SimulatedImu imu(e.trajectory, ImuErrorModel::ideal(), 50.0, 1);
    for (int i = 0; i < 2000; ++i) {
        const ImuSample s = imu.next();
        EXPECT_LT((s.gyro_rads - imu.truth().gyro_rads).norm(), 1e-12) << s.t_s;
        const Eigen::Vector3d f =
            imu.truth().q_body_to_enu.conjugate() * (imu.truth().acc_mps2 + Eigen::Vector3d(0, 0, 9.80665));
        EXPECT_LT((s.acc_mps2 - f).norm(), 1e-12) << s.t_s;
    }
}

TEST(ErrorModel, MagnetometerRateModes) {
    for (const double mag_rate : {100.0, 8.0}) {
        ImuErrorModel m = ImuErrorModel::datasheet();
        m.mag_rate_hz = mag_rate;
        for (const double rate : {20.0, 200.0, 1000.0}) {
            SimulatedImu imu(still(), m, rate, 1);
            int with_mag = 0;
            for (int i = 0; i < static_cast<int>(10.0 * rate); ++i) with_mag += imu.next().mag_uT.has_value();
            EXPECT_EQ(with_mag, static_cast<int>(10.0 * std::min(mag_rate, rate))) << mag_rate << " " << rate;
        }
    }
}

TEST(ErrorModel, DlpfAndRangeTables) {
    EXPECT_EQ(gyro_dlpf_bandwidth_hz(3), 41.0);
    EXPECT_EQ(gyro_dlpf_bandwidth_hz(2), 92.0);
    EXPECT_EQ(accel_dlpf_bandwidth_hz(3), 44.8);
    EXPECT_EQ(accel_dlpf_bandwidth_hz(6), 5.05);
    EXPECT_THROW(gyro_dlpf_bandwidth_hz(8), std::invalid_argument);
    EXPECT_EQ(gyro_range_of_dps(1000), GyroRange::dps1000);
    EXPECT_FALSE(gyro_range_of_dps(300));
    EXPECT_EQ(accel_range_of_g(16), AccelRange::g16);
    EXPECT_FALSE(accel_range_of_g(3));
    EXPECT_EQ(sensitivity_lsb_per_dps(GyroRange::dps2000), 16.4);
    EXPECT_EQ(sensitivity_lsb_per_g(AccelRange::g8), 4096.0);
}

}  // namespace error_model_test
}  // namespace reckon::sim
