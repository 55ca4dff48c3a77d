#include "common/fusion/ekf.hpp"

#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/sensor_checks.hpp"
#include "common/math/quaternion.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

namespace reckon {
namespace {

// gcc -O2 keeps these 3- and 4-trip loops rolled (the triangular ones with their index
// arithmetic); fully unrolled, the MARG update takes about 160 ns instead of 260 ns. The
// arithmetic and its order are unchanged, so are the results. clang unrolls these loops itself
// and warns (an error under -Werror) where a requested unroll of a triangular loop fails.
#if defined(__clang__)
#define RECKON_UNROLL
#else
#define RECKON_UNROLL _Pragma("GCC unroll 4")
#endif

// h(q) = R(q)^T v and its Jacobian ∂h/∂q (ahrs docs, "Correction step": the rows of H for one
// reference vector), for the body->world quaternion q = (w, x, y, z) and a reference with no
// east component (v = (0, v_y, v_z): both up and the magnetic reference in ENU), which drops a
// third of the general form's products.
inline void predict_measurement(const double q[4], double vy, double vz, double h[3], double jac[3][4]) noexcept {
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    h[0] = 2.0 * (vy * (w * z + x * y) + vz * (x * z - w * y));
    h[1] = 2.0 * (vy * (0.5 - x * x - z * z) + vz * (w * x + y * z));
    h[2] = 2.0 * (vy * (y * z - w * x) + vz * (0.5 - x * x - y * y));
    jac[0][0] = 2.0 * (vy * z - vz * y);
    jac[0][1] = 2.0 * (vy * y + vz * z);
    jac[0][2] = 2.0 * (vy * x - vz * w);
    jac[0][3] = 2.0 * (vy * w + vz * x);
    jac[1][0] = 2.0 * (vz * x);
    jac[1][1] = 2.0 * (-2.0 * vy * x + vz * w);
    jac[1][2] = 2.0 * (vz * z);
    jac[1][3] = 2.0 * (-2.0 * vy * z + vz * y);
    jac[2][0] = 2.0 * (-vy * x);
    jac[2][1] = 2.0 * (-vy * w - 2.0 * vz * x);
    jac[2][2] = 2.0 * (vy * z - 2.0 * vz * y);
    jac[2][3] = 2.0 * (vy * y);
}

// The matrix of v -> v ⊗ r (right multiplication by the quaternion r).
inline void right_multiplication(const double r[4], double m[4][4]) noexcept {
    m[0][0] = r[0], m[0][1] = -r[1], m[0][2] = -r[2], m[0][3] = -r[3];
    m[1][0] = r[1], m[1][1] = r[0], m[1][2] = r[3], m[1][3] = -r[2];
    m[2][0] = r[2], m[2][1] = -r[3], m[2][2] = r[0], m[2][3] = r[1];
    m[3][0] = r[3], m[3][1] = r[2], m[3][2] = -r[1], m[3][3] = r[0];
}

// P <- M P M^T, using and keeping the symmetry of P.
inline void sandwich(const double m[4][4], double p[4][4]) noexcept {
    double mp[4][4];
    RECKON_UNROLL
    for (int i = 0; i < 4; ++i) {
        RECKON_UNROLL
        for (int j = 0; j < 4; ++j) {
            mp[i][j] = m[i][0] * p[0][j] + m[i][1] * p[1][j] + m[i][2] * p[2][j] + m[i][3] * p[3][j];
        }
    }
    RECKON_UNROLL
    for (int i = 0; i < 4; ++i) {
        RECKON_UNROLL
        for (int j = i; j < 4; ++j) {
            const double v = mp[i][0] * m[j][0] + mp[i][1] * m[j][1] + mp[i][2] * m[j][2] + mp[i][3] * m[j][3];
            p[i][j] = v;
            p[j][i] = v;
        }
    }
}

}  // namespace

Ekf::Ekf(const EkfParams& p) noexcept : params_(p) {}

Eigen::Quaterniond Ekf::orientation() const noexcept { return Eigen::Quaterniond(q_[0], q_[1], q_[2], q_[3]); }

Eigen::Matrix4d Ekf::covariance() const noexcept {
    double p[4][4], t[4][4];
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) p[i][j] = p_[i][j];
    }
    right_multiplication(pending_, t);
    sandwich(t, p);
    Eigen::Matrix4d out;
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) out(i, j) = p[i][j];
    }
    return out;
}

