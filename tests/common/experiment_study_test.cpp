#include "common/eval/experiment_study.hpp"
#include "common/fusion/registry.hpp"
#include "common/sim/experiments.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace reckon {
namespace {

struct Summary {
    double displacement_pct = 0, turn_pct = 0, final_pct = 0;
    double worst_pct = 0;                  ///< the worst single run's displacement or turn error
    double worst_experiment_mean_pct = 0;  ///< the worst experiment's seed-mean displacement or turn
};

// The eleven experiments of the thesis through the strapdown pipeline with its default estimator,
// averaged over the simulated units of seeds 1-4 (one seed alone is one unit's luck).
Summary study(StudyOptions options, const std::string& algorithm = default_study_algorithm()) {
    Summary s;
    const auto names = sim::experiment_names();
    const double n = static_cast<double>(names.size()) * 4.0;
    std::vector<double> displacement(names.size(), 0.0), turn(names.size(), 0.0);
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        options.seed = seed;
        for (std::size_t i = 0; i < names.size(); ++i) {
            const ExperimentResult r = run_experiment(names[i], algorithm, options);
            EXPECT_FALSE(r.track.empty()) << names[i];
            s.displacement_pct += r.error.displacement_pct / n;
            s.turn_pct += r.error.turn_pct / n;
            s.final_pct += r.error.final_pct / n;
            s.worst_pct = std::max({s.worst_pct, r.error.displacement_pct, r.error.turn_pct});
            displacement[i] += r.error.displacement_pct / 4.0;
            turn[i] += r.error.turn_pct / 4.0;
        }
    }
    for (std::size_t i = 0; i < names.size(); ++i) {
        s.worst_experiment_mean_pct = std::max({s.worst_experiment_mean_pct, displacement[i], turn[i]});
    }
    return s;
}

TEST(ExperimentStudy, StrapdownWithEveryPartCalibratedMeetsAllTargets) {
    // With the magnetometer (ellipsoid, calib-mag), the accelerometer (ellipsoid) and the gyro
    // (still-mean over calib-accel's poses) calibrated, the navigator weighing its starting rest
    // against the gyro calibration, the board's default estimator (tilt): seeds 1-4 measured
    // 0.07 / 0.11 / 0.20 % (displacement, turn, final), every experiment's seed-mean <= 0.15 %
    // (0.23 / 0.31 / 0.58 %, 0.40 % before the board's attitude between stops was carried from
    // the rest, docs/notes-board.md).
    StudyOptions o;
    o.accel_calibration = "ellipsoid";
    o.gyro_calibration = "still-mean";
    const Summary s = study(o);
    EXPECT_LE(s.displacement_pct, 0.1);
    EXPECT_LE(s.turn_pct, 0.15);
    EXPECT_LE(s.final_pct, 0.25);
    EXPECT_LE(s.worst_experiment_mean_pct, 0.2);
}

TEST(ExperimentStudy, GyroStillMeanCalibrationComesFromTheAccelerometerPoses) {
    StudyOptions o;
    o.gyro_calibration = "still-mean";
    const Calibration c = study_calibration(o);
    ASSERT_TRUE(c.gyro.has_value());
    EXPECT_EQ(c.gyro->fit.method, "still-mean");
    EXPECT_FALSE(c.accel.has_value());  // accel_calibration "none": the poses serve the gyro only
    // The datasheet unit's bias is up to 5 deg/s: the fit finds a non-zero one.
    EXPECT_GT(c.gyro->bias_rads.norm(), 1e-3);
    const StudyRun calibrated = simulate_study_run("line-4", c, o);
    EXPECT_TRUE(std::isfinite(calibrated.gyro_bias_prior_sigma_rads));
    EXPECT_GT(calibrated.gyro_bias_prior_sigma_rads, 0.0);
    EXPECT_FALSE(std::isfinite(simulate_study_run("line-4", Calibration{}, o).gyro_bias_prior_sigma_rads));
}

