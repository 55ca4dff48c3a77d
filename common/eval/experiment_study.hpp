#pragma once

#include "common/calib/calibration.hpp"
#include "common/eval/leg_error.hpp"
#include "common/eval/polyline.hpp"
#include "common/eval/track_error.hpp"
#include "common/fusion/imu_sample.hpp"
#include "common/nav/pipelines.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace reckon {

/// How one simulated run of the thesis's study is made and navigated.
struct StudyOptions {
    std::uint64_t seed = 1;   ///< the simulated unit and its noise (the same for calib-mag)
    double rate_hz = 20.0;    ///< sample rate [Hz] (20, as in the thesis)
    std::string nav = "strapdown";  ///< "strapdown" or "thesis" (make_pipeline)
    Vehicle vehicle = Vehicle::board;
    bool use_mag = true;      ///< false: the estimators' IMU-only variants, no magnetometer
    /// "ellipsoid", "minmax" (the thesis's), or "none": how the magnetometer is calibrated from
    /// a simulated figure-eight (calib-mag) of the same unit.
    std::string mag_calibration = "ellipsoid";
    /// "none" (default: the accelerometer as the raw unit reads it), "six-position" (offset and
    /// diagonal scale, calibrate_accel_six_position) or "ellipsoid" (offset and full symmetric
    /// 3x3 matrix, calibrate_accel_ellipsoid), fitted on a simulated calib-accel run of the same
    /// unit, or "dance" (calibrate_accel_dance on the calib-mag run the magnetometer is fitted on).
    std::string accel_calibration = "none";
    /// "none" (default: the starting rest alone gives the gyro bias) or "still-mean": the bias
    /// averaged over the still poses of the same simulated calib-accel run
    /// (calibrate_gyro_bias_over_still_periods); the navigator then weighs its starting rest
    /// against it (NavigatorParams::gyro_bias_prior_sigma_rads).
    std::string gyro_calibration = "none";
    /// The magnetic surroundings of the ground runs (sim::parse_mag_environment: "none",
    /// "floor", "scooter"); the calibration motions are done away from the course, in the
    /// earth's field alone.
    std::string mag_env = "none";
    /// Where the gyro bias comes from (`analyze --bias-from`, as `navigate`'s); none given: the
    /// vehicle's default, default_gyro_bias_source() (rests for the foot, else start).
    std::optional<GyroBiasSource> bias_from;
};

/// One estimator on one experiment, scored as the thesis's tables 8-21 are.
struct ExperimentResult {
    std::string experiment, algorithm, nav;
    double length_m = 0.0;  ///< of the true path [m]
    TrackError error;
    std::vector<Eigen::Vector3d> track;  ///< one position per sample, ENU metres from the start
    Polyline truth;
    LegError legs;                 ///< each leg between the track's stops against the true legs
    std::size_t true_corners = 0;  ///< RDP corners of the true path (true_corner_count)
    /// The track found as many RDP corners as the course has: only then is its turn error a
    /// measure of its corners (a track that misses corners scores the few it finds). A course
    /// of a single point (a dance in place) has no corners to miss.
    bool corners_match() const noexcept { return truth.vertices.size() < 2 || error.corners.size() == true_corners; }
};

/// The accepted values of StudyOptions::mag_calibration.
std::vector<std::string> mag_calibration_names();
/// The accepted values of StudyOptions::accel_calibration.
std::vector<std::string> accel_calibration_names();
/// The accepted values of StudyOptions::gyro_calibration.
std::vector<std::string> gyro_calibration_names();

/// The calibration the study applies: the magnetometer fitted by `options.mag_calibration` on a
/// simulated calib-mag run of the unit `options.seed` at `options.rate_hz` (the datasheet error
/// model), the accelerometer by `options.accel_calibration` and the gyro by
/// `options.gyro_calibration` on one simulated calib-accel run; no part for "none". Throws std::invalid_argument for an unknown method and CalibrationRefused
/// if a fit refuses its motion.
Calibration study_calibration(const StudyOptions& options);

/// A simulated experiment, ready to navigate: the raw samples of the datasheet unit
/// `options.seed` with `calibration` applied, and the true path.
struct StudyRun {
    std::string experiment;
    std::vector<ImuSample> samples;  ///< calibrated (apply()); magnetometer dropped if !use_mag
    Polyline truth;
    /// The true legs between the course's stops [m]; empty: the edges of `truth` (a course that
    /// stops at every vertex, as both simulators' do).
    std::vector<double> true_legs_m;
    double length_m = 0.0;
    double rate_hz = 20.0;
    /// Finite when `samples` are gyro-calibrated: the residual bias's sigma the navigator is
    /// given (calibrated_gyro_bias_sigma_rads() of the calibration's uncertainty) [rad/s].
    double gyro_bias_prior_sigma_rads = std::numeric_limits<double>::infinity();
};

/// Simulates `experiment` (a name of sim::experiment_names() or any make_experiment ground path)
/// at `options.seed` and `options.rate_hz` with the datasheet error model, and applies
/// `calibration` (with a gyro part, the run carries its residual-bias sigma). Throws std::invalid_argument for an unknown or non-ground experiment or a rate
/// that is not positive and finite.
StudyRun simulate_study_run(const std::string& experiment, const Calibration& calibration,
                            const StudyOptions& options);

/// Navigates a prepared run with `algorithm` through `options.nav` / `options.vehicle`, the gyro
/// bias from `options.bias_from` (navigate_offline(), as `navigate` does), and scores it with
/// track_error (default_rdp_epsilon_m) and leg_error. Throws std::invalid_argument for an unknown
/// algorithm, variant (a static estimator without magnetometer, say) or pipeline.
ExperimentResult navigate_study_run(const StudyRun& run, const std::string& algorithm, const StudyOptions& options);

/// Simulates the experiment, simulates calib-mag with the same seed and fits the chosen
/// magnetometer calibration, applies it, navigates with `algorithm` and scores.
ExperimentResult run_experiment(const std::string& experiment, const std::string& algorithm,
                                const StudyOptions& options);

/// As run_experiment for each algorithm, simulating and calibrating once.
std::vector<ExperimentResult> run_experiment_all(const std::string& experiment,
                                                 const std::vector<std::string>& algorithms,
                                                 const StudyOptions& options);

/// The strapdown pipeline's default estimator (the one its defaults are tuned for and the
/// targets of issue 4 are pinned with).
std::string default_study_algorithm();

}  // namespace reckon
