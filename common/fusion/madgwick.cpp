#include "common/fusion/madgwick.hpp"

#include "common/fusion/registrations.hpp"

#include "common/fusion/sensor_checks.hpp"
#include "common/math/frames.hpp"
#include "common/math/quaternion.hpp"

#include <cmath>
#include <numbers>

namespace reckon {
// Until the first sample initialises it, the attitude is the ENU identity (heading 0), not the
// NWU one, which would read as a 90 deg heading.
Madgwick::Madgwick(const MadgwickParams& p) noexcept : params_(p), q_(nwu_to_enu().conjugate()) {}

// nwu_to_enu() * q_ written out: r = (c, 0, 0, c) has two zeros the compiler may not drop (0 * x
// is not 0 for a NaN x), and the general product was a tenth of an update's time.
Eigen::Quaterniond Madgwick::orientation() const noexcept {
    constexpr double c = std::numbers::sqrt2 / 2.0;
    return Eigen::Quaterniond(c * (q_.w() - q_.z()), c * (q_.x() - q_.y()), c * (q_.y() + q_.x()),
                              c * (q_.z() + q_.w()));
}

void Madgwick::reset(const Eigen::Quaterniond& q0_body_to_enu) noexcept {
    q_ = (nwu_to_enu().conjugate() * q0_body_to_enu).normalized();
    flags_ = EstimatorFlags{};
    flags_.initialising = false;
}

void Madgwick::initialise_from(const ImuSample& s) noexcept {
    const bool with_mag = params_.use_magnetometer && plausible_magnetometer(s.mag_uT);
    reset(with_mag ? orientation_from_acc_mag(s.acc_mps2, *s.mag_uT) : orientation_from_acc(s.acc_mps2));
}

void Madgwick::update(const ImuSample& s, double dt_s) noexcept {
    flags_.input_rejected = !finite_inertial(s);
    if (flags_.input_rejected) return;
    flags_.acc_ignored = !usable_direction(s.acc_mps2);
    flags_.mag_ignored = !(params_.use_magnetometer && plausible_magnetometer(s.mag_uT));
    if (flags_.initialising) {
        // Without an explicit reset, start from the first accelerometer (and magnetometer)
        // reading instead of from identity: it saves the long convergence of a small gain.
        if (!flags_.acc_ignored) initialise_from(s);
        return;
    }

    const double q0 = q_.w(), q1 = q_.x(), q2 = q_.y(), q3 = q_.z();
    const double gx = s.gyro_rads.x(), gy = s.gyro_rads.y(), gz = s.gyro_rads.z();

    // Rate of change of the quaternion from the gyroscope, q_dot = 0.5 q ⊗ (0, omega) (eq. 12).
    double qd0 = 0.5 * (-q1 * gx - q2 * gy - q3 * gz);
    double qd1 = 0.5 * (q0 * gx + q2 * gz - q3 * gy);
    double qd2 = 0.5 * (q0 * gy - q1 * gz + q3 * gx);
    double qd3 = 0.5 * (q0 * gz + q1 * gy - q2 * gx);

    if (!flags_.acc_ignored) {
        // Scale by one reciprocal square root: divisions are the slow part of this update.
        const Eigen::Vector3d a = s.acc_mps2 * (1.0 / s.acc_mps2.norm());
        // Objective f_g (eq. 25) and its Jacobian J_g (eq. 26) for the earth reference (0, 0, 1).
        const double fg1 = 2.0 * (q1 * q3 - q0 * q2) - a.x();
        const double fg2 = 2.0 * (q0 * q1 + q2 * q3) - a.y();
        const double fg3 = 2.0 * (0.5 - q1 * q1 - q2 * q2) - a.z();
        double s0 = -2.0 * q2 * fg1 + 2.0 * q1 * fg2;
        double s1 = 2.0 * q3 * fg1 + 2.0 * q0 * fg2 - 4.0 * q1 * fg3;
        double s2 = -2.0 * q0 * fg1 + 2.0 * q3 * fg2 - 4.0 * q2 * fg3;
        double s3 = 2.0 * q1 * fg1 + 2.0 * q2 * fg2;

        if (!flags_.mag_ignored) {
            // The field's earth-frame direction h = q ⊗ m ⊗ q* is reduced to b = (|h_xy|, 0, h_z)
            // so that the magnetometer corrects heading only (eqs. 45-46); f_b and J_b are eqs.
            // 29-30. h is rotated from the raw reading and scaled afterwards, so the square roots
            // of |m| and of |h_xy| run side by side instead of one after the other.
            const Eigen::Vector3d& m_raw = *s.mag_uT;
            const double inv_m = 1.0 / std::sqrt(m_raw.squaredNorm());
            // h = R(q) m written out (inlined, and its last row shares the products of f_g).
            const double mx = m_raw.x(), my = m_raw.y(), mz = m_raw.z();
            const double hx = (1.0 - 2.0 * (q2 * q2 + q3 * q3)) * mx + 2.0 * (q1 * q2 - q0 * q3) * my +
                              2.0 * (q1 * q3 + q0 * q2) * mz;
            const double hy = 2.0 * (q1 * q2 + q0 * q3) * mx + (1.0 - 2.0 * (q1 * q1 + q3 * q3)) * my +
                              2.0 * (q2 * q3 - q0 * q1) * mz;
            const double hz = 2.0 * (q1 * q3 - q0 * q2) * mx + 2.0 * (q0 * q1 + q2 * q3) * my +
                              (1.0 - 2.0 * (q1 * q1 + q2 * q2)) * mz;
            const double bx = std::sqrt(hx * hx + hy * hy) * inv_m;  // not std::hypot: 5x slower
            const double bz = hz * inv_m;
            const Eigen::Vector3d m = m_raw * inv_m;
            const double fb1 = 2.0 * bx * (0.5 - q2 * q2 - q3 * q3) + 2.0 * bz * (q1 * q3 - q0 * q2) - m.x();
            const double fb2 = 2.0 * bx * (q1 * q2 - q0 * q3) + 2.0 * bz * (q0 * q1 + q2 * q3) - m.y();
            const double fb3 = 2.0 * bx * (q0 * q2 + q1 * q3) + 2.0 * bz * (0.5 - q1 * q1 - q2 * q2) - m.z();
            s0 += -2.0 * bz * q2 * fb1 + (-2.0 * bx * q3 + 2.0 * bz * q1) * fb2 + 2.0 * bx * q2 * fb3;
            s1 += 2.0 * bz * q3 * fb1 + (2.0 * bx * q2 + 2.0 * bz * q0) * fb2 +
                  (2.0 * bx * q3 - 4.0 * bz * q1) * fb3;
            s2 += (-4.0 * bx * q2 - 2.0 * bz * q0) * fb1 + (2.0 * bx * q1 + 2.0 * bz * q3) * fb2 +
                  (2.0 * bx * q0 - 4.0 * bz * q2) * fb3;
            s3 += (-4.0 * bx * q3 + 2.0 * bz * q1) * fb1 + (-2.0 * bx * q0 + 2.0 * bz * q2) * fb2 +
                  2.0 * bx * q1 * fb3;
        }

        // Normalised gradient step subtracted from the gyro rate (eqs. 33 and 43).
        const double norm = std::sqrt(s0 * s0 + s1 * s1 + s2 * s2 + s3 * s3);
        if (norm > 0.0) {
            const double k = params_.gain_rads / norm;
            qd0 -= k * s0;
            qd1 -= k * s1;
            qd2 -= k * s2;
            qd3 -= k * s3;
        }
    }

    const double dt = (std::isfinite(dt_s) && dt_s > 0.0) ? dt_s : 0.0;
    const double n0 = q0 + qd0 * dt, n1 = q1 + qd1 * dt, n2 = q2 + qd2 * dt, n3 = q3 + qd3 * dt;
    const double norm2 = n0 * n0 + n1 * n1 + n2 * n2 + n3 * n3;
    if (norm2 > 0.0 && std::isfinite(norm2)) {
        // A step at a usual rate leaves |n|^2 = 1 + e with |e| << 1e-3, where the series
        // 1 - e/2 + 3e^2/8 of 1/sqrt(1 + e) is exact to 5e^3/16 < 3e-10 and takes the last square
        // root and division off the critical path (a tenth of the update); the error does not
        // build up, as every step corrects the norm again. Larger steps take the exact path.
        const double e = norm2 - 1.0;
        const double inv = std::abs(e) < 1e-3 ? 1.0 - e * (0.5 - 0.375 * e) : 1.0 / std::sqrt(norm2);
        q_ = Eigen::Quaterniond(n0 * inv, n1 * inv, n2 * inv, n3 * inv);
    }
}

namespace {

constexpr ParamSpec kMadgwickParams[] = {
    {"gain", "rad/s", 0.041, 0.033, 0.0, 10.0, "beta, the gradient-descent step (gyro error it can cancel)"},
};

}  // namespace

EstimatorInfo madgwick_registration() {
    EstimatorInfo info;
    info.name = "madgwick";
    info.citation = "Madgwick, Harrison, Vaidyanathan, ICORR 2011";
    info.recursive = true;
    info.gyro = SensorUse::required;
    info.magnetometer = SensorUse::optional;
    info.params = kMadgwickParams;
    info.make = [](const ParamValues& v, bool use_mag) -> std::unique_ptr<Estimator> {
        return std::make_unique<Madgwick>(MadgwickParams{v.at("gain"), use_mag});
    };
    return info;
}

}  // namespace reckon
