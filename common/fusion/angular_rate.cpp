#include "common/fusion/angular_rate.hpp"

#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/sensor_checks.hpp"
#include "common/math/quaternion.hpp"

#include <cmath>
#include <memory>

namespace reckon {

AngularRate::AngularRate(const AngularRateParams& p) noexcept : params_(p) {}

void AngularRate::reset(const Eigen::Quaterniond& q0_body_to_enu) noexcept {
    q_ = q0_body_to_enu.normalized();
    flags_ = EstimatorFlags{};
    flags_.initialising = false;
}

void AngularRate::update(const ImuSample& s, double dt_s) noexcept {
    flags_.input_rejected = !finite_inertial(s);
    if (flags_.input_rejected) return;
    if (flags_.initialising && usable_direction(s.acc_mps2)) {
        // The start: all it will ever know of the attitude; from here only the gyro counts.
        const bool with_mag = params_.start_from_magnetometer && plausible_magnetometer(s.mag_uT);
        q_ = with_mag ? orientation_from_acc_mag(s.acc_mps2, *s.mag_uT) : orientation_from_acc(s.acc_mps2);
        flags_.initialising = false;
        flags_.acc_ignored = false;
        flags_.mag_ignored = !with_mag;
        return;
    }
    flags_.acc_ignored = true;
    flags_.mag_ignored = true;
    if (!(std::isfinite(dt_s) && dt_s > 0.0)) return;
    // q_k = q_{k-1} ⊗ [cos(|ω|Δt/2), sin(|ω|Δt/2) ω/|ω|] (Solà eq. 214): exact for a rate that
    // is constant over the step, so a low sample rate loses nothing but the rate's variation.
    q_ = integrate_body_rate(q_, s.gyro_rads, dt_s);
}

namespace {

constexpr ParamSpec kAngularRateParams[] = {
    {"start_mag", "1", 1.0, 1.0, 0.0, 1.0,
     "1: the start heading from the first sample's magnetometer (when plausible); 0: tilt only, yaw 0"},
};

}  // namespace

EstimatorInfo angular_rate_registration() {
    EstimatorInfo info;
    info.name = "angular-rate";
    info.citation = "Wertz 1978 (quaternion kinematics), exact exponential integration";
    info.recursive = true;
    info.gyro = SensorUse::required;
    info.magnetometer = SensorUse::none;
    info.params = kAngularRateParams;
    info.make = [](const ParamValues& v, bool) -> std::unique_ptr<Estimator> {
        return std::make_unique<AngularRate>(AngularRateParams{v.at("start_mag") != 0.0});
    };
    return info;
}

}  // namespace reckon