TEST(ExperimentStudy, StrapdownWithTheMagnetometerCalibratedMeetsAllTargets) {
    // Issue 4's condition and targets: the magnetometer calibrated by an ellipsoid fit on a
    // simulated figure-eight, everything else as the datasheet unit comes (+-3 % accelerometer
    // scale, +-2 % cross-axis, +-60 mg offset, +-5 deg/s gyro bias); the strapdown pipeline with
    // its defaults (board: level start, tilt). Mean displacement <= 0.5 %, mean turn <= 1 %, no
    // experiment over 1.5 %, mean final position <= 2 %. Seeds 1-4 measured 0.22 / 0.42 / 0.57 %,
    // worst experiment 0.79 %, worst single run 1.34 % (0.24 / 0.43 / 0.59 %, 0.81 %, 1.36 % before
    // the starting rest was judged against its own gravity, docs/notes-rest.md; before
    // docs/notes-board.md's fixes: 0.36 / 0.54 / 0.84 %, 0.88 %). Seeds 1-2 were tuning data for
    // those fixes; seeds 3-8 chose nothing: 0.16 / 0.39 / 0.54 %. The thesis's best was 3.72 %.
    const Summary s = study(StudyOptions{});
    EXPECT_LE(s.displacement_pct, 0.3);
    EXPECT_LE(s.turn_pct, 0.5);
    EXPECT_LE(s.final_pct, 0.7);
    EXPECT_LE(s.worst_experiment_mean_pct, 0.9);
}

TEST(ExperimentStudy, SixPositionAccelerometerCalibrationImprovesOnTheMagnetometerAlone) {
    // Seeds 1-4 measured 0.07 / 0.11 / 0.19 %, worst experiment 0.14 % (before
    // docs/notes-board.md's fixes 0.23 / 0.31 / 0.58 %, 0.40 %).
    StudyOptions o;
    o.accel_calibration = "six-position";
    const Summary s = study(o);
    EXPECT_LE(s.displacement_pct, 0.1);
    EXPECT_LE(s.turn_pct, 0.15);
    EXPECT_LE(s.final_pct, 0.25);
    EXPECT_LE(s.worst_experiment_mean_pct, 0.2);
}

TEST(ExperimentStudy, TheDanceGivesTheAccelerometerFromTheMagnetometersFigureEight) {
    // calibrate_accel_dance on the same simulated calib-mag run as the magnetometer, no
    // calib-accel: seeds 1-4 measured 0.07 / 0.10 / 0.19 %, worst experiment 0.14 %; legs 0.20 %
    // mean (1.5 % with the magnetometer alone; docs/notes-dance.md). Seeds 1-2 chose the
    // quasi-static limits; seeds 3-4 nothing.
    StudyOptions o;
    o.accel_calibration = "dance";
    const Calibration c = study_calibration(o);
    ASSERT_TRUE(c.accel && c.mag);
    EXPECT_EQ(c.accel->fit.method, "dance");
    EXPECT_FALSE(c.gyro.has_value());
    const Summary s = study(o);
    EXPECT_LE(s.displacement_pct, 0.1);
    EXPECT_LE(s.turn_pct, 0.15);
    EXPECT_LE(s.final_pct, 0.25);
    EXPECT_LE(s.worst_experiment_mean_pct, 0.2);
}

TEST(ExperimentStudy, MadgwickThroughTheSameDefaultsAtItsMeasuredLevel) {
    // The recursive default (no magnetometer, foot, free) on the board experiments, magnetometer
    // alone calibrated: seeds 1-4 measured 0.73 / 1.24 / 3.89 %, worst experiment 2.82 % --
    // why the board's default is tilt (docs/orientation.md, "Choosing the default estimator").
    // It was 0.54 / 1.06 / 1.73 %, 3.05 % before the board aided only with samples of a
    // confirmed rest (docs/notes-board.md): a recursive filter has too little of a 1.5 s corner
    // rest left to converge on after the turn. Since the starting rest is judged against its own
    // gravity (docs/notes-rest.md): 0.72 / 1.25 / 4.55 %, worst experiment 2.78 %; the final rise
    // is seed 1's squares (1.00 -> 26.8 %), which now runs away after a corner as seeds 3-4's
    // squares already did (24-28 %), its track the same to 1 cm for the first 110 s. Since the
    // stop's plausibility test judges speed with the tilt the last rest read, not the filter's
    // (docs/notes-stops14.md: the runaway was the filter's tilt after a turn in place, a false
    // speed that refused every stop until the override): 0.47 / 0.74 / 1.38 %, worst experiment
    // 1.15 %, squares 0.3-0.9 % final on every seed.
    const Summary s = study(StudyOptions{}, "madgwick");
    EXPECT_LE(s.displacement_pct, 0.5);
    EXPECT_LE(s.turn_pct, 0.8);
    EXPECT_LE(s.final_pct, 1.5);
    EXPECT_LE(s.worst_experiment_mean_pct, 1.25);
}

