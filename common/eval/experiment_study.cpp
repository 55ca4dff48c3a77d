#include "common/eval/experiment_study.hpp"

#include "common/fusion/default_estimator.hpp"

#include "common/calib/accel_dance.hpp"
#include "common/calib/accel_ellipsoid.hpp"
#include "common/calib/accel_six_position.hpp"
#include "common/calib/gyro_bias.hpp"
#include "common/calib/mag_ellipsoid.hpp"
#include "common/calib/mag_minmax.hpp"
#include "common/fusion/estimator_registry.hpp"
#include "common/nav/gyro_bias_prior.hpp"
#include "common/nav/pipelines.hpp"
#include "common/sim/experiments.hpp"
#include "common/sim/imu_error_model.hpp"
#include "common/sim/magnetic_environment.hpp"
#include "common/sim/simulated_imu.hpp"

#include <cmath>
#include <stdexcept>

namespace reckon {
namespace {

void require_rate(double rate_hz) {
    if (!(std::isfinite(rate_hz) && rate_hz > 0.0)) {
        throw std::invalid_argument("sample rate must be a positive number of Hz, got " + std::to_string(rate_hz));
    }
}

/// One pass of a trajectory sampled by the datasheet unit `seed`, the first sample at t = 0.
std::vector<ImuSample> simulate(const sim::Experiment& e, const StudyOptions& options) {
    const sim::ImuErrorModel model = sim::ImuErrorModel::datasheet();
    sim::SimulatedImu imu(e.trajectory, model, options.rate_hz, options.seed);
    const auto env = sim::parse_mag_environment(options.mag_env);
    if (!env) throw std::invalid_argument("unknown magnetic environment '" + options.mag_env + "' (known: none, floor, scooter)");
    if (*env != sim::MagEnvironmentKind::none && e.kind == sim::ExperimentKind::ground_path) {
        imu.set_magnetic_environment(std::make_shared<const sim::MagneticEnvironment>(
            sim::MagneticEnvironment::make(*env, e.vertices_m, model.mag_field_enu_uT, options.seed)));
    }
    const auto n = static_cast<std::size_t>(std::floor(e.trajectory->duration_s() * options.rate_hz)) + 1;
    std::vector<ImuSample> samples;
    samples.reserve(n);
    for (std::size_t k = 0; k < n; ++k) samples.push_back(imu.next());
    return samples;
}

}  // namespace

std::vector<std::string> mag_calibration_names() { return {"ellipsoid", "minmax", "none"}; }

std::vector<std::string> accel_calibration_names() { return {"none", "six-position", "ellipsoid", "dance"}; }

std::vector<std::string> gyro_calibration_names() { return {"none", "still-mean"}; }

Calibration study_calibration(const StudyOptions& options) {
    const std::string& method = options.mag_calibration;
    if (method != "ellipsoid" && method != "minmax" && method != "none") {
        throw std::invalid_argument("unknown magnetometer calibration '" + method + "' (known: ellipsoid, minmax, none)");
    }
    const std::string& accel = options.accel_calibration;
    if (accel != "none" && accel != "six-position" && accel != "ellipsoid" && accel != "dance") {
        throw std::invalid_argument("unknown accelerometer calibration '" + accel + "' (known: none, six-position, ellipsoid, dance)");
    }
    const std::string& gyro = options.gyro_calibration;
    if (gyro != "none" && gyro != "still-mean") {
        throw std::invalid_argument("unknown gyro calibration '" + gyro + "' (known: none, still-mean)");
    }
    require_rate(options.rate_hz);
    Calibration c;
    if ((accel != "none" && accel != "dance") || gyro != "none") {
        const auto poses = sim::make_experiment("calib-accel");
        if (!poses) throw std::logic_error("the simulator has no calib-accel motion");
        const std::vector<ImuSample> still = simulate(*poses, options);
        if (accel == "ellipsoid") c.accel = calibrate_accel_ellipsoid(still);
        if (accel == "six-position") c.accel = calibrate_accel_six_position(still);
        if (gyro == "still-mean") c.gyro = calibrate_gyro_bias_over_still_periods(still);
    }
    // The dance fits the accelerometer on the same figure-eight the magnetometer is fitted on.
    const bool mag = method != "none" && options.use_mag;  // nothing to calibrate without the magnetometer
    if (!mag && accel != "dance") return c;
    const auto e = sim::make_experiment("calib-mag");
    if (!e) throw std::logic_error("the simulator has no calib-mag motion");
    const std::vector<ImuSample> eight = simulate(*e, options);
    if (accel == "dance") c.accel = calibrate_accel_dance(eight);
    if (!mag) return c;
    c.mag = method == "ellipsoid" ? calibrate_mag_ellipsoid(eight) : calibrate_mag_minmax(eight);
    return c;
}

StudyRun simulate_study_run(const std::string& experiment, const Calibration& calibration,
                            const StudyOptions& options) {
    require_rate(options.rate_hz);
    const auto e = sim::make_experiment(experiment);
    if (!e || e->kind != sim::ExperimentKind::ground_path) {
        std::string known;
        for (const auto& name : sim::experiment_names()) known += (known.empty() ? "" : ", ") + name;
        throw std::invalid_argument("unknown experiment '" + experiment + "' (known: " + known +
                                    "; line-L, triangle-L, square-L take any side L in m)");
    }
    StudyRun run;
    run.experiment = experiment;
    run.truth.vertices = e->vertices_m;
    run.length_m = e->length_m;
    run.rate_hz = options.rate_hz;
    run.samples = simulate(*e, options);
    run.gyro_bias_prior_sigma_rads = gyro_bias_prior_sigma_rads(calibration);
    for (ImuSample& s : run.samples) {
        s = apply(calibration, s);
        if (!options.use_mag) s.mag_uT.reset();
    }
    return run;
}

ExperimentResult navigate_study_run(const StudyRun& run, const std::string& algorithm, const StudyOptions& options) {
    if (options.nav != "strapdown" && options.nav != "thesis") {
        throw std::invalid_argument("unknown navigation pipeline '" + options.nav + "' (known: strapdown, thesis)");
    }
    // navigate's own path: with `start` exactly make_pipeline() and navigate_recording().
    const std::vector<NavState> states =
        navigate_offline(options.nav, build_estimator(algorithm, options.use_mag), options.vehicle, run.samples,
                         options.bias_from.value_or(default_gyro_bias_source(options.vehicle)),
                         Eigen::Quaterniond::Identity(), run.gyro_bias_prior_sigma_rads, run.rate_hz);

    ExperimentResult r;
    r.experiment = run.experiment;
    r.algorithm = algorithm;
    r.nav = options.nav;
    r.length_m = run.length_m;
    r.truth = run.truth;
    r.track.reserve(states.size());
    for (const NavState& s : states) r.track.push_back(s.pos_m);
    const double epsilon_m = default_rdp_epsilon_m(r.truth);
    r.error = track_error(r.track, r.truth, epsilon_m);
    r.true_corners = true_corner_count(r.truth, epsilon_m);
    r.legs = leg_error(states, run.true_legs_m.empty() ? polyline_legs_m(run.truth) : run.true_legs_m);
    return r;
}

std::vector<ExperimentResult> run_experiment_all(const std::string& experiment,
                                                 const std::vector<std::string>& algorithms,
                                                 const StudyOptions& options) {
    const StudyRun run = simulate_study_run(experiment, study_calibration(options), options);
    std::vector<ExperimentResult> results;
    results.reserve(algorithms.size());
    for (const std::string& a : algorithms) results.push_back(navigate_study_run(run, a, options));
    return results;
}

ExperimentResult run_experiment(const std::string& experiment, const std::string& algorithm,
                                const StudyOptions& options) {
    return run_experiment_all(experiment, {algorithm}, options).front();
}

// The study's runs are boards with a magnetometer: the board's default (tilt, which over seeds
// 1-4 has the lowest displacement, turn and final errors through strapdown).
std::string default_study_algorithm() { return std::string(default_estimator_for(Vehicle::board, true)); }

}  // namespace reckon
