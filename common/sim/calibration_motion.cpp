#include "common/sim/calibration_motion.hpp"

#include "common/sim/raised_cosine.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>

namespace reckon::sim {
namespace {

// The paths' raised-cosine progress (as GroundPath's turns), held at its ends outside [0, 1].
Progress clamped_progress(double tau) { return raised_cosine_progress(std::clamp(tau, 0.0, 1.0)); }

// Integral of s over [0, tau]: tau^2 / 2 + (cos(2 pi tau) - 1) / (2 pi)^2.
double progress_integral(double tau) {
    tau = std::clamp(tau, 0.0, 1.0);
    return 0.5 * tau * tau + (std::cos(kTwoPi * tau) - 1.0) / (kTwoPi * kTwoPi);
}

// An envelope that rises from 0 to 1 over `ramp` (the raised-cosine progress), stays at 1, and
// falls back to 0 over the last `ramp` of `length`: e, de/du, d2e/du2 and its integral from 0.
struct Envelope {
    double e, de, dde, integral;
};
Envelope envelope(double u, double length, double ramp) {
    if (u <= 0.0) return {0.0, 0.0, 0.0, 0.0};
    const double total = length - ramp;  // integral over the whole length
    if (u >= length) return {0.0, 0.0, 0.0, total};
    if (u < ramp) {
        const Progress p = clamped_progress(u / ramp);
        return {p.s, p.ds / ramp, p.dds / (ramp * ramp), ramp * progress_integral(u / ramp)};
    }
    if (u <= length - ramp) return {1.0, 0.0, 0.0, 0.5 * ramp + (u - ramp)};
    const double w = length - u;
    const Progress p = clamped_progress(w / ramp);
    return {p.s, -p.ds / ramp, p.dds / (ramp * ramp), total - ramp * progress_integral(w / ramp)};
}

}  // namespace

AccelCalibrationMotion::AccelCalibrationMotion(const AccelCalibrationParams& params) : params_(params) {
    // Each next face axis is perpendicular to the one up now, so every transition is a
    // 90-degree turn: the smallest rotation that brings that axis up.
    std::vector<Eigen::Vector3d> up_axes = {Eigen::Vector3d::UnitZ(),  Eigen::Vector3d::UnitX(),
                                            Eigen::Vector3d::UnitY(),  -Eigen::Vector3d::UnitZ(),
                                            -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()};
    if (params_.tilted_poses) {
        // The cube's 12 edge and 8 corner directions, each next the nearest one not yet held
        // (a fixed order: the first nearest wins a tie), so that no turn goes half-way round.
        std::vector<Eigen::Vector3d> rest;
        for (int x = -1; x <= 1; ++x) {
            for (int y = -1; y <= 1; ++y) {
                for (int z = -1; z <= 1; ++z) {
                    const int nonzero = (x != 0) + (y != 0) + (z != 0);
                    if (nonzero >= 2) rest.push_back(Eigen::Vector3d(x, y, z).normalized());
                }
            }
        }
        while (!rest.empty()) {
            const Eigen::Vector3d& now = up_axes.back();
            std::size_t best = 0;
            for (std::size_t i = 1; i < rest.size(); ++i) {
                if (rest[i].dot(now) > rest[best].dot(now) + 1e-12) best = i;
            }
            up_axes.push_back(rest[best]);
            rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(best));
        }
    }
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    orientations_.push_back(q);
    for (std::size_t k = 1; k < up_axes.size(); ++k) {
        const Eigen::Vector3d now_enu = q * up_axes[k];
        const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(now_enu, Eigen::Vector3d::UnitZ());
        const Eigen::AngleAxisd aa(turn);
        turn_axes_enu_.push_back(aa.axis());
        turn_angles_rad_.push_back(aa.angle());
        q = (turn * q).normalized();
        orientations_.push_back(q);
    }
}

double AccelCalibrationMotion::duration_s() const noexcept {
    const auto n = static_cast<double>(orientations_.size());
    return n * params_.hold_s + (n - 1.0) * params_.transition_s;
}

double AccelCalibrationMotion::hold_start_s(std::size_t k) const noexcept {
    return static_cast<double>(k) * (params_.hold_s + params_.transition_s);
}

Eigen::Vector3d AccelCalibrationMotion::up_axis_body(std::size_t k) const {
    return orientation(k).conjugate() * Eigen::Vector3d::UnitZ();
}

