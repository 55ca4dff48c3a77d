#include "common/calib/accel_dance.hpp"

#include "common/calib/calibration_error.hpp"
#include "common/calib/ellipsoid_fit.hpp"
#include "common/calib/sphere_coverage.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>
#include <string>
#include <vector>

namespace reckon {
namespace {

constexpr const char* kHow =
    "turn the sensor slowly by hand through every orientation (each axis up and down, and the directions "
    "between), without jerks and without moving the hand about, as in the magnetometer's figure-eight, and redo";

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d m;
    m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
    return m;
}

// The gyro's bias over the recording's still periods (their sample-weighted mean): the quasi-
// static tests compare rates of a few tenths of rad/s, and a raw MPU-9250 is off by up to 0.09.
Eigen::Vector3d still_gyro_bias(std::span<const ImuSample> samples, const StillDetectionParams& still) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    for (const StillSegment& seg : find_still_segments(samples, still)) {
        sum += seg.stats.gyro_mean_rads * static_cast<double>(seg.end - seg.begin);
        n += seg.end - seg.begin;
    }
    return n > 0 ? Eigen::Vector3d(sum / static_cast<double>(n)) : Eigen::Vector3d::Zero();
}

}  // namespace

AccelCalibration calibrate_accel_dance(std::span<const ImuSample> samples, const AccelDanceParams& params) {
    for (const ImuSample& s : samples) {
        if (!s.acc_mps2.allFinite() || !s.gyro_rads.allFinite() || !std::isfinite(s.t_s)) {
            throw CalibrationRefused("a gyro or accelerometer reading is not finite: check the sensor and redo");
        }
    }
    const std::size_t n = samples.size();
    if (n < params.min_samples || n < 3) {
        throw CalibrationRefused(refusal_text("only %zu samples, need %zu quasi-static ones: ", n, params.min_samples) + kHow);
    }
    const double span_s = samples.back().t_s - samples.front().t_s;
    const double dt_s = span_s / static_cast<double>(n - 1);
    if (!(dt_s > 0.0)) throw CalibrationRefused(std::string("the samples' times do not advance: ") + kHow);
    const auto half = static_cast<std::size_t>(std::max(1.0, std::round(params.difference_half_span_s / dt_s)));

    // Quasi-static samples: slow, steady rotation and no change of the specific force that the
    // rotation does not explain. df/dt = -w x f + R^T da/dt for f = R^T (a + g z), so
    // df/dt + w x f is the hand's jerk in the body frame.
    const Eigen::Vector3d bias = still_gyro_bias(samples, params.still);
    std::vector<Eigen::Vector3d> x;  // readings in units of g
    std::vector<Eigen::Matrix3d> lever;  // L: ([dw/dt]x + [w]x [w]x) / g, per reading [1/m]
    for (std::size_t k = half; k + half < n; ++k) {
        const ImuSample& a = samples[k - half];
        const ImuSample& b = samples[k + half];
        const double dt = b.t_s - a.t_s;
        if (!(dt > 0.0)) continue;
        const Eigen::Vector3d w = samples[k].gyro_rads - bias;
        if (!(w.norm() <= params.max_rate_rads)) continue;
        const Eigen::Vector3d jerk = (b.acc_mps2 - a.acc_mps2) / dt + w.cross(samples[k].acc_mps2);
        if (!(jerk.norm() <= params.max_force_change_mps3)) continue;
        x.push_back(samples[k].acc_mps2 / params.gravity_mps2);
        if (params.fit_lever_arm) lever.push_back((skew((b.gyro_rads - a.gyro_rads) / dt) + skew(w) * skew(w)) / params.gravity_mps2);
    }
    if (x.size() < params.min_samples) {
        throw CalibrationRefused(refusal_text("only %zu quasi-static samples (turning at most %.1f rad/s, steadily), need %zu: ",
                                        x.size(), params.max_rate_rads, params.min_samples) +
                                 kHow);
    }
    const auto require_coverage = [&](const Eigen::Vector3d& centre) {
        // The body axis end (+-x, +-y, +-z) that came least close to the readings' directions.
        double worst_cos = 1.0;
        int worst = 0;
        for (int end = 0; end < 6; ++end) {
            const Eigen::Vector3d axis = (end % 2 == 0 ? 1.0 : -1.0) * Eigen::Vector3d::Unit(end / 2);
            double best = -1.0;
            for (const Eigen::Vector3d& v : x) best = std::max(best, (v - centre).normalized().dot(axis));
            if (best < worst_cos) {
                worst_cos = best;
                worst = end;
            }
        }
        const double worst_deg = std::acos(std::clamp(worst_cos, -1.0, 1.0)) * 180.0 / std::numbers::pi;
        if (!(worst_deg <= params.max_axis_angle_deg)) {
            throw CalibrationRefused(refusal_text("in the slow parts of the dance the sensor's %c%c axis came no closer than %.0f "
                                            "deg to pointing up, need %.0f: ",
                                            worst % 2 == 0 ? '+' : '-', "xyz"[worst / 2], worst_deg, params.max_axis_angle_deg) +
                                     kHow);
        }
        const SphereCoverage c = sphere_coverage(x, centre, params.min_cell_samples);
        if (100.0 * c.fraction < params.min_coverage_percent) {
            throw CalibrationRefused(refusal_text("the slow parts of the dance covered %.0f %% of directions, need %.0f %%: ",
                                            100.0 * c.fraction, params.min_coverage_percent) +
                                     kHow);
        }
        return std::pair{c, worst_deg};
    };
    // About the origin first (the offset is a few % of g): a still recording or a flat turn is
    // refused before any fit is tried.
    require_coverage(Eigen::Vector3d::Zero());

    const LinearEllipsoidFit start = fit_ellipsoid_linear(x, params.shape);
    if (start.status != LinearEllipsoidFit::Status::ok) {
        throw CalibrationRefused(std::string(start.status == LinearEllipsoidFit::Status::undetermined
                                                 ? "the orientations do not determine an ellipsoid: "
                                                 : "the readings lie on no ellipsoid (the hand accelerated the "
                                                   "sensor, or it was knocked): ") +
                                 kHow);
    }
    const UnitEllipsoidFit fit = refine_unit_ellipsoid(x, start.ellipsoid, params.shape, params.max_iterations, lever);
    if (!fit.converged) throw CalibrationRefused(std::string("the ellipsoid fit did not converge: ") + kHow);
    if (!(fit.conditioning >= params.min_conditioning)) {
        throw CalibrationRefused(refusal_text("the orientations leave the fit undetermined (conditioning %.2g < %.2g): ",
                                        fit.conditioning, params.min_conditioning) +
                                 kHow);
    }
    // Again about the fitted offset: one hemisphere passes about the origin when the offset is
    // large, not about the ellipsoid's centre.
    const auto [coverage, worst_axis_deg] = require_coverage(fit.offset);

    const Eigen::Matrix3d scale = fit.t.inverse();
    const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
                                    (scale + scale.transpose()) / 2.0, Eigen::EigenvaluesOnly)
                                    .eigenvalues();
    if (!(eig.minCoeff() >= params.min_scale && eig.maxCoeff() <= params.max_scale)) {
        throw CalibrationRefused(refusal_text("the fit gave an implausible scale %.3f (outside %.2f..%.2f): ",
                                        eig.minCoeff() < params.min_scale ? eig.minCoeff() : eig.maxCoeff(),
                                        params.min_scale, params.max_scale) +
                                 kHow);
    }
    double cross = 0.0;
    for (const auto& ab : kSymmetricOffDiagonal) cross = std::max(cross, std::abs(scale(ab[0], ab[1])));
    if (!(cross <= params.max_cross_axis)) {
        throw CalibrationRefused(refusal_text("the fit gave an implausible cross-axis term %.3f (more than %.2f): ", cross,
                                        params.max_cross_axis) +
                                 kHow);
    }

    if (!(fit.lever.norm() <= params.max_lever_arm_m)) {
        throw CalibrationRefused(refusal_text("the fit put the centre of the turn %.2f m from the sensor (more than %.1f): ",
                                        fit.lever.norm(), params.max_lever_arm_m) +
                                 kHow);
    }

    const double g = params.gravity_mps2;
    double sum2 = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double r = unit_ellipsoid_residual(fit, x[i], lever.empty() ? Eigen::Matrix3d::Zero() : lever[i]) * g;
        sum2 += r * r;
    }
    AccelCalibration cal;
    cal.offset_mps2 = fit.offset * g;
    cal.scale = scale;
    cal.gravity_mps2 = g;
    cal.fit.method = "dance";
    cal.fit.samples = x.size();
    cal.fit.quality["residual_rms_mps2"] = std::sqrt(sum2 / static_cast<double>(x.size()));
    cal.fit.quality["quasi_static_samples"] = static_cast<double>(x.size());
    cal.fit.quality["coverage_percent"] = 100.0 * coverage.fraction;
    cal.fit.quality["direction_eigen_ratio"] = coverage.eigen_ratio;
    cal.fit.quality["worst_axis_angle_deg"] = worst_axis_deg;
    cal.fit.quality["conditioning"] = fit.conditioning;
    cal.fit.quality["lever_arm_m"] = fit.lever.norm();
    cal.fit.quality["max_cross_axis_percent"] = 100.0 * cross;
    return cal;
}

}  // namespace reckon
