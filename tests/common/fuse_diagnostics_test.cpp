// Issue 15's per-sample magnetometer verdict (common/fusion/mag_rejection.hpp): its definition on
// a scripted estimator, run_estimator_diagnosed against run_estimator, and reckon on BROAD trial
// 32 (a magnet fixed 1 cm from the sensor after the first rest).
#include "common/data/imu_csv.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/fuse_run.hpp"
#include "common/fusion/mag_rejection.hpp"
#include "common/math/quaternion.hpp"
#include "common/nav/thesis_navigator.hpp"
#include "tests/support/test_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace reckon {
namespace fuse_diagnostics_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

/// An estimator whose flags are set by the test, to pin mag_rejected()'s definition.
class ScriptedFlags final : public Estimator {
public:
    explicit ScriptedFlags(bool uses_mag) : uses_mag_(uses_mag) {}
    void update(const ImuSample&, double) noexcept override {}
    Eigen::Quaterniond orientation() const noexcept override { return Eigen::Quaterniond::Identity(); }
    void reset(const Eigen::Quaterniond&) noexcept override {}
    EstimatorFlags flags() const noexcept override { return flags_; }
    std::string_view name() const noexcept override { return "scripted"; }
    bool uses_magnetometer() const noexcept override { return uses_mag_; }
    EstimatorFlags flags_;

private:
    bool uses_mag_;
};

ImuSample with_reading() {
    ImuSample s;
    s.acc_mps2 = {0.0, 0.0, 9.81};
    s.mag_uT = Eigen::Vector3d(0.0, 20.0, -40.0);
    return s;
}

TEST(MagRejected, IsTheEstimatorsMagIgnoredOnASampleWithAReading) {
    ScriptedFlags marg(true);
    ImuSample s = with_reading();
    marg.flags_.mag_ignored = false;
    EXPECT_FALSE(mag_rejected(marg, s));
    marg.flags_.mag_ignored = true;
    EXPECT_TRUE(mag_rejected(marg, s));
    // No reading: nothing to reject, whatever the flag says.
    s.mag_uT.reset();
    EXPECT_FALSE(mag_rejected(marg, s));
    // A sample refused whole (non-finite gyro/acc) leaves the previous sample's flags: not counted.
    s = with_reading();
    marg.flags_.input_rejected = true;
    EXPECT_FALSE(mag_rejected(marg, s));
    // An estimator that does not use the magnetometer never rejects it.
    ScriptedFlags imu(false);
    imu.flags_.mag_ignored = true;
    EXPECT_FALSE(mag_rejected(imu, with_reading()));
}

TEST(MagRejectionTracker, CountsRejectionsAndKeepsTheStateOverSamplesWithoutAReading) {
    ScriptedFlags e(true);
    MagRejectionTracker t;
    ImuSample s = with_reading();
    e.flags_.mag_ignored = true;
    EXPECT_TRUE(t.observe(e, s));
    EXPECT_TRUE(t.disturbed);
    ImuSample without = s;
    without.mag_uT.reset();
    EXPECT_FALSE(t.observe(e, without));
    EXPECT_TRUE(t.disturbed) << "a sample without a reading says nothing of the field";
    e.flags_.mag_ignored = false;
    EXPECT_FALSE(t.observe(e, s));
    EXPECT_FALSE(t.disturbed);
    EXPECT_EQ(t.rejected_samples, 1u);
    EXPECT_EQ(t.mag_samples, 2u);
}

// A level sensor turning about z at 20 deg/s, 100 Hz, in the field (0, 20, -40) uT; from 20 s to
// 30 s a magnet beside it adds 60 uT along body x, and every third sample has no reading.
std::vector<ImuSample> turning_with_magnet() {
    std::vector<ImuSample> out;
    const Eigen::Vector3d field(0.0, 20.0, -40.0);
    const double rate = 20.0 * std::numbers::pi / 180.0;
    for (int i = 0; i < 4000; ++i) {
        ImuSample s;
        s.t_s = i * 0.01;
        const Eigen::Quaterniond q = rotation_about_z(rate * s.t_s);
        s.gyro_rads = {0.0, 0.0, rate};
        s.acc_mps2 = {0.0, 0.0, 9.81};
        if (i % 3 != 2) {
            s.mag_uT = q.conjugate() * field;
            if (s.t_s >= 20.0 && s.t_s < 30.0) s.mag_uT->x() += 60.0;
        }
        out.push_back(s);
    }
    return out;
}

TEST(RunEstimatorDiagnosed, SameOrientationsAndOneVerdictPerSample) {
    const auto samples = turning_with_magnet();
    auto a = build_estimator("reckon", true);
    auto b = build_estimator("reckon", true);
    const auto plain = run_estimator(*a, samples);
    const DiagnosedRun run = run_estimator_diagnosed(*b, samples);
    ASSERT_EQ(run.orientations.size(), samples.size());
    ASSERT_EQ(run.mag_rejected.size(), samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
        ASSERT_EQ(run.orientations[i].coeffs(), plain[i].coeffs()) << "sample " << i;
    }
    std::size_t before = 0, during = 0, during_readings = 0, after = 0, without_reading = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const double t = samples[i].t_s;
        if (!samples[i].mag_uT) without_reading += run.mag_rejected[i];
        if (t < 20.0) before += run.mag_rejected[i];
        if (t >= 20.5 && t < 30.0 && samples[i].mag_uT) {
            ++during_readings;
            during += run.mag_rejected[i];
        }
        if (t >= 31.0) after += run.mag_rejected[i];
    }
    EXPECT_EQ(without_reading, 0u);
    EXPECT_EQ(before, 0u);
    EXPECT_EQ(during, during_readings) << "the magnet's stretch, from half a second in";
    EXPECT_EQ(after, 0u);
    std::size_t total = 0;
    for (auto r : run.mag_rejected) total += r;
    EXPECT_EQ(run.totals.rejected_samples, total);
    EXPECT_EQ(run.totals.mag_samples, 4000u - 4000u / 3u);
}