void Ekf::reset(const Eigen::Quaterniond& q0_body_to_enu) noexcept {
    const Eigen::Quaterniond q = q0_body_to_enu.normalized();
    q_[0] = q.w(), q_[1] = q.x(), q_[2] = q.y(), q_[3] = q.z();
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) p_[i][j] = i == j ? 1.0 : 0.0;  // P0 = I, the library's
        pending_[i] = i == 0 ? 1.0 : 0.0;
    }
    transport_pending_ = false;
    flags_ = EstimatorFlags{};
    flags_.initialising = false;
}

void Ekf::initialise_from(const ImuSample& s) noexcept {
    const bool with_mag = params_.use_magnetometer && plausible_magnetometer(s.mag_uT);
    reset(with_mag ? orientation_from_acc_mag(s.acc_mps2, *s.mag_uT) : orientation_from_acc(s.acc_mps2));
}

void Ekf::update(const ImuSample& s, double dt_s) noexcept {
    flags_.input_rejected = !finite_inertial(s);
    if (flags_.input_rejected) return;
    flags_.acc_ignored = !usable_direction(s.acc_mps2);
    flags_.mag_ignored = !(params_.use_magnetometer && plausible_magnetometer(s.mag_uT));
    if (flags_.initialising) {
        if (!flags_.acc_ignored) initialise_from(s);
        return;
    }

    double prior_norm2 = 1.0;  // |q̂⁻|², left unnormalised by the prediction when a correction follows
    if (std::isfinite(dt_s) && dt_s > 0.0) {
        // Prediction: q̂⁻ = F q, F = I + (Δt/2) Ω(ω) (first-order discretisation of
        // q̇ = ½ q ⊗ ω, "Prediction step"). F is right multiplication by (1, ω Δt/2), and it
        // is its own Jacobian.
        const double h = 0.5 * dt_s;
        const double ox = h * s.gyro_rads.x(), oy = h * s.gyro_rads.y(), oz = h * s.gyro_rads.z();
        double f[4][4];
        const double o[4] = {1.0, ox, oy, oz};
        right_multiplication(o, f);
        // The covariance also takes the pending transport: R(o) R(δ) = R(δ ⊗ o).
        const double* d = pending_;
        const double c_rot[4] = {d[0] - d[1] * ox - d[2] * oy - d[3] * oz, d[0] * ox + d[1] + d[2] * oz - d[3] * oy,
                                 d[0] * oy - d[1] * oz + d[2] + d[3] * ox, d[0] * oz + d[1] * oy - d[2] * ox + d[3]};
        double fp[4][4];
        right_multiplication(c_rot, fp);
        pending_[0] = 1.0, pending_[1] = pending_[2] = pending_[3] = 0.0;
        transport_pending_ = false;
        // Process noise from the gyro noise through W = ∂f/∂ω = (Δt/2) Ξ(q):
        // Q = W σ_ω² W^T (Sabatini 2006), and Ξ Ξ^T = I - q q^T for a unit q (the columns of Ξ
        // are the body-axis perturbations q ⊗ e_i). The library has an extra factor Δt/2 here,
        // which makes its filter trust the gyro 200x more than its own σ_ω says at 100 Hz.
        const double c = h * h * params_.var_gyro_rads2;
        const double q_prev[4] = {q_[0], q_[1], q_[2], q_[3]};
        sandwich(fp, p_);
        RECKON_UNROLL
        for (int i = 0; i < 4; ++i) {
            RECKON_UNROLL
            for (int j = 0; j < 4; ++j) p_[i][j] += c * ((i == j ? 1.0 : 0.0) - q_prev[i] * q_prev[j]);
        }
        double n2 = 0.0;
        RECKON_UNROLL
        for (int i = 0; i < 4; ++i) {
            q_[i] = f[i][0] * q_prev[0] + f[i][1] * q_prev[1] + f[i][2] * q_prev[2] + f[i][3] * q_prev[3];
            n2 += q_[i] * q_[i];
        }
        // |F q|² = 1 + |ω Δt/2|²: renormalise here only when no correction (which ends with
        // its own normalisation) follows; the measurement model is insensitive to a norm
        // error of that order.
        if (flags_.acc_ignored) {
            const double inv = 1.0 / std::sqrt(n2);
            for (double& v : q_) v *= inv;
        } else {
            prior_norm2 = n2;
        }
    }
    if (transport_pending_) {
        // No prediction to fold the last transport into: apply it now.
        double t[4][4];
        right_multiplication(pending_, t);
        sandwich(t, p_);
        pending_[0] = 1.0, pending_[1] = pending_[2] = pending_[3] = 0.0;
        transport_pending_ = false;
    }
    if (flags_.acc_ignored) return;

    // Correction with z = [a/|a|; m/|m|] against h(q̂⁻) = [R^T a_ref; R^T m_ref].
    double z_meas[6], h_pred[6], jac[6][4], var[6];
    int rows = 3;
    // Unit vectors by one reciprocal square root and three products (Eigen's normalized()
    // divides each component: three divisions where one suffices).
    const Eigen::Vector3d a = s.acc_mps2 * (1.0 / std::sqrt(s.acc_mps2.squaredNorm()));
    // a_ref = up (0, 0, 1): what a specific-force accelerometer reads at rest.
    predict_measurement(q_, 0.0, 1.0, h_pred, jac);
    RECKON_UNROLL
    for (int i = 0; i < 3; ++i) z_meas[i] = a[i], var[i] = params_.var_acc;
    if (!flags_.mag_ignored) {
        const Eigen::Vector3d m = *s.mag_uT * (1.0 / std::sqrt(s.mag_uT->squaredNorm()));
        double sin_dip;
        if (params_.dip_from_data) {
            // The angle between the specific force (up) and the field is 90 deg + I.
            sin_dip = std::clamp(-a.dot(m), -1.0, 1.0);
        } else {
            sin_dip = std::sin(params_.magnetic_dip_deg * std::numbers::pi / 180.0);
        }
        // m_ref = (0, cos I, -sin I): north on +y, dipping below the horizon by I.
        predict_measurement(q_, std::sqrt(1.0 - sin_dip * sin_dip), -sin_dip, h_pred + 3, jac + 3);
        RECKON_UNROLL
        for (int i = 0; i < 3; ++i) z_meas[3 + i] = m[i], var[3 + i] = params_.var_mag;
        rows = 6;
    }

    // K = P H^T (H P H^T + R)^-1, x = x⁻ + K v, P = (I - K H) P ("Correction step"). The
    // accelerometer and magnetometer blocks are independent (R is diagonal), so they are applied
    // one after the other, each with a 3x3 innovation covariance inverted by its adjugate: the
    // same result as the 6x6 batch update (the second block's innovation is taken at the
    // state the first has corrected, linearised at the prediction) without a 6x6 inverse.
    double dx[4] = {0.0, 0.0, 0.0, 0.0};
    RECKON_UNROLL
    for (int b = 0; b < rows; b += 3) {
        const double(*hb)[4] = jac + b;
        double pht[4][3];  // P H^T
        RECKON_UNROLL
        for (int i = 0; i < 4; ++i) {
            RECKON_UNROLL
            for (int j = 0; j < 3; ++j) {
                pht[i][j] = p_[i][0] * hb[j][0] + p_[i][1] * hb[j][1] + p_[i][2] * hb[j][2] + p_[i][3] * hb[j][3];
            }
        }
        double sm[3][3];  // S = H P H^T + R
        RECKON_UNROLL
        for (int i = 0; i < 3; ++i) {
            RECKON_UNROLL
            for (int j = i; j < 3; ++j) {
                sm[i][j] = hb[i][0] * pht[0][j] + hb[i][1] * pht[1][j] + hb[i][2] * pht[2][j] + hb[i][3] * pht[3][j];
            }
            sm[i][i] += var[b + i];
        }
        const double c00 = sm[1][1] * sm[2][2] - sm[1][2] * sm[1][2];
        const double c01 = sm[0][2] * sm[1][2] - sm[0][1] * sm[2][2];
        const double c02 = sm[0][1] * sm[1][2] - sm[0][2] * sm[1][1];
        const double c11 = sm[0][0] * sm[2][2] - sm[0][2] * sm[0][2];
        const double c12 = sm[0][1] * sm[0][2] - sm[0][0] * sm[1][2];
        const double c22 = sm[0][0] * sm[1][1] - sm[0][1] * sm[0][1];
        const double det = sm[0][0] * c00 + sm[0][1] * c01 + sm[0][2] * c02;
        if (!(det > 0.0 && std::isfinite(det))) continue;
        const double inv_det = 1.0 / det;
        const double si[3][3] = {{c00 * inv_det, c01 * inv_det, c02 * inv_det},
                                 {c01 * inv_det, c11 * inv_det, c12 * inv_det},
                                 {c02 * inv_det, c12 * inv_det, c22 * inv_det}};
        double v[3];  // innovation z - h(x⁻) - H dx
        RECKON_UNROLL
        for (int j = 0; j < 3; ++j) {
            v[j] = z_meas[b + j] - h_pred[b + j] - (hb[j][0] * dx[0] + hb[j][1] * dx[1] + hb[j][2] * dx[2] + hb[j][3] * dx[3]);
        }
        double k[4][3];  // K = P H^T S^-1
        RECKON_UNROLL
        for (int i = 0; i < 4; ++i) {
            RECKON_UNROLL
            for (int j = 0; j < 3; ++j) k[i][j] = pht[i][0] * si[0][j] + pht[i][1] * si[1][j] + pht[i][2] * si[2][j];
            dx[i] += k[i][0] * v[0] + k[i][1] * v[1] + k[i][2] * v[2];
        }
        // P - K (P H^T)^T = P - K S K^T, symmetric: compute one triangle and mirror it.
        RECKON_UNROLL
        for (int i = 0; i < 4; ++i) {
            RECKON_UNROLL
            for (int j = i; j < 4; ++j) {
                const double v_ij = p_[i][j] - (k[i][0] * pht[j][0] + k[i][1] * pht[j][1] + k[i][2] * pht[j][2]);
                p_[i][j] = v_ij;
                p_[j][i] = v_ij;
            }
        }
    }

    // The additive update leaves the unit sphere; normalising is the library's (and Sabatini's)
    // "brute-force" projection back onto it.
    double q_new[4];
    double n2 = 0.0;
    RECKON_UNROLL
    for (int i = 0; i < 4; ++i) q_new[i] = q_[i] + dx[i], n2 += q_new[i] * q_new[i];
    if (!(n2 > 0.0 && std::isfinite(n2))) return;
    const double inv = 1.0 / std::sqrt(n2);
    for (double& v : q_new) v *= inv;
    // Carry P to the new estimate. P describes world-frame perturbations e ⊗ q of the estimate;
    // after the correction δ = q_old* ⊗ q_new they must read e ⊗ q_new, which is right
    // multiplication by δ, as the prediction F does for the gyro step. Without it the large,
    // unobservable heading variance of the IMU variant (P0 = I) is left pointing partly along
    // tilt at the new estimate, and tilt innovations start turning the heading (a 47 deg RMS
    // heading error on the reference sequence instead of the gyro's own 18 deg).
    // δ must be unit or the transport would scale P: divide by |q̂⁻| = √(1 + ε), ε ~ 1e-5,
    // with the first-order 1/√(1 + ε) ≈ 1 - ε/2 (error ~ε², far below rounding of P).
    const double* qo = q_;
    const double sd = 1.5 - 0.5 * prior_norm2;
    const double delta[4] = {
        sd * (qo[0] * q_new[0] + qo[1] * q_new[1] + qo[2] * q_new[2] + qo[3] * q_new[3]),
        sd * (qo[0] * q_new[1] - qo[1] * q_new[0] - qo[2] * q_new[3] + qo[3] * q_new[2]),
        sd * (qo[0] * q_new[2] + qo[1] * q_new[3] - qo[2] * q_new[0] - qo[3] * q_new[1]),
        sd * (qo[0] * q_new[3] - qo[1] * q_new[2] + qo[2] * q_new[1] - qo[3] * q_new[0]),
    };
    RECKON_UNROLL
    for (int i = 0; i < 4; ++i) pending_[i] = delta[i], q_[i] = q_new[i];
    transport_pending_ = true;
}