TEST(ExperimentStudy, EveryEstimatorRunsThroughBothPipelinesWithFiniteOutput) {
    for (const char* nav : {"strapdown", "thesis"}) {
        StudyOptions o;
        o.nav = nav;
        std::vector<std::string> algorithms;
        for (const auto name : estimator_names()) algorithms.emplace_back(name);
        const auto results = run_experiment_all("square-4", algorithms, o);
        ASSERT_EQ(results.size(), algorithms.size());
        for (const ExperimentResult& r : results) {
            EXPECT_EQ(r.nav, nav);
            EXPECT_EQ(r.experiment, "square-4");
            EXPECT_NEAR(r.length_m, 16.0, 1e-9);
            EXPECT_FALSE(r.track.empty()) << r.algorithm;
            for (const auto& p : r.track) ASSERT_TRUE(p.allFinite()) << nav << " " << r.algorithm;
            EXPECT_TRUE(std::isfinite(r.error.displacement_pct)) << nav << " " << r.algorithm;
            EXPECT_TRUE(std::isfinite(r.error.turn_pct)) << nav << " " << r.algorithm;
            EXPECT_GE(r.error.corners.size(), 2u) << nav << " " << r.algorithm;
        }
    }
}

TEST(ExperimentStudy, SameSeedSameResultAndAnUncalibratedMagnetometerCosts) {
    const ExperimentResult a = run_experiment("square-16", "reckon", {});
    const ExperimentResult b = run_experiment("square-16", "reckon", {});
    EXPECT_EQ(a.error.displacement_m, b.error.displacement_m);
    EXPECT_EQ(a.track.size(), b.track.size());
    StudyOptions none;
    none.mag_calibration = "none";  // the calibration is applied: leaving it out changes the track
    EXPECT_NE(run_experiment("square-16", "reckon", none).error.displacement_m, a.error.displacement_m);
}

TEST(ExperimentStudy, RefusesUnknownNamesWithAReason) {
    EXPECT_THROW(run_experiment("circle-4", "reckon", {}), std::invalid_argument);
    EXPECT_THROW(run_experiment("calib-mag", "reckon", {}), std::invalid_argument);  // not a ground path
    EXPECT_THROW(run_experiment("square-4", "kalman", {}), std::invalid_argument);
    StudyOptions o;
    o.nav = "ins";
    EXPECT_THROW(run_experiment("square-4", "reckon", o), std::invalid_argument);
    o = {};
    o.mag_calibration = "sphere";
    EXPECT_THROW(run_experiment("square-4", "reckon", o), std::invalid_argument);
    o = {};
    o.accel_calibration = "twelve-position";
    EXPECT_THROW(run_experiment("square-4", "reckon", o), std::invalid_argument);
    o = {};
    o.gyro_calibration = "six-position";
    EXPECT_THROW(run_experiment("square-4", "reckon", o), std::invalid_argument);
    o = {};
    o.rate_hz = 0.0;
    EXPECT_THROW(run_experiment("square-4", "reckon", o), std::invalid_argument);
    try {
        run_experiment("circle-4", "reckon", {});
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("unknown experiment 'circle-4'"), std::string::npos);
    }
}

}  // namespace
}  // namespace reckon

namespace reckon {
namespace {

TEST(ExperimentStudy, EstimatorsWithTheirOwnBiasIntegratorDoNotRunAwayInStrapdown) {
    // Aided only at stops, mahony's integral term (k_I = 0.3 rad/s^2) turned the attitude error
    // of each unaided push into a gyro bias and diverged (46 % on square-28, seed 1); the
    // pipeline learns the bias itself and turns the estimator's off. Measured after: 1.9 % (mahony), 1.4 % (reckon).
    StudyOptions o;
    for (const char* a : {"mahony", "reckon"}) {
        const ExperimentResult r = run_experiment("square-28", a, o);
        EXPECT_LT(r.error.displacement_pct, 4.0) << a;
        EXPECT_LT(r.error.turn_pct, 5.0) << a;
    }
}

}  // namespace
}  // namespace reckon
