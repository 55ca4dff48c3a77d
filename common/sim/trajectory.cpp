#include "common/sim/trajectory.hpp"

#include "common/math/quaternion.hpp"
#include "common/sim/raised_cosine.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

namespace reckon::sim {
namespace {

// Distance fraction, and its first and second time derivatives, of a leg of `duration` that
// speeds up over `ramp` with a half-cosine, cruises, and slows down symmetrically.
Progress roll_progress(double t, double duration, double ramp) {
    if (ramp <= 0.0 || duration <= 0.0) return {1.0, 0.0, 0.0};
    const double length_in_cruise_time = duration - ramp;  // L / v
    const double pi = std::numbers::pi;
    auto up = [&](double u) {  // distance (in cruise-seconds) after u seconds of the ramp-up
        return 0.5 * (u - ramp / pi * std::sin(pi * u / ramp));
    };
    double dist, speed, acc;  // in units of the cruising speed
    if (t < ramp) {
        dist = up(t);
        speed = 0.5 * (1.0 - std::cos(pi * t / ramp));
        acc = 0.5 * pi / ramp * std::sin(pi * t / ramp);
    } else if (t <= duration - ramp) {
        dist = up(ramp) + (t - ramp);
        speed = 1.0;
        acc = 0.0;
    } else {
        const double u = duration - t;
        dist = length_in_cruise_time - up(u);
        speed = 0.5 * (1.0 - std::cos(pi * u / ramp));
        acc = -0.5 * pi / ramp * std::sin(pi * u / ramp);
    }
    return {dist / length_in_cruise_time, speed / length_in_cruise_time, acc / length_in_cruise_time};
}

}  // namespace

GroundPath::GroundPath(const Eigen::Vector2d& start_m, double yaw_rad)
    : end_m_(start_m), end_yaw_rad_(yaw_rad), start_m_(start_m), start_yaw_rad_(yaw_rad) {}

GroundPath& GroundPath::still(double duration_s) {
    legs_.push_back({LegKind::still, duration_s, end_m_, end_m_, end_yaw_rad_, end_yaw_rad_});
    duration_s_ += duration_s;
    return *this;
}

GroundPath& GroundPath::roll_to(const Eigen::Vector2d& to_m, double cruise_mps, double ramp_s) {
    // Each ramp covers half the distance it would at cruising speed, so T = L / v + ramp. A leg
    // too short to reach cruising speed speeds up and slows down at once (T = 2 ramp).
    const double length = (to_m - end_m_).norm();
    const double ramp = ramp_s;
    const double cruise = length < cruise_mps * ramp ? length / ramp : cruise_mps;
    const double duration = cruise > 0.0 ? length / cruise + ramp : 0.0;
    legs_.push_back({LegKind::roll, duration, end_m_, to_m, end_yaw_rad_, end_yaw_rad_, ramp});
    end_m_ = to_m;
    duration_s_ += duration;
    return *this;
}

GroundPath& GroundPath::turn_by(double angle_rad, double duration_s) {
    legs_.push_back({LegKind::turn, duration_s, end_m_, end_m_, end_yaw_rad_, end_yaw_rad_ + angle_rad});
    end_yaw_rad_ += angle_rad;
    duration_s_ += duration_s;
    return *this;
}

GroundPath& GroundPath::go_to(const Eigen::Vector2d& to_m, double cruise_mps, double turn_duration_s,
                              double pause_s, double ramp_s) {
    const Eigen::Vector2d d = to_m - end_m_;
    const double heading = std::atan2(d.y(), d.x());
    const double turn = std::remainder(heading - end_yaw_rad_, kTwoPi);
    if (std::abs(turn) > 1e-9) {
        turn_by(turn, turn_duration_s);
        still(pause_s);
    }
    roll_to(to_m, cruise_mps, ramp_s);
    return still(pause_s);
}

TruePose GroundPath::at_within(double t_s) const {
    double t0 = 0.0;
    for (const Leg& leg : legs_) {
        if (t_s <= t0 + leg.duration_s || &leg == &legs_.back()) {
            const double tau = std::clamp((t_s - t0) / leg.duration_s, 0.0, 1.0);
            // Both profiles as fraction of the leg s, and its derivatives per second.
            Progress p = raised_cosine_progress(tau);
            p.ds /= leg.duration_s;
            p.dds /= leg.duration_s * leg.duration_s;
            if (leg.kind == LegKind::roll) p = roll_progress(tau * leg.duration_s, leg.duration_s, leg.ramp_s);
            TruePose pose;
            const Eigen::Vector2d delta = leg.to_m - leg.from_m;
            const Eigen::Vector2d pos = leg.from_m + delta * p.s;
            const Eigen::Vector2d vel = delta * p.ds;
            const Eigen::Vector2d acc = delta * p.dds;
            const double dyaw = leg.yaw_to_rad - leg.yaw_from_rad;
            const double yaw = leg.yaw_from_rad + dyaw * p.s;
            pose.pos_m = {pos.x(), pos.y(), 0.0};
            pose.vel_mps = {vel.x(), vel.y(), 0.0};
            pose.acc_mps2 = {acc.x(), acc.y(), 0.0};
            pose.q_body_to_enu = rotation_about_z(yaw);
            pose.gyro_rads = {0.0, 0.0, dyaw * p.ds};
            pose.moving = leg.kind != LegKind::still && tau > 0.0 && tau < 1.0;
            return pose;
        }
        t0 += leg.duration_s;
    }
    TruePose pose;
    pose.pos_m = {start_m_.x(), start_m_.y(), 0.0};
    pose.q_body_to_enu = rotation_about_z(start_yaw_rad_);
    return pose;
}

TruePose GroundPath::at(double t_s) const {
    if (duration_s_ <= 0.0 || t_s <= duration_s_) return at_within(t_s);
    const double passes = std::floor(t_s / duration_s_);
    TruePose pose = at_within(t_s - passes * duration_s_);
    // Each pass starts where the last ended: shift by the pass's displacement, rotated by its
    // net turn, so that an open path (a line) keeps going and a closed one repeats in place.
    const double turn = end_yaw_rad_ - start_yaw_rad_;
    const Eigen::Vector2d step = end_m_ - start_m_;
    // Sum over k < n of R(k turn) step, in closed form (a geometric series of rotations).
    const std::complex<double> z = std::polar(1.0, turn);
    const std::complex<double> n_terms = std::abs(z - 1.0) < 1e-12
                                             ? std::complex<double>(passes, 0.0)
                                             : (1.0 - std::pow(z, passes)) / (1.0 - z);
    const std::complex<double> shift = n_terms * std::complex<double>(step.x(), step.y());
    const Eigen::Vector2d offset(shift.real(), shift.imag());
    const double yaw_offset = turn * passes;
    const Eigen::Rotation2Dd rot(yaw_offset);
    const Eigen::Vector2d rel = rot * (Eigen::Vector2d(pose.pos_m.x(), pose.pos_m.y()) - start_m_);
    const Eigen::Vector2d vel = rot * Eigen::Vector2d(pose.vel_mps.x(), pose.vel_mps.y());
    const Eigen::Vector2d acc = rot * Eigen::Vector2d(pose.acc_mps2.x(), pose.acc_mps2.y());
    pose.pos_m = {start_m_.x() + offset.x() + rel.x(), start_m_.y() + offset.y() + rel.y(), 0.0};
    pose.vel_mps = {vel.x(), vel.y(), 0.0};
    pose.acc_mps2 = {acc.x(), acc.y(), 0.0};
    pose.q_body_to_enu = rotation_about_z(yaw_offset) * pose.q_body_to_enu;
    return pose;
}

std::vector<Eigen::Vector2d> GroundPath::vertices() const {
    std::vector<Eigen::Vector2d> v{start_m_};
    for (const Leg& leg : legs_) {
        if (leg.kind == LegKind::roll) v.push_back(leg.to_m);
    }
    return v;
}

double GroundPath::length_m() const {
    double l = 0.0;
    for (const Leg& leg : legs_) l += (leg.to_m - leg.from_m).norm();
    return l;
}

}  // namespace reckon::sim