namespace {

constexpr ParamSpec kEkfParams[] = {
    {"var_gyro", "(rad/s)^2", 0.09, 0.09, 1e-12, 100.0, "gyro noise variance (process noise)"},
    {"var_acc", "1", 0.25, 0.25, 1e-12, 100.0, "variance of the normalised accelerometer"},
    {"var_mag", "1", 0.64, 0.64, 1e-12, 100.0, "variance of the normalised magnetometer"},
    {"dip_from_data", "1", 1.0, 1.0, 0.0, 1.0, "1: magnetic dip from each sample's acc/mag angle; 0: use magnetic_dip"},
    {"magnetic_dip", "deg", 0.0, 0.0, -90.0, 90.0, "magnetic dip (inclination, positive down) when dip_from_data = 0"},
};

}  // namespace

EstimatorInfo ekf_registration() {
    EstimatorInfo info;
    info.name = "ekf";
    info.citation = "Sabatini, IEEE TBME 2006 (quaternion EKF), ahrs EKF formulation";
    info.recursive = true;
    info.gyro = SensorUse::required;
    info.magnetometer = SensorUse::optional;
    info.params = kEkfParams;
    info.make = [](const ParamValues& v, bool use_mag) -> std::unique_ptr<Estimator> {
        EkfParams p;
        p.var_gyro_rads2 = v.at("var_gyro");
        p.var_acc = v.at("var_acc");
        p.var_mag = v.at("var_mag");
        p.dip_from_data = v.at("dip_from_data") >= 0.5;
        p.magnetic_dip_deg = v.at("magnetic_dip");
        p.use_magnetometer = use_mag;
        return std::make_unique<Ekf>(p);
    };
    return info;
}

#undef RECKON_UNROLL

}  // namespace reckon
