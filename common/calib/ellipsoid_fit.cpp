#include "common/calib/ellipsoid_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>

namespace reckon {
namespace {

constexpr const auto& kOffDiag = kSymmetricOffDiagonal;  // short, for the index arithmetic below

int unknowns(EllipsoidShape shape) { return shape == EllipsoidShape::symmetric ? 9 : 6; }

// Parameters: o (3), then T00, T11, T22, then (symmetric) T01, T02, T12, then (with lever
// matrices) r (3).
Eigen::Matrix3d unpack_t(const Eigen::VectorXd& p, EllipsoidShape shape) {
    Eigen::Matrix3d t = Eigen::Vector3d(p[3], p[4], p[5]).asDiagonal();
    if (shape == EllipsoidShape::symmetric) {
        for (int k = 0; k < 3; ++k) t(kOffDiag[k][0], kOffDiag[k][1]) = t(kOffDiag[k][1], kOffDiag[k][0]) = p[6 + k];
    }
    return t;
}

Eigen::VectorXd pack(const Eigen::Vector3d& o, const Eigen::Matrix3d& t, EllipsoidShape shape, bool with_lever) {
    Eigen::VectorXd p = Eigen::VectorXd::Zero(unknowns(shape) + (with_lever ? 3 : 0));
    p.head<3>() = o;
    p.segment<3>(3) = t.diagonal();
    if (shape == EllipsoidShape::symmetric) {
        for (int k = 0; k < 3; ++k) p[6 + k] = t(kOffDiag[k][0], kOffDiag[k][1]);
    }
    return p;
}

// Residual |T (x - o) - L r| - 1 and its gradient with respect to the parameters (l: nullptr
// without the r term).
double residual(const Eigen::Vector3d& x, const Eigen::Matrix3d* l, const Eigen::VectorXd& p, EllipsoidShape shape,
                Eigen::VectorXd& jac) {
    const Eigen::Matrix3d t = unpack_t(p, shape);
    const Eigen::Vector3d d = x - p.head<3>();
    const int nt = unknowns(shape);
    Eigen::Vector3d u = t * d;
    if (l) u -= *l * p.segment<3>(nt);
    const double n = u.norm();
    jac.head<3>() = -(t.transpose() * u) / n;
    for (int k = 0; k < 3; ++k) jac[3 + k] = u[k] * d[k] / n;
    if (shape == EllipsoidShape::symmetric) {
        for (int k = 0; k < 3; ++k) {
            const int a = kOffDiag[k][0], b = kOffDiag[k][1];
            jac[6 + k] = (u[a] * d[b] + u[b] * d[a]) / n;
        }
    }
    if (l) jac.segment<3>(nt) = -(l->transpose() * u) / n;
    return n - 1.0;
}

Eigen::Matrix3d sqrt_spd(const Eigen::Matrix3d& m) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
    return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace

LinearEllipsoidFit fit_ellipsoid_linear(std::span<const Eigen::Vector3d> points, EllipsoidShape shape) {
    LinearEllipsoidFit out;
    out.unknowns = unknowns(shape);
    const Eigen::Index n = static_cast<Eigen::Index>(points.size());
    if (n == 0) return out;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& v : points) mean += v;
    mean /= static_cast<double>(n);
    double rms = 0.0;
    for (const auto& v : points) rms += (v - mean).squaredNorm();
    rms = std::sqrt(rms / static_cast<double>(n));
    if (!(rms > 0.0) || !std::isfinite(rms)) return out;  // rank 0: the points never changed

    // y^T M y + 2 u^T y = 1, y the centred and scaled point; columns: the diagonal of M, its
    // off-diagonal terms (symmetric only), u.
    const int off = shape == EllipsoidShape::symmetric ? 3 : 0;
    Eigen::MatrixXd d(n, out.unknowns);
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d y = (points[static_cast<std::size_t>(i)] - mean) / rms;
        d(i, 0) = y.x() * y.x();
        d(i, 1) = y.y() * y.y();
        d(i, 2) = y.z() * y.z();
        for (int k = 0; k < off; ++k) d(i, 3 + k) = 2.0 * y[kOffDiag[k][0]] * y[kOffDiag[k][1]];
        for (int k = 0; k < 3; ++k) d(i, 3 + off + k) = 2.0 * y[k];
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(d);
    out.rank = static_cast<int>(qr.rank());
    if (out.rank < out.unknowns) return out;
    const Eigen::VectorXd v = qr.solve(Eigen::VectorXd::Ones(n));
    Eigen::Matrix3d m = Eigen::Vector3d(v[0], v[1], v[2]).asDiagonal();
    for (int k = 0; k < off; ++k) m(kOffDiag[k][0], kOffDiag[k][1]) = m(kOffDiag[k][1], kOffDiag[k][0]) = v[3 + k];
    const Eigen::Vector3d u(v[3 + off], v[4 + off], v[5 + off]);

