#include "common/calib/accel_ellipsoid.hpp"

#include "common/calib/calibration_error.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace reckon {
namespace {

using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;

// Parameters: o (3, in units of g), then T00, T11, T22, T01, T02, T12 (T symmetric).
constexpr int kOffDiag[3][2] = {{0, 1}, {0, 2}, {1, 2}};

Eigen::Matrix3d unpack_t(const Vector9d& p) {
    Eigen::Matrix3d t;
    t << p[3], p[6], p[7], p[6], p[4], p[8], p[7], p[8], p[5];
    return t;
}

Vector9d pack(const Eigen::Vector3d& o, const Eigen::Matrix3d& t) {
    Vector9d p;
    p << o, t(0, 0), t(1, 1), t(2, 2), t(0, 1), t(0, 2), t(1, 2);
    return p;
}

// Residual |T (x - o)| - 1 of a reading x in units of g, and its gradient.
double residual(const Eigen::Vector3d& x, const Vector9d& p, Vector9d* jac) {
    const Eigen::Matrix3d t = unpack_t(p);
    const Eigen::Vector3d d = x - p.head<3>();
    const Eigen::Vector3d u = t * d;
    const double n = u.norm();
    if (jac) {
        jac->head<3>() = -(t.transpose() * u) / n;
        for (int k = 0; k < 3; ++k) (*jac)[3 + k] = u[k] * d[k] / n;
        for (int k = 0; k < 3; ++k) {
            const int a = kOffDiag[k][0], b = kOffDiag[k][1];
            (*jac)[6 + k] = (u[a] * d[b] + u[b] * d[a]) / n;
        }
    }
    return n - 1.0;
}

Eigen::Matrix3d sqrt_spd(const Eigen::Matrix3d& m) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
    return es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
}

template <class... Args>
std::string format(const char* fmt, Args... args) {
    char text[300];
    std::snprintf(text, sizeof text, fmt, args...);
    return text;
}

}  // namespace

AccelCalibration calibrate_accel_ellipsoid(std::span<const ImuSample> samples, const AccelEllipsoidParams& params) {
    const std::vector<StillSegment> segments = find_still_segments(samples, params.still);
    const std::string how = format("hold the sensor still for %.0f s in each of %d or more orientations spread over "
                                   "every direction (each axis up and down, and tilted between: the edges and corners "
                                   "of a cube), and redo",
                                   params.still.min_duration_s + params.still.window_s, params.min_orientations);
    if (segments.empty()) {
        throw CalibrationRefused(format("no still period of %.1f s or more found: ", params.still.min_duration_s) + how);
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
        throw CalibrationRefused(format("only %d distinct still orientation%s found (%zu still period%s), need %d: ", orientations,
                                        orientations == 1 ? "" : "s", segments.size(), segments.size() == 1 ? "" : "s",
                                        params.min_orientations) +
                                 how);
    }

    std::vector<Eigen::Vector3d> x;  // pose means in units of g
    x.reserve(segments.size());
    for (const StillSegment& seg : segments) x.push_back(seg.stats.acc_mean_mps2 / g);

    // Start: the quadric A x^2 + B y^2 + C z^2 + 2D xy + 2E xz + 2F yz + 2G x + 2H y + 2I z = 1.
    Eigen::MatrixXd design(static_cast<Eigen::Index>(x.size()), 9);
    for (std::size_t i = 0; i < x.size(); ++i) {
        const Eigen::Vector3d& v = x[i];
        design.row(static_cast<Eigen::Index>(i)) << v.x() * v.x(), v.y() * v.y(), v.z() * v.z(), 2 * v.x() * v.y(),
            2 * v.x() * v.z(), 2 * v.y() * v.z(), 2 * v.x(), 2 * v.y(), 2 * v.z();
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
    if (qr.rank() < 9) {
        throw CalibrationRefused("the still orientations do not determine an ellipsoid (too alike, or all on one "
                                 "side): " + how);
    }
    const Eigen::VectorXd q = qr.solve(Eigen::VectorXd::Ones(design.rows()));
    Eigen::Matrix3d m;
    m << q[0], q[3], q[4], q[3], q[1], q[5], q[4], q[5], q[2];
    const Eigen::Vector3d b(q[6], q[7], q[8]);
    const Eigen::Vector3d o0 = -m.inverse() * b;
    const double k = 1.0 + o0.dot(m * o0);
    const Eigen::Matrix3d shape = m / k;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> shape_eig(shape);
    if (!(k > 0.0) || !o0.allFinite() || !(shape_eig.eigenvalues().minCoeff() > 0.0)) {
        throw CalibrationRefused("the still readings lie on no ellipsoid (the poses disagree: moved or knocked?): " + how);
    }

    // Gauss-Newton on the geometric residuals.
    Vector9d p = pack(o0, sqrt_spd(shape));
    bool converged = false;
    Matrix9d h = Matrix9d::Zero();
    for (int it = 0; it < params.max_iterations && !converged; ++it) {
        h.setZero();
        Vector9d rhs = Vector9d::Zero();
        for (const Eigen::Vector3d& v : x) {
            Vector9d j;
            const double r = residual(v, p, &j);
            h += j * j.transpose();
            rhs += j * r;
        }
        const Vector9d step = -h.ldlt().solve(rhs);
        if (!step.allFinite()) break;
        p += step;
        converged = step.norm() < 1e-12;
    }
    if (!converged || !p.allFinite()) {
        throw CalibrationRefused("the ellipsoid fit did not converge: the poses disagree; " + how);
    }
    Eigen::SelfAdjointEigenSolver<Matrix9d> h_eig(h);
    const double conditioning = h_eig.eigenvalues().minCoeff() / h_eig.eigenvalues().maxCoeff();
    if (!(conditioning >= params.min_conditioning)) {
        throw CalibrationRefused(format("the still orientations leave the fit undetermined (conditioning %.2g < %.2g: "
                                        "too alike, or all on one side): ",
                                        conditioning, params.min_conditioning) +
                                 how);
    }

    const Eigen::Vector3d o = p.head<3>() * g;
    const Eigen::Matrix3d t = unpack_t(p);
    const Eigen::Matrix3d scale = t.inverse();

    double pose_sum2 = 0.0, max_pose = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double r = std::abs(residual(x[i], p, nullptr)) * g;
        pose_sum2 += r * r;
        if (r > max_pose) max_pose = r;
        if (r > params.max_pose_residual_mps2) {
            throw CalibrationRefused(format("the still pose at %.1f-%.1f s is %.3f m/s^2 off the others' ellipsoid (more "
                                            "than %.3f: it moved or was knocked): ",
                                            segments[i].start_s, segments[i].end_s, r, params.max_pose_residual_mps2) +
                                     how);
        }
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> scale_eig(scale);
    const double smin = scale_eig.eigenvalues().minCoeff(), smax = scale_eig.eigenvalues().maxCoeff();
    if (!(smin >= params.min_scale && smax <= params.max_scale)) {
        throw CalibrationRefused(format("the ellipsoid fit gave an implausible scale %.3f (outside %.2f..%.2f): ",
                                        smin < params.min_scale ? smin : smax, params.min_scale, params.max_scale) +
                                 how);
    }
    double cross = 0.0;
    for (const auto& ab : kOffDiag) cross = std::max(cross, std::abs(scale(ab[0], ab[1])));
    if (!(cross <= params.max_cross_axis)) {
        throw CalibrationRefused(format("the ellipsoid fit gave an implausible cross-axis term %.3f (more than %.2f): ",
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
