#include "common/calib/accel_six_position.hpp"

#include "common/calib/calibration_error.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace reckon {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Pose index 2 * axis + (axis points down): "+x up" means the x axis points up (reads +g).
constexpr std::array<const char*, 6> kPoseNames = {"+x up", "-x up", "+y up", "-y up", "+z up", "-z up"};

struct Pose {
    const StillSegment* segment;
    int index;
    double angle_deg;
};

// Norm of the calibrated reading and its derivatives with respect to (o, s).
double calibrated_norm(const Eigen::Vector3d& a, const Eigen::Vector3d& o, const Eigen::Vector3d& s, Vector6d* jac) {
    const Eigen::Vector3d u = (a - o).cwiseQuotient(s);
    const double n = u.norm();
    if (jac) {
        for (int k = 0; k < 3; ++k) {
            (*jac)[k] = -u[k] / (n * s[k]);             // d|u| / d o_k
            (*jac)[k + 3] = -u[k] * u[k] / (n * s[k]);  // d|u| / d s_k
        }
    }
    return n;
}


}  // namespace

AccelCalibration calibrate_accel_six_position(std::span<const ImuSample> samples, const SixPositionParams& params) {
    const std::vector<StillSegment> segments = find_still_segments(samples, params.still);
    const std::string how = refusal_text("hold the sensor still for %.0f s with each axis pointing up, then down (%.0f deg "
                                   "at most off the vertical), and redo",
                                   params.still.min_duration_s + params.still.window_s, params.max_axis_angle_deg);
    if (segments.empty()) {
        throw CalibrationRefused(refusal_text("no still period of %.1f s or more found: ", params.still.min_duration_s) + how);
    }

    std::vector<Pose> poses;
    std::array<int, 6> found{};
    int ignored = 0;
    for (const StillSegment& seg : segments) {
        const Eigen::Vector3d& m = seg.stats.acc_mean_mps2;
        Eigen::Index axis = 0;
        m.cwiseAbs().maxCoeff(&axis);
        const double norm = m.norm();
        const double angle_deg =
            norm > 0.0 ? std::acos(std::clamp(std::abs(m[axis]) / norm, 0.0, 1.0)) * 180.0 / std::numbers::pi : 90.0;
        if (!(angle_deg <= params.max_axis_angle_deg)) {
            ++ignored;
            continue;
        }
        const int index = static_cast<int>(2 * axis) + (m[axis] < 0.0 ? 1 : 0);
        ++found[static_cast<std::size_t>(index)];
        poses.push_back({&seg, index, angle_deg});
    }
    const int distinct = static_cast<int>(std::count_if(found.begin(), found.end(), [](int c) { return c > 0; }));
    if (distinct < 6) {
        std::string missing;
        for (std::size_t i = 0; i < 6; ++i) {
            if (found[i] == 0) missing += (missing.empty() ? "" : ", ") + std::string(kPoseNames[i]);
        }
        std::string text = "only " + std::to_string(distinct) + " of 6 orientations found: missing " + missing;
        if (ignored > 0) {
            text += " (" + std::to_string(ignored) + " still period" + (ignored == 1 ? " was" : "s were") +
                    refusal_text(" more than %.0f deg from every axis)", params.max_axis_angle_deg);
        }
        throw CalibrationRefused(text + ": " + how);
    }

    // Start from the classic six-position solution, per axis from the up and down means:
    // o = (up + down) / 2, s = (up - down) / 2g.
    const double g = params.gravity_mps2;
    std::array<Eigen::Vector3d, 6> pose_mean;
    pose_mean.fill(Eigen::Vector3d::Zero());
    for (const Pose& p : poses) pose_mean[static_cast<std::size_t>(p.index)] += p.segment->stats.acc_mean_mps2 / found[static_cast<std::size_t>(p.index)];
    Eigen::Vector3d o, s;
    for (int k = 0; k < 3; ++k) {
        const double up = pose_mean[static_cast<std::size_t>(2 * k)][k], down = pose_mean[static_cast<std::size_t>(2 * k + 1)][k];
        o[k] = (up + down) / 2.0;
        s[k] = (up - down) / (2.0 * g);
    }

    // Gauss-Newton on r_i = |(a_i - o) / s| - g over the pose means; it also takes the poses'
    // tilt into account, which the half-sum start ignores.
    bool converged = false;
    for (int it = 0; it < params.max_iterations && !converged; ++it) {
        Matrix6d h = Matrix6d::Zero();
        Vector6d b = Vector6d::Zero();
        for (const Pose& p : poses) {
            Vector6d j;
            const double r = calibrated_norm(p.segment->stats.acc_mean_mps2, o, s, &j) - g;
            h += j * j.transpose();
            b += j * r;
        }
        const Vector6d step = -h.ldlt().solve(b);
        if (!step.allFinite()) break;
        o += step.head<3>();
        s += step.tail<3>();
        converged = step.norm() < 1e-10;
    }
    if (!converged || !o.allFinite() || !s.allFinite()) {
        throw CalibrationRefused("the six-position fit did not converge: the poses disagree; " + how);
    }
    for (int k = 0; k < 3; ++k) {
        if (!(s[k] >= params.min_scale && s[k] <= params.max_scale)) {
            char text[200];
            std::snprintf(text, sizeof text, "the six-position fit gave an implausible scale %.3f on %c (outside %.2f..%.2f): ",
                          s[k], "xyz"[k], params.min_scale, params.max_scale);
            throw CalibrationRefused(text + how);
        }
    }

    double sum2 = 0.0, pose_sum2 = 0.0, max_angle = 0.0;
    std::size_t used = 0;
    for (const Pose& p : poses) {
        const double pr = calibrated_norm(p.segment->stats.acc_mean_mps2, o, s, nullptr) - g;
        pose_sum2 += pr * pr;
        max_angle = std::max(max_angle, p.angle_deg);
        for (std::size_t i = p.segment->begin; i < p.segment->end; ++i) {
            const double r = calibrated_norm(samples[i].acc_mps2, o, s, nullptr) - g;
            sum2 += r * r;
            ++used;
        }
    }

    AccelCalibration cal;
    cal.offset_mps2 = o;
    cal.scale = s.asDiagonal();
    cal.gravity_mps2 = g;
    cal.fit.method = "six-position";
    cal.fit.samples = used;
    cal.fit.quality["residual_rms_mps2"] = std::sqrt(sum2 / static_cast<double>(used));
    cal.fit.quality["pose_residual_rms_mps2"] = std::sqrt(pose_sum2 / static_cast<double>(poses.size()));
    cal.fit.quality["poses"] = static_cast<double>(poses.size());
    cal.fit.quality["ignored_poses"] = ignored;
    cal.fit.quality["max_axis_angle_deg"] = max_angle;
    return cal;
}

}  // namespace reckon