    // Centre c = -M^-1 u; then (y - c)^T M (y - c) = 1 + c^T M c =: k, and the shape is M / k.
    out.status = LinearEllipsoidFit::Status::not_ellipsoid;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> m_eig(m);
    const Eigen::Vector3d lm = m_eig.eigenvalues();
    if (!(lm.cwiseAbs().minCoeff() > 1e-12 * lm.cwiseAbs().maxCoeff())) return out;
    const Eigen::Vector3d c = -m_eig.eigenvectors() * (m_eig.eigenvectors().transpose() * u).cwiseQuotient(lm);
    const double k = 1.0 + c.dot(m * c);
    const Eigen::Matrix3d e = m / k;
    const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(e, Eigen::EigenvaluesOnly).eigenvalues();
    if (!(lambda[0] > 0.0) || !lambda.allFinite() || !c.allFinite()) return out;
    out.status = LinearEllipsoidFit::Status::ok;
    out.ellipsoid.centre = mean + rms * c;
    out.ellipsoid.shape = e / (rms * rms);
    return out;
}

UnitEllipsoidFit refine_unit_ellipsoid(std::span<const Eigen::Vector3d> points, const Ellipsoid& start,
                                       EllipsoidShape shape, int max_iterations, std::span<const Eigen::Matrix3d> lever,
                                       double lever_prior_weight) {
    const bool with_lever = !lever.empty() && lever.size() == points.size();
    const int nt = unknowns(shape);
    const int np = nt + (with_lever ? 3 : 0);
    Eigen::Matrix3d t0 = sqrt_spd(start.shape);
    if (shape == EllipsoidShape::axis_aligned) t0 = Eigen::Matrix3d(t0.diagonal().asDiagonal());
    Eigen::VectorXd p = pack(start.centre, t0, shape, with_lever);
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(np, np);
    Eigen::VectorXd rhs(np), j(np);
    const double prior = with_lever ? std::max(0.0, lever_prior_weight) : 0.0;
    UnitEllipsoidFit out;
    for (int it = 0; it < max_iterations && !out.converged; ++it) {
        h.setZero();
        rhs.setZero();
        for (std::size_t i = 0; i < points.size(); ++i) {
            const double r = residual(points[i], with_lever ? &lever[i] : nullptr, p, shape, j);
            h.noalias() += j * j.transpose();
            rhs += j * r;
        }
        if (with_lever) {
            h.bottomRightCorner<3, 3>().diagonal().array() += prior;
            rhs.tail<3>() += prior * p.tail<3>();
        }
        const Eigen::VectorXd step = -h.ldlt().solve(rhs);
        if (!step.allFinite()) break;
        p += step;
        out.converged = step.norm() < 1e-12;
    }
    if (!p.allFinite()) out.converged = false;
    // How well o and T are determined: with r, whatever r is (the Schur complement of its block).
    Eigen::MatrixXd h_ot = h.topLeftCorner(nt, nt);
    if (with_lever) {
        const Eigen::Matrix3d h_rr = h.bottomRightCorner<3, 3>();
        const Eigen::MatrixXd h_or = h.topRightCorner(nt, 3);
        h_ot -= h_or * h_rr.ldlt().solve(h_or.transpose());
    }
    const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(h_ot, Eigen::EigenvaluesOnly).eigenvalues();
    out.conditioning = eig[nt - 1] > 0.0 && eig.allFinite() ? std::max(0.0, eig[0]) / eig[nt - 1] : 0.0;
    out.offset = p.head<3>();
    out.t = unpack_t(p, shape);
    if (with_lever) out.lever = p.tail<3>();
    return out;
}

double unit_ellipsoid_residual(const UnitEllipsoidFit& fit, const Eigen::Vector3d& x, const Eigen::Matrix3d& lever) noexcept {
    return (fit.t * (x - fit.offset) - lever * fit.lever).norm() - 1.0;
}

}  // namespace reckon
