#include "common/nav/thesis_navigator.hpp"

#include "common/fusion/mag_rejection.hpp"
#include "common/math/quaternion.hpp"
#include "common/nav/gravity.hpp"

#include <cmath>

namespace reckon {

ThesisNavigator::ThesisNavigator(std::unique_ptr<Estimator> estimator, double sample_rate_hz,
                                 const Eigen::Quaterniond& mounting)
    : estimator_(std::move(estimator)), mounting_(mounting), detector_({}, sample_rate_hz) {}

const NavState& ThesisNavigator::update(const ImuSample& raw, double dt_s) noexcept {
    mag_verdict_.reset();
    if (!raw.gyro_rads.allFinite() || !raw.acc_mps2.allFinite()) return state_;
    ImuSample s = raw;
    s.gyro_rads = mounting_ * raw.gyro_rads;
    s.acc_mps2 = mounting_ * raw.acc_mps2;
    if (raw.mag_uT) s.mag_uT = mounting_ * *raw.mag_uT;
    const double dt = (std::isfinite(dt_s) && dt_s > 0.0) ? dt_s : 0.0;

    estimator_->update(s, dt_s);
    if (s.mag_uT && estimator_->uses_magnetometer()) mag_verdict_ = mag_rejected(*estimator_, s);
    state_.t_s = s.t_s;
    state_.q_body_to_enu = estimator_->orientation();
    state_.stationary = detector_.update(s, kThesisGravity_mps2) || !detector_.ready();

    // Eqs. 37-38 step k -> k+1 with a[k] and v[k]: the displacement of this step is v[k] dt,
    // from the velocity before it is updated with this step's acceleration.
    const Eigen::Vector3d displacement = state_.vel_mps * dt;
    if (!first_) state_.vel_mps += prev_acc_enu_ * dt;
    first_ = false;
    prev_acc_enu_ = linear_acceleration_enu(state_.q_body_to_enu, s.acc_mps2, kThesisGravity_mps2);

    // Eq. 39 as the thesis's code has it: each axis's displacement scaled by the cosine or sine
    // of the heading (and of the pitch for z).
    const EulerZyx e = to_euler_zyx(state_.q_body_to_enu);
    state_.pos_m.x() += displacement.x() * std::cos(e.yaw_rad);
    state_.pos_m.y() += displacement.y() * std::sin(e.yaw_rad);
    state_.pos_m.z() += displacement.z() * std::sin(e.pitch_rad);
    return state_;
}

}  // namespace reckon
