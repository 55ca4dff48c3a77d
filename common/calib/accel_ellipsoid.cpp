#include "common/calib/accel_ellipsoid.hpp"

#include "common/calib/calibration_error.hpp"
#include "common/calib/ellipsoid_fit.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace reckon {

AccelCalibration calibrate_accel_ellipsoid(std::span<const ImuSample> samples, const AccelEllipsoidParams& params) {
    const std::vector<StillSegment> segments = find_still_segments(samples, params.still);
    const std::string how = refusal_text("hold the sensor still for %.0f s in each of %d or more orientations spread over "
                                   "every direction (each axis up and down, and tilted between: the edges and corners "
                                   "of a cube), and redo",
                                   params.still.min_duration_s + params.still.window_s, params.min_orientations);
    if (segments.empty()) {
        throw CalibrationRefused(refusal_text("no still period of %.1f s or more found: ", params.still.min_duration_s) + how);
    }
    const double g = params.gravity_mps2;

    // Distinct orientations: a pose held twice (or split by a twitch) is one.
    std::vector<Eigen::Vector3d> directions;
    const double same_cos = std::cos(params.same_orientation_deg * std::numbers::pi / 180.0);
    for (const StillSegment& seg : segments) {
        const Eigen::Vector3d d = seg.stats.acc_mean_mps2.normalized();
        const bool seen = std::any_of(directions.begin(), directions.end(), [&](const Eigen::Vector3d& e) { return e.dot(d) >= same_cos; });
        if (!seen) directions.push_back(d);
    }
    const int orientations = static_cast<int>(directions.size());
    if (orientations < params.min_orientations) {
        throw CalibrationRefused(refusal_text("only %d distinct still orientation%s found (%zu still period%s), need %d: ", orientations,
                                        orientations == 1 ? "" : "s", segments.size(), segments.size() == 1 ? "" : "s",
                                        params.min_orientations) +
                                 how);
    }

    std::vector<Eigen::Vector3d> x;  // pose means in units of g
    x.reserve(segments.size());
    for (const StillSegment& seg : segments) x.push_back(seg.stats.acc_mean_mps2 / g);

    // Start: the linear quadric fit; then Gauss-Newton on the geometric residuals.
    const LinearEllipsoidFit start = fit_ellipsoid_linear(x);
    if (start.status == LinearEllipsoidFit::Status::undetermined) {
        throw CalibrationRefused("the still orientations do not determine an ellipsoid (too alike, or all on one "
                                 "side): " + how);
    }
    if (start.status == LinearEllipsoidFit::Status::not_ellipsoid) {
        throw CalibrationRefused("the still readings lie on no ellipsoid (the poses disagree: moved or knocked?): " + how);
    }
    const UnitEllipsoidFit fit = refine_unit_ellipsoid(x, start.ellipsoid, EllipsoidShape::symmetric, params.max_iterations);
    if (!fit.converged) {
        throw CalibrationRefused("the ellipsoid fit did not converge: the poses disagree; " + how);
    }
    const double conditioning = fit.conditioning;
    if (!(conditioning >= params.min_conditioning)) {
        throw CalibrationRefused(refusal_text("the still orientations leave the fit undetermined (conditioning %.2g < %.2g: "
                                        "too alike, or all on one side): ",
                                        conditioning, params.min_conditioning) +
                                 how);
    }

    const Eigen::Vector3d o = fit.offset * g;
    const Eigen::Matrix3d& t = fit.t;
    const Eigen::Matrix3d scale = t.inverse();

    double pose_sum2 = 0.0, max_pose = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double r = std::abs(unit_ellipsoid_residual(fit, x[i])) * g;
        pose_sum2 += r * r;
        if (r > max_pose) max_pose = r;
        if (r > params.max_pose_residual_mps2) {
            throw CalibrationRefused(refusal_text("the still pose at %.1f-%.1f s is %.3f m/s^2 off the others' ellipsoid (more "
                                            "than %.3f: it moved or was knocked): ",
                                            segments[i].start_s, segments[i].end_s, r, params.max_pose_residual_mps2) +
                                     how);
        }
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> scale_eig(scale);
    const double smin = scale_eig.eigenvalues().minCoeff(), smax = scale_eig.eigenvalues().maxCoeff();
    if (!(smin >= params.min_scale && smax <= params.max_scale)) {
        throw CalibrationRefused(refusal_text("the ellipsoid fit gave an implausible scale %.3f (outside %.2f..%.2f): ",
                                        smin < params.min_scale ? smin : smax, params.min_scale, params.max_scale) +
                                 how);
    }
    double cross = 0.0;
    for (const auto& ab : kSymmetricOffDiagonal) cross = std::max(cross, std::abs(scale(ab[0], ab[1])));
    if (!(cross <= params.max_cross_axis)) {
        throw CalibrationRefused(refusal_text("the ellipsoid fit gave an implausible cross-axis term %.3f (more than %.2f): ",
                                        cross, params.max_cross_axis) +
                                 how);
    }

    double sum2 = 0.0;
    std::size_t used = 0;
    for (const StillSegment& seg : segments) {
        for (std::size_t i = seg.begin; i < seg.end; ++i) {
            const double r = (t * (samples[i].acc_mps2 - o)).norm() - g;
            sum2 += r * r;
            ++used;
        }
    }

    AccelCalibration cal;
    cal.offset_mps2 = o;
    cal.scale = scale;
    cal.gravity_mps2 = g;
    cal.fit.method = "ellipsoid";
    cal.fit.samples = used;
    cal.fit.quality["residual_rms_mps2"] = std::sqrt(sum2 / static_cast<double>(used));
    cal.fit.quality["pose_residual_rms_mps2"] = std::sqrt(pose_sum2 / static_cast<double>(x.size()));
    cal.fit.quality["max_pose_residual_mps2"] = max_pose;
    cal.fit.quality["poses"] = static_cast<double>(x.size());
    cal.fit.quality["orientations"] = orientations;
    cal.fit.quality["conditioning"] = conditioning;
    cal.fit.quality["max_cross_axis_percent"] = 100.0 * cross;
    return cal;
}

}  // namespace reckon