TEST(RunEstimatorDiagnosed, WithoutTheMagnetometerNothingIsRejected) {
    const auto samples = turning_with_magnet();
    auto e = build_estimator("reckon", false);
    const DiagnosedRun run = run_estimator_diagnosed(*e, samples);
    for (auto r : run.mag_rejected) ASSERT_EQ(r, 0);
    EXPECT_EQ(run.totals.mag_samples, 0u);
}

// Every estimator that uses the magnetometer rejects an implausible reading (a magnet that
// saturates the field, 300 uT); only reckon also judges a plausible but inconsistent one.
TEST(RunEstimatorDiagnosed, EveryMargEstimatorRejectsAnImplausibleReading) {
    auto samples = turning_with_magnet();
    for (auto& s : samples) {
        if (s.mag_uT && s.t_s >= 20.0 && s.t_s < 30.0) s.mag_uT->x() += 240.0;  // 300 uT along x
    }
    for (const EstimatorInfo& info : estimator_registry()) {
        if (info.magnetometer == SensorUse::none) continue;
        auto e = build_estimator(info.name, true);
        const DiagnosedRun run = run_estimator_diagnosed(*e, samples);
        std::size_t during = 0, readings = 0;
        for (std::size_t i = 0; i < samples.size(); ++i) {
            if (samples[i].mag_uT && samples[i].t_s >= 20.0 && samples[i].t_s < 30.0) {
                ++readings;
                during += run.mag_rejected[i];
            }
        }
        EXPECT_EQ(during, readings) << info.name;
    }
}

// The thesis pipeline passes each sample straight to its estimator: its verdict is the
// estimator's, for a sample with a reading, and empty without one.
TEST(NavPipelineMagVerdict, ThesisIsTheEstimatorsVerdict) {
    const auto samples = turning_with_magnet();
    ThesisNavigator nav(build_estimator("reckon", true), 100.0);
    std::size_t rejected = 0, judged = 0;
    double prev_t = 0.0;
    for (const auto& s : samples) {
        nav.update(s, s.t_s - prev_t);
        prev_t = s.t_s;
        const auto v = nav.mag_verdict();
        EXPECT_EQ(v.has_value(), s.mag_uT.has_value());
        if (!v) continue;
        ++judged;
        rejected += *v;
        EXPECT_EQ(*v, mag_rejected(nav.estimator(), s));
        if (s.t_s < 20.0) {
            EXPECT_FALSE(*v) << s.t_s;
        }
        if (s.t_s >= 20.5 && s.t_s < 30.0) {
            EXPECT_TRUE(*v) << s.t_s;
        }
    }
    EXPECT_EQ(judged, samples.size() - samples.size() / 3);
    EXPECT_GT(rejected, 600u);
}

// BROAD's converted files spell an occluded marker position "nan", which the parser refuses as a
// number; the orientation truth is not affected (broad_regression_test.cpp does the same).
std::string without_nan_cells(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size(); ++i) {
        const bool cell_start = i == 0 || text[i - 1] == ',';
        if (cell_start && text.compare(i, 3, "nan") == 0 &&
            (i + 3 == text.size() || text[i + 3] == ',' || text[i + 3] == '\n' || text[i + 3] == '\r')) {
            i += 2;
            continue;
        }
        out += text[i];
    }
    return out;
}

// Trial 32: the sensor rests for about 38 s in an undisturbed field (norm 43-45 uT), then a magnet
// is fixed 1 cm from it for the motion (the norm swings 18-66 uT, 39-95 s as the file's norm
// shows). reckon must trust every reading of the first rest and reject most of the magnet's
// stretch (measured: all 15 714 readings of 40-95 s, none of 0-35 s). Not a tuned figure: the
// bound is half the stretch, well below what a detector of a field whose norm leaves +-10 % for
// most of it rejects, so that a better detector (issue 15's `est` part) still passes.
TEST(RunEstimatorDiagnosed, ReckonRejectsTheAttachedMagnetOfBroadTrial32AndNotTheFirstRest) {
    const ImuRecording rec = parse_imu_csv(without_nan_cells(testing::read_test_data("real/broad_32_attached_magnet_1cm.csv.gz")));
    std::vector<ImuSample> excerpt;
    for (const auto& s : rec.samples) {
        if (s.t_s <= 100.0) excerpt.push_back(s);
    }
    auto e = build_estimator("reckon", true);
    const DiagnosedRun run = run_estimator_diagnosed(*e, excerpt);
    std::size_t rest = 0, rest_readings = 0, magnet = 0, magnet_readings = 0;
    for (std::size_t i = 0; i < excerpt.size(); ++i) {
        if (!excerpt[i].mag_uT) continue;
        const double t = excerpt[i].t_s;
        if (t < 35.0) {
            ++rest_readings;
            rest += run.mag_rejected[i];
        } else if (t >= 40.0 && t < 95.0) {
            ++magnet_readings;
            magnet += run.mag_rejected[i];
        }
    }
    ASSERT_GT(rest_readings, 9000u);
    ASSERT_GT(magnet_readings, 15000u);
    EXPECT_EQ(rest, 0u) << "a reading of the undisturbed first rest was rejected";
    EXPECT_GT(magnet, magnet_readings / 2) << magnet << " of " << magnet_readings << " readings rejected with the magnet";
}

}  // namespace fuse_diagnostics_test
}  // namespace reckon
