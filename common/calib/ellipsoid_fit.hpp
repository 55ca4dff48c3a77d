#pragma once

#include <Eigen/Core>

#include <span>

namespace reckon {

/// The off-diagonal entries (row, column) of a symmetric 3x3 matrix, in the solver's parameter order.
inline constexpr int kSymmetricOffDiagonal[3][2] = {{0, 1}, {0, 2}, {1, 2}};

/// The ellipsoid solver shared by the magnetometer fit (mag_ellipsoid) and the accelerometer
/// fits (accel_ellipsoid on still poses, accel_dance on a figure-eight).

/// Which quadrics a fit may give: any orientation of the axes (symmetric shape, 9 unknowns) or
/// axes along the sensor's (diagonal shape, 6 unknowns: offsets and a scale per axis).
enum class EllipsoidShape { symmetric, axis_aligned };

/// The points x with (x - centre)^T shape (x - centre) = 1; shape symmetric positive definite.
struct Ellipsoid {
    Eigen::Vector3d centre{0, 0, 0};
    Eigen::Matrix3d shape = Eigen::Matrix3d::Identity();
};

struct LinearEllipsoidFit {
    enum class Status {
        ok,
        undetermined,   ///< the points do not determine a quadric (rank < unknowns; 0: no spread at all)
        not_ellipsoid,  ///< the quadric they determine is not an ellipsoid (shape not positive definite)
    };
    Status status = Status::undetermined;
    int rank = 0;     ///< of the design matrix; 9 (symmetric) or 6 (axis_aligned) when determined
    int unknowns = 9;
    Ellipsoid ellipsoid;  ///< valid when status == ok
};

/// The general quadric y^T M y + 2 u^T y = 1 (or with M diagonal) by linear least squares
/// (column-pivoting QR) on the points centred on their mean and scaled to unit RMS radius, so
/// that the constant term stays away from 0 (the origin is inside) and the columns are of
/// similar size; the result in the points' own units. A start for refine_unit_ellipsoid(), and
/// the whole magnetometer fit (the algebraic residual is fine where the field is the only
/// signal).
LinearEllipsoidFit fit_ellipsoid_linear(std::span<const Eigen::Vector3d> points,
                                        EllipsoidShape shape = EllipsoidShape::symmetric);

/// The geometric fit |T (x - o) - L r| = 1 (T symmetric, or diagonal for axis_aligned; the
/// L r term only when the points come with their matrices L, see refine_unit_ellipsoid()).
struct UnitEllipsoidFit {
    bool converged = false;
    Eigen::Vector3d offset{0, 0, 0};            ///< o, in the points' units
    Eigen::Matrix3d t = Eigen::Matrix3d::Identity();
    Eigen::Vector3d lever{0, 0, 0};             ///< r (zero without matrices)
    /// Reciprocal condition number of the Gauss-Newton normal matrix of o and T at the solution
    /// (offsets in the points' units, T dimensionless; with r, its Schur complement, i.e. how
    /// well o and T are determined whatever r is): near 0 when the points leave a direction of
    /// the parameters undetermined (all of them on one side, say).
    double conditioning = 0.0;
};

/// Gauss-Newton on the geometric residuals |T (x_i - o) - L_i r| - 1 from `start` (T0 =
/// shape^(1/2), r0 = 0), until a step is below 1e-12 or after `max_iterations`. Points in units
/// of the radius (an accelerometer's readings divided by g). `lever` empty: no r term (3 fewer
/// unknowns); otherwise one matrix per point (an accelerometer turning about a point -r from it
/// reads T^-1 ([dw/dt]x + [w]x [w]x) r more: L_i is that matrix over g, r in metres). A faint
/// prior holds r near zero where the points cannot determine it (a still recording):
/// lever_prior_weight is added to the normal matrix's r block (1e-6: a residual noise of 1e-3
/// per point against r of 1 m).
UnitEllipsoidFit refine_unit_ellipsoid(std::span<const Eigen::Vector3d> points, const Ellipsoid& start,
                                       EllipsoidShape shape = EllipsoidShape::symmetric, int max_iterations = 50,
                                       std::span<const Eigen::Matrix3d> lever = {}, double lever_prior_weight = 1e-6);

/// The residual |T (x - o) - L r| - 1 of one point (L = 0 without).
double unit_ellipsoid_residual(const UnitEllipsoidFit& fit, const Eigen::Vector3d& x,
                               const Eigen::Matrix3d& lever = Eigen::Matrix3d::Zero()) noexcept;

}  // namespace reckon