TruePose AccelCalibrationMotion::at(double t_s) const {
    TruePose pose;
    const double period = params_.hold_s + params_.transition_s;
    const auto last = orientations_.size() - 1;
    const double k_real = std::floor(std::max(t_s, 0.0) / period);
    const std::size_t k = std::min(static_cast<std::size_t>(k_real), last);
    const double u = t_s - static_cast<double>(k) * period;  // time into hold k
    if (k == last || u <= params_.hold_s) {
        pose.q_body_to_enu = orientations_[k];
        return pose;
    }
    // Transition k: a turn about a fixed world axis, so the body rate has a fixed direction too.
    const double tau = (u - params_.hold_s) / params_.transition_s;
    const Progress p = clamped_progress(tau);
    const double angle = turn_angles_rad_[k];
    const Eigen::Vector3d& axis = turn_axes_enu_[k];
    pose.q_body_to_enu = (Eigen::Quaterniond(Eigen::AngleAxisd(angle * p.s, axis)) * orientations_[k]).normalized();
    pose.gyro_rads = orientations_[k].conjugate() * axis * (angle * p.ds / params_.transition_s);
    pose.moving = tau > 0.0 && tau < 1.0;
    return pose;
}

MagCalibrationMotion::MagCalibrationMotion(const MagCalibrationParams& params) : params_(params) {}

double MagCalibrationMotion::duration_s() const noexcept { return 2.0 * params_.rest_s + params_.tumble_s; }

TruePose MagCalibrationMotion::at(double t_s) const {
    const double u = std::clamp(t_s - params_.rest_s, 0.0, params_.tumble_s);
    const Envelope env = envelope(u, params_.tumble_s, params_.ramp_s);

    // Angles and their rates. Steady turns are rate times the envelope's integral (so their rate
    // is the steady rate times the envelope); the eight's sweeps are amplitude times envelope
    // times a sinusoid. Every rate is zero where the envelope and its slope are: at rest.
    const double w = kTwoPi / params_.eight_period_s;
    const double w_turn = kTwoPi / params_.turn_period_s, w_roll = kTwoPi / params_.roll_period_s;
    const double ay = params_.eight_yaw_amplitude_rad, ap = params_.eight_pitch_amplitude_rad;
    const double sy = std::sin(w * u), cy = std::cos(w * u);
    const double sp = std::sin(2.0 * w * u), cp = std::cos(2.0 * w * u);
    const double yaw = w_turn * env.integral + ay * env.e * sy;
    const double yaw_rate = w_turn * env.e + ay * (env.de * sy + env.e * w * cy);
    const double pitch = ap * env.e * sp;
    const double pitch_rate = ap * (env.de * sp + env.e * 2.0 * w * cp);
    const double roll = w_roll * env.integral;
    const double roll_rate = w_roll * env.e;

    const Eigen::AngleAxisd rz(yaw, Eigen::Vector3d::UnitZ());
    const Eigen::AngleAxisd ry(pitch, Eigen::Vector3d::UnitY());
    const Eigen::AngleAxisd rx(roll, Eigen::Vector3d::UnitX());
    TruePose pose;
    pose.q_body_to_enu = (Eigen::Quaterniond(rz) * Eigen::Quaterniond(ry) * Eigen::Quaterniond(rx)).normalized();
    // Body rate of a product q1 q2 q3 of rotations about fixed axes: each factor's rate carried
    // into the body frame by the factors to its right.
    const Eigen::Matrix3d ry_m = ry.toRotationMatrix(), rx_m = rx.toRotationMatrix();
    pose.gyro_rads = rx_m.transpose() * ry_m.transpose() * Eigen::Vector3d(0.0, 0.0, yaw_rate) +
                     rx_m.transpose() * Eigen::Vector3d(0.0, pitch_rate, 0.0) + Eigen::Vector3d(roll_rate, 0.0, 0.0);

    // Position: amplitude * envelope * (sin(W u), sin(2 W u) / 2), differentiated analytically.
    const double a = params_.figure_eight_amplitude_m;
    const double f = std::sin(w * u), df = w * std::cos(w * u), ddf = -w * w * std::sin(w * u);
    const double g = 0.5 * std::sin(2.0 * w * u), dg = w * std::cos(2.0 * w * u), ddg = -2.0 * w * w * std::sin(2.0 * w * u);
    const bool within = t_s > params_.rest_s && t_s < params_.rest_s + params_.tumble_s;
    if (within) {
        pose.pos_m = a * env.e * Eigen::Vector3d(f, g, 0.0);
        pose.vel_mps = a * (env.de * Eigen::Vector3d(f, g, 0.0) + env.e * Eigen::Vector3d(df, dg, 0.0));
        pose.acc_mps2 = a * (env.dde * Eigen::Vector3d(f, g, 0.0) + 2.0 * env.de * Eigen::Vector3d(df, dg, 0.0) +
                             env.e * Eigen::Vector3d(ddf, ddg, 0.0));
    }
    pose.moving = within;
    return pose;
}

}  // namespace reckon::sim
