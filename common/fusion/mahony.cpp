#include "common/fusion/mahony.hpp"

#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/sensor_checks.hpp"
#include "common/math/quaternion.hpp"

#include <cmath>
#include <memory>

namespace reckon {

Mahony::Mahony(const MahonyParams& p) noexcept : params_(p) {}

Eigen::Quaterniond Mahony::orientation() const noexcept { return Eigen::Quaterniond(q_[0], q_[1], q_[2], q_[3]); }

void Mahony::reset(const Eigen::Quaterniond& q0_body_to_enu) noexcept {
    const Eigen::Quaterniond q = q0_body_to_enu.normalized();
    q_[0] = q.w(), q_[1] = q.x(), q_[2] = q.y(), q_[3] = q.z();
    b_[0] = b_[1] = b_[2] = 0.0;
    flags_ = EstimatorFlags{};
    flags_.initialising = false;
}

void Mahony::initialise_from(const ImuSample& s) noexcept {
    const bool with_mag = params_.use_magnetometer && plausible_magnetometer(s.mag_uT);
    reset(with_mag ? orientation_from_acc_mag(s.acc_mps2, *s.mag_uT) : orientation_from_acc(s.acc_mps2));
}

void Mahony::update(const ImuSample& s, double dt_s) noexcept {
    flags_.input_rejected = !finite_inertial(s);
    if (flags_.input_rejected) return;
    flags_.acc_ignored = !usable_direction(s.acc_mps2);
    flags_.mag_ignored = !(params_.use_magnetometer && plausible_magnetometer(s.mag_uT));
    if (flags_.initialising) {
        // Start from the first accelerometer (and magnetometer) reading rather than identity:
        // the filter would get there, but only after a transient of several 1/k_P.
        if (!flags_.acc_ignored) initialise_from(s);
        return;
    }
    const double dt = (std::isfinite(dt_s) && dt_s > 0.0) ? dt_s : 0.0;
    const double w = q_[0], x = q_[1], y = q_[2], z = q_[3];

    // Rows of R(q̂) (body -> ENU); R^T e_i is row i, read in body axes.
    const double r00 = 1.0 - 2.0 * (y * y + z * z), r01 = 2.0 * (x * y - w * z), r02 = 2.0 * (x * z + w * y);
    const double r10 = 2.0 * (x * y + w * z), r11 = 1.0 - 2.0 * (x * x + z * z), r12 = 2.0 * (y * z - w * x);
    const double r20 = 2.0 * (x * z - w * y), r21 = 2.0 * (y * z + w * x), r22 = 1.0 - 2.0 * (x * x + y * y);

    // ω_mes = Σ k_i v_i × v̂_i (eqs. 32c and 48a) with k_1 = k_2 = 1: measured directions v_i
    // against the directions v̂_i = R̂^T v0_i the current estimate predicts.
    double ex = 0.0, ey = 0.0, ez = 0.0;
    if (!flags_.acc_ignored) {
        const double an = 1.0 / s.acc_mps2.norm();
        const double ax = s.acc_mps2.x() * an, ay = s.acc_mps2.y() * an, az = s.acc_mps2.z() * an;
        // v0 = up (0, 0, 1): a level sensor at rest measures +g on z (specific force).
        ex += ay * r22 - az * r21;
        ey += az * r20 - ax * r22;
        ez += ax * r21 - ay * r20;
        if (!flags_.mag_ignored) {
            const double mn = 1.0 / s.mag_uT->norm();
            const double mx = s.mag_uT->x() * mn, my = s.mag_uT->y() * mn, mz = s.mag_uT->z() * mn;
            // h = R̂ m in ENU; its horizontal part defines north, so v0_m = (0, |h_EN|, h_U): the
            // field corrects heading and takes its dip from the data.
            const double hx = r00 * mx + r01 * my + r02 * mz;
            const double hy = r10 * mx + r11 * my + r12 * mz;
            const double hz = r20 * mx + r21 * my + r22 * mz;
            const double bn = std::sqrt(hx * hx + hy * hy);
            // v̂_m = R̂^T (0, bn, hz); unit because R̂ is a rotation and |m| = 1.
            const double vx = bn * r10 + hz * r20, vy = bn * r11 + hz * r21, vz = bn * r12 + hz * r22;
            ex += my * vz - mz * vy;
            ey += mz * vx - mx * vz;
            ez += mx * vy - my * vx;
        }
    }

    // Bias dynamics ḃ̂ = -k_I ω_mes (eqs. 32b and 48c), integrated over the step.
    const double ki_dt = learn_bias_ ? params_.ki_rads2 * dt : 0.0;
    b_[0] -= ki_dt * ex;
    b_[1] -= ki_dt * ey;
    b_[2] -= ki_dt * ez;

    // Corrected rate Ω = Ω_y - b̂ + k_P ω_mes and q̂̇ = ½ q̂ ⊗ (0, Ω) (eqs. 32a and 48b), one
    // Euler step then renormalisation, as in the article's discrete implementation.
    const double gx = s.gyro_rads.x() - b_[0] + params_.kp_rads * ex;
    const double gy = s.gyro_rads.y() - b_[1] + params_.kp_rads * ey;
    const double gz = s.gyro_rads.z() - b_[2] + params_.kp_rads * ez;
    const double h = 0.5 * dt;
    const double nw = w + h * (-x * gx - y * gy - z * gz);
    const double nx = x + h * (w * gx + y * gz - z * gy);
    const double ny = y + h * (w * gy - x * gz + z * gx);
    const double nz = z + h * (w * gz + x * gy - y * gx);
    const double n2 = nw * nw + nx * nx + ny * ny + nz * nz;
    if (!(n2 > 0.0 && std::isfinite(n2))) return;
    const double inv = 1.0 / std::sqrt(n2);
    q_[0] = nw * inv, q_[1] = nx * inv, q_[2] = ny * inv, q_[3] = nz * inv;
}

namespace {

constexpr ParamSpec kMahonyParams[] = {
    {"k_p", "rad/s", 1.0, 1.0, 0.0, 100.0, "k_P, proportional gain on the direction error"},
    {"k_i", "rad/s^2", 0.3, 0.3, 0.0, 100.0, "k_I, integral gain of the gyro-bias estimate"},
};

}  // namespace

EstimatorInfo mahony_registration() {
    EstimatorInfo info;
    info.name = "mahony";
    info.citation = "Mahony, Hamel, Pflimlin, IEEE TAC 2008";
    info.recursive = true;
    info.gyro = SensorUse::required;
    info.magnetometer = SensorUse::optional;
    info.params = kMahonyParams;
    info.make = [](const ParamValues& v, bool use_mag) -> std::unique_ptr<Estimator> {
        return std::make_unique<Mahony>(MahonyParams{v.at("k_p"), v.at("k_i"), use_mag});
    };
    return info;
}

}  // namespace reckon
