#include "common/nav/navigator.hpp"

#include "common/fusion/mag_rejection.hpp"
#include "common/math/quaternion.hpp"
#include "common/nav/gravity.hpp"
#include "common/nav/gyro_bias_prior.hpp"

#include <algorithm>
#include <cmath>

namespace reckon {
namespace {

/// A sample variance from fewer readings is itself too uncertain to weigh a mean by (from 10 it
/// is within about 50 % at 1 sigma): until then a calibrated gyro keeps its prior.
constexpr std::size_t kMinRestSamplesToWeigh = 10;

}  // namespace

Navigator::Navigator(std::unique_ptr<Estimator> estimator, const NavigatorParams& p)
    : estimator_(std::move(estimator)), params_(p), mag_gate_(p.mag_check, p.reject_disturbed_mag, estimator_.get()) {
    if (p.gait_zero_velocity) {
        detector_ = std::make_unique<GaitZeroVelocityDetector>(*p.gait_zero_velocity, p.sample_rate_hz);
    } else {
        detector_ = std::make_unique<ZeroVelocityDetector>(p.zero_velocity, p.sample_rate_hz);
    }
    // This pipeline learns the gyro bias itself (starting rest, stops) and aids the estimator
    // only at stops. An estimator's own bias integrator, fed only there, would turn the attitude
    // error carried out of each unaided stretch into a bias (mahony's k_I = 0.3 rad/s^2 makes
    // 0.4 deg/s of 1 deg in a 1.5 s stop) and apply it to the whole next stretch: off.
    if (estimator_) estimator_->set_gyro_bias_learning(false);
    auto delay = static_cast<std::size_t>(std::max(0.0, std::round(p.aiding_delay_s * p.sample_rate_hz)));
    if (p.onset_lookback && p.onset_lookback_s > 0.0) {
        lookback_samples_ = static_cast<std::size_t>(std::max(2.0, std::round(p.onset_lookback_s * p.sample_rate_hz)));
        // The lookback integrates the samples still in the delay line, with the attitude carried
        // from the last one that left it.
        delay = std::max(delay, lookback_samples_);
    } else if (p.onset_lookback) {
        const auto n = static_cast<std::size_t>(std::max(2.0, std::round(p.zero_velocity.window_s * p.sample_rate_hz)));
        recent_.assign(n - 1, Recent{});
    }
    delay_line_.resize(delay + 1);
    // Enough blocks to take out every one that holds a sample of the delay line or the present one.
    initial_gyro_blocks_ = RestBlockMeans((delay_line_.size() + 1) / kRestBlockSamples + 2);
    settle_samples_ = std::max(0.0, std::round(p.stop_settle_s * p.sample_rate_hz));
}

Eigen::Vector3d Navigator::constrained(const Eigen::Vector3d& v) const noexcept {
    if (!params_.ground_vehicle_constraint) return v;
    // Wheels roll forward only: keep the velocity's component along the vehicle's x axis.
    const Eigen::Vector3d forward = state_.q_body_to_enu * Eigen::Vector3d::UnitX();
    return forward * forward.dot(v);
}

void Navigator::forget_unconfirmed_start(ImuSample& s) noexcept {
    // The first motion: the delay line and this sample may already hold the start of the push
    // (the detector sees a smooth one late), and its acceleration and pitch rate would bias the
    // starting rest's offset, gyro mean and gravity. Take them out of the means.
    const std::size_t capacity = delay_line_.size();
    const std::size_t n = initial_gyro_count_;
    const std::size_t m = delay_count_ + 1;
    if (n < m + kMinRestSamplesToWeigh) return;
    const Eigen::Vector3d gyro_read = s.gyro_rads + gyro_bias_rads_;  // this sample's, as read
    const Eigen::Vector3d acc_read = s.acc_mps2 + acc_offset_mps2_;
    Eigen::Vector3d gyro_sum = gyro_read;
    Eigen::Vector3d acc_sum = acc_read;
    double norm_sum = s.acc_mps2.norm();  // as the gravity mean took them (with the offset of their time)
    for (std::size_t i = 0; i < delay_count_; ++i) {
        const Delayed& d = delay_line_[(delay_head_ + i) % capacity];
        gyro_sum += d.gyro_vehicle_rads;
        acc_sum += d.acc_vehicle_mps2;
        norm_sum += d.sample.acc_mps2.norm();
    }
    const double kept = static_cast<double>(n - m);
    const Eigen::Vector3d gyro_mean = (initial_gyro_mean_ * static_cast<double>(n) - gyro_sum) / kept;
    const Eigen::Vector3d acc_mean = (initial_acc_mean_ * static_cast<double>(n) - acc_sum) / kept;
    gravity_mps2_ = (gravity_mps2_ * static_cast<double>(n) - norm_sum) / kept;
    if (params_.learn_starting_rest_gyro_bias && gyro_mean.norm() <= params_.max_initial_gyro_bias_rads) {
        if (!std::isfinite(params_.gyro_bias_prior_sigma_rads)) {
            gyro_bias_rads_ = gyro_mean;
        } else {
            const Eigen::Vector3d variance = initial_gyro_m2_ / static_cast<double>(n - 1);
            Eigen::Vector3d block_variance;
            const std::size_t blocks = initial_gyro_blocks_.blocks_without_last(m, block_variance);
            gyro_bias_rads_ = combine_gyro_bias(Eigen::Vector3d::Zero(), params_.gyro_bias_prior_sigma_rads, gyro_mean,
                                                rest_mean_variance_rads2(variance, n - m, block_variance, blocks));
        }
    }
    if (params_.level_start_max_tilt_rad > 0.0 && acc_offset_mps2_ != Eigen::Vector3d::Zero()) {
        acc_offset_mps2_ = Eigen::Vector3d(acc_mean.x(), acc_mean.y(), 0.0);
    }
    // The samples not yet integrated, corrected again.
    for (std::size_t i = 0; i < delay_count_; ++i) {
        Delayed& d = delay_line_[(delay_head_ + i) % capacity];
        d.sample.gyro_rads = d.gyro_vehicle_rads - gyro_bias_rads_;
        d.sample.acc_mps2 = d.acc_vehicle_mps2 - acc_offset_mps2_;
    }
    s.gyro_rads = gyro_read - gyro_bias_rads_;
    s.acc_mps2 = acc_read - acc_offset_mps2_;
}

Eigen::Quaterniond Navigator::carry(const Eigen::Quaterniond& q, const Eigen::Vector3d& gyro_rads,
                                    double dt_s) const noexcept {
    if (!params_.hold_tilt_in_motion) return integrate_body_rate(q, gyro_rads, dt_s);
    // Only the turn about the world's vertical: the body rate's component along it.
    const double yaw_rate = (q * gyro_rads).z();
    const Eigen::Quaterniond dq(Eigen::AngleAxisd(yaw_rate * dt_s, Eigen::Vector3d::UnitZ()));
    return (dq * q).normalized();
}

Eigen::Quaterniond Navigator::test_attitude(const Eigen::Quaterniond& q) const noexcept {
    if (!params_.hold_tilt_in_motion || rest_up_vehicle_.isZero()) return q;
    // The rotation (in the vehicle frame) taking the rest's measured up onto the estimator's: q
    // composed with it has the measured up and the estimator's heading.
    const Eigen::Vector3d up_estimated = q.conjugate() * Eigen::Vector3d::UnitZ();
    return (q * Eigen::Quaterniond::FromTwoVectors(rest_up_vehicle_, up_estimated)).normalized();
}

const NavState& Navigator::update(const ImuSample& raw, double dt_s) noexcept {
    correction_.reset();
    mag_verdict_.reset();
    if (!raw.gyro_rads.allFinite() || !raw.acc_mps2.allFinite()) return state_;
    const double dt = (std::isfinite(dt_s) && dt_s > 0.0) ? dt_s : 0.0;

    // Into the vehicle frame, then take off the gyro bias. A raw MEMS gyro is off by up to
    // 5 deg/s (MPU-9250), more than the detector's gyro test allows at rest, so the bias comes
    // first from the rest the node starts in: the mean of every sample until the first motion
    // (unless that mean is implausibly large, i.e. the sensor did not start at rest). Later stops
    // refine it (gyro_bias_learning_rate).
    ImuSample s = raw;
    const Eigen::Vector3d gyro_vehicle = params_.mounting * raw.gyro_rads;
    if (initial_rest_) {
        ++initial_gyro_count_;
        const Eigen::Vector3d delta = gyro_vehicle - initial_gyro_mean_;
        initial_gyro_mean_ += delta / static_cast<double>(initial_gyro_count_);
        initial_gyro_m2_ += delta.cwiseProduct(gyro_vehicle - initial_gyro_mean_);
        initial_gyro_blocks_.add(gyro_vehicle);
        const Eigen::Vector3d& mean = initial_gyro_mean_;
        if (params_.learn_starting_rest_gyro_bias && mean.norm() <= params_.max_initial_gyro_bias_rads) {
            if (!std::isfinite(params_.gyro_bias_prior_sigma_rads)) {
                gyro_bias_rads_ = mean;
            } else if (initial_gyro_count_ >= kMinRestSamplesToWeigh) {
                // Calibrated samples: the prior is a residual bias of zero. The rest's own sample
                // variance says how much its mean knows (more if the sensor sat quieter), unless
                // its block means wander more than white noise does: then it was turning slowly,
                // and its mean knows the bias only to within that wander.
                const Eigen::Vector3d variance = initial_gyro_m2_ / static_cast<double>(initial_gyro_count_ - 1);
                gyro_bias_rads_ = combine_gyro_bias(
                    Eigen::Vector3d::Zero(), params_.gyro_bias_prior_sigma_rads, mean,
                    rest_mean_variance_rads2(variance, initial_gyro_count_, initial_gyro_blocks_.variance(),
                                             initial_gyro_blocks_.blocks()));
            }
        }
    }
    s.gyro_rads = gyro_vehicle - gyro_bias_rads_;
    const Eigen::Vector3d acc_vehicle = params_.mounting * raw.acc_mps2;
    if (initial_rest_ && params_.level_start_max_tilt_rad > 0.0) {
        // The offset is the mean so far, from the first sample on, so that the estimator
        // initialises and settles level instead of on the offset's false tilt. z stays: the
        // learnt local gravity absorbs its offset and scale.
        initial_acc_mean_ += (acc_vehicle - initial_acc_mean_) / static_cast<double>(initial_gyro_count_);
        const double horizontal = std::hypot(initial_acc_mean_.x(), initial_acc_mean_.y());
        const bool level = std::atan2(horizontal, initial_acc_mean_.z()) <= params_.level_start_max_tilt_rad;
        acc_offset_mps2_ = level ? Eigen::Vector3d(initial_acc_mean_.x(), initial_acc_mean_.y(), 0.0) : Eigen::Vector3d::Zero();
    }
    s.acc_mps2 = acc_vehicle - acc_offset_mps2_;
    if (raw.mag_uT) s.mag_uT = params_.mounting * *raw.mag_uT;
    if (initial_rest_) {
        // Local gravity as this accelerometer reads it (its scale error included): the mean
        // specific-force norm of the starting rest so far, as the detector is fed it. Judged
        // against standard gravity instead, the rest of an accelerometer 2.3 % low (our
        // simulator's seed-1 datasheet unit; the MPU-9250 allows 3 % of scale) is 0.23 m/s^2
        // off, 'moving' at the first verdict (the test allows 0.12), and the starting bias and
        // offset would come from that one window (docs/notes-rest.md).
        gravity_mps2_ += (s.acc_mps2.norm() - gravity_mps2_) / static_cast<double>(initial_gyro_count_);
    }

    // The detector judges the window ending with this sample, before the estimator sees it, so
    // that the first moving sample is already kept from pulling the attitude.
    const double g_for_test = gravity_mps2_ > 0.0 ? gravity_mps2_ : kStandardGravity_mps2;
    const bool detector_still = detector_->update(s, g_for_test);
    still_for_s_ = detector_still ? still_for_s_ + dt : 0.0;
    // The push test uses the attitude of the previous sample: the estimator has not seen this
    // one yet, and one sample of gyro motion changes the result by far less than the margin.
    // Holding the tilt (level ground), speed and push are judged with the tilt the last rest
    // read, not the estimator's (test_attitude): a stop is then refused for the speed the body
    // had, not for the speed a tilt error leaked into it.
    const double push_mps2 = linear_acceleration_enu(test_attitude(state_.q_body_to_enu), s.acc_mps2, g_for_test).norm();
    const double speed_mps = params_.hold_tilt_in_motion ? test_vel_mps_.norm() : state_.vel_mps.norm();
    const bool plausible_stop = speed_mps <= params_.max_speed_at_stop_mps && push_mps2 <= params_.max_linear_acc_at_stop_mps2;
    const bool at_rest = detector_still && (plausible_stop || still_for_s_ >= params_.min_still_to_override_s);
    const bool warming_up = !detector_->ready();  // no verdict yet: the node starts at rest
    state_.stationary = at_rest || warming_up;
    moving_for_s_ = state_.stationary ? 0.0 : moving_for_s_ + dt;
    rest_samples_ = state_.stationary ? rest_samples_ + 1 : 0;

    if (!state_.stationary && initial_rest_ && params_.learn_from_confirmed_rest) forget_unconfirmed_start(s);
    if (!state_.stationary) initial_rest_ = false;
    if (!params_.learn_from_confirmed_rest && at_rest && !initial_rest_ && params_.gyro_bias_learning_rate > 0.0) {
        // The window is at rest: its mean (already bias-corrected) gyro is what is left of the bias.
        // Weighted per window length of rest, whatever the sample rate.
        const double weight = params_.gyro_bias_learning_rate * dt / params_.zero_velocity.window_s;
        gyro_bias_rads_ += std::min(1.0, weight) * detector_->mean_gyro_rads();
    }


    // Queue this sample; the estimator takes the oldest one once `delay` newer ones confirm
    // (or refute) that it was taken at rest.
    const std::size_t capacity = delay_line_.size();
    delay_line_[(delay_head_ + delay_count_) % capacity] = {s, dt_s, gyro_vehicle, acc_vehicle,
                                                            detector_->mean_gyro_rads() + gyro_bias_rads_};
    ++delay_count_;
    if (delay_count_ == capacity) {
        const Delayed& oldest = delay_line_[delay_head_];
        // Aided only with a sample of the present rest: a long delay (a lookback longer than the
        // detector window) would otherwise aid the first samples of a stop with the braking
        // before it.
        const bool of_this_rest = lookback_samples_ == 0 || rest_samples_ >= capacity;
        const bool aid = (state_.stationary && of_this_rest) || moving_for_s_ > params_.max_unaided_motion_s;
        if (aid && state_.stationary && !initial_rest_ && params_.learn_from_confirmed_rest &&
            params_.gyro_bias_learning_rate > 0.0) {
            // The window that ended with this sample was at rest, and so was every sample since:
            // its mean gyro (as read, less the present bias) is what is left of the bias.
            const double weight = params_.gyro_bias_learning_rate * oldest.dt_s / params_.zero_velocity.window_s;
            gyro_bias_rads_ += std::clamp(weight, 0.0, 1.0) * (oldest.window_gyro_rads - gyro_bias_rads_);
        }
        if (aid) {
            // The gate judges the magnetometer reading and keeps a disturbed one from the estimator.
            mag_gate_.aid(*estimator_, oldest.sample, oldest.dt_s);
            if (oldest.sample.mag_uT && estimator_->uses_magnetometer()) {
                mag_verdict_ = mag_gate_.last_rejected() || reckon::mag_rejected(*estimator_, oldest.sample);
            }
            q_base_ = estimator_->orientation();
            if (params_.average_rest_attitude && state_.stationary) {
                // At rest nothing turns: the mean of the aided attitudes is the rest's attitude,
                // with the noise of a single-sample solution (tilt: about 1 deg of heading from
                // the magnetometer's noise) averaged down.
                Eigen::Vector4d c = q_base_.coeffs();
                if (rest_q_count_ > 0 && c.dot(rest_q_sum_) < 0.0) c = -c;
                rest_q_sum_ += c;
                ++rest_q_count_;
                q_base_ = Eigen::Quaterniond(Eigen::Vector4d(rest_q_sum_.normalized()));
            }
            if (params_.hold_tilt_in_motion && state_.stationary) {
                rest_acc_sum_ += oldest.sample.acc_mps2;
                rest_up_vehicle_ = rest_acc_sum_.normalized();
            }
        } else {
            ImuSample gyro_only = oldest.sample;
            gyro_only.acc_mps2.setZero();  // an estimator ignores a zero vector: gyro propagation only
            gyro_only.mag_uT.reset();
            mag_gate_.coast(*estimator_, gyro_only, oldest.sample.mag_uT, oldest.dt_s);
            if (oldest.sample.mag_uT && estimator_->uses_magnetometer()) mag_verdict_ = mag_gate_.last_rejected();
            // Holding the tilt, the pipeline carries the attitude itself (a single-sample
            // estimator such as tilt has no memory: it would hold the last aided attitude, heading
            // included, for the whole segment).
            q_base_ = params_.hold_tilt_in_motion
                          ? carry(q_base_, oldest.sample.gyro_rads,
                                  std::isfinite(oldest.dt_s) && oldest.dt_s > 0.0 ? oldest.dt_s : 0.0)
                          : estimator_->orientation();
            // The attitude the pipeline carries is the one a disturbed stop must start from: the
            // gate's own full-rate carry would bring back the tilt drift the hold leaves out.
            if (params_.hold_tilt_in_motion) mag_gate_.carry_from(q_base_);
            rest_q_sum_.setZero();
            rest_q_count_ = 0;
            rest_acc_sum_.setZero();
        }
        delay_head_ = (delay_head_ + 1) % capacity;
        --delay_count_;
    } else {
        q_base_ = estimator_->orientation();
    }
    Eigen::Quaterniond q = q_base_;
    for (std::size_t i = 0; i < delay_count_; ++i) {
        const Delayed& d = delay_line_[(delay_head_ + i) % capacity];
        q = carry(q, d.sample.gyro_rads, std::isfinite(d.dt_s) && d.dt_s > 0.0 ? d.dt_s : 0.0);
    }
    state_.t_s = s.t_s;
    state_.q_body_to_enu = q;

    // After the starting rest (whose mean it is until then), each stop refines it.
    if (!initial_rest_ && detector_->ready() && (at_rest || gravity_mps2_ == 0.0)) {
        const double measured = detector_->mean_acc_norm_mps2();
        gravity_mps2_ = gravity_mps2_ == 0.0
                            ? measured
                            : gravity_mps2_ + params_.gravity_learning_rate * (measured - gravity_mps2_);
    }
    const double g = gravity_mps2_ > 0.0 ? gravity_mps2_ : kStandardGravity_mps2;
    const Eigen::Vector3d acc_enu = linear_acceleration_enu(state_.q_body_to_enu, s.acc_mps2, g);
    const Eigen::Vector3d test_acc_enu =
        params_.hold_tilt_in_motion ? linear_acceleration_enu(test_attitude(state_.q_body_to_enu), s.acc_mps2, g) : acc_enu;

    // A smooth stop looks still to the window test before the board has quite stopped: the
    // segment stays open (integrated as in motion) until the rest has lasted `stop_settle_s`, so
    // that the velocity left then is drift, not the last of the real motion.
    const bool settling = state_.stationary && segment_open_ && static_cast<double>(rest_samples_) <= settle_samples_;
    const bool onset = !state_.stationary && !segment_open_;
    if (state_.stationary && !settling) {
        if (segment_open_ && params_.de_drift) {
            // The segment just ended: at rest the velocity must be zero, so what is left is drift.
            // Assuming it grew linearly since the segment began, it moved the position by v T / 2.
            SegmentCorrection c;
            c.start_t_s = segment_start_t_s_;
            c.end_t_s = s.t_s;
            c.velocity_error_mps = state_.vel_mps;
            state_.pos_m -= 0.5 * c.velocity_error_mps * (c.end_t_s - c.start_t_s);
            correction_ = c;
        }
        // Zero-velocity update: the simplest form, a reset, which removes the velocity error
        // accumulated over the last moving segment before it can grow into position error.
        state_.vel_mps.setZero();
        test_vel_mps_.setZero();
        segment_start_t_s_ = s.t_s;
        segment_open_ = false;
    } else if (onset && !recent_.empty()) {
        // Motion onset. The window test notices a start only once enough of the push has entered
        // its window, so the motion began up to a window ago, and the acceleration of those
        // samples was thrown away by the zero-velocity resets: 2-3 % of a board's cruising speed,
        // a 2-3 % shortfall on every leg. Integrate again from the start of the window instead
        // (at rest the compensated acceleration is noise of zero mean, so this costs nothing).
        const std::size_t m = recent_.size();
        Eigen::Vector3d v{0, 0, 0};
        Eigen::Vector3d a_prev = recent_[recent_head_].acc_enu;
        for (std::size_t i = 1; i <= m; ++i) {
            const Recent& r = recent_[(recent_head_ + i) % m];
            const Eigen::Vector3d& a = i == m ? acc_enu : r.acc_enu;
            const double step = i == m ? dt : r.dt_s;
            const Eigen::Vector3d v_prev = v;
            v = constrained(v + 0.5 * (a_prev + a) * step);
            state_.pos_m += 0.5 * (v_prev + v) * step;
            a_prev = a;
        }
        state_.vel_mps = v;
    } else if (onset && lookback_samples_ > 0) {
        // Motion onset. The window test notices a start only once enough of the push has entered
        // its window (a smooth push from rest, hardly at all), so the motion began some time
        // before, and the acceleration of those samples was thrown away by the zero-velocity
        // resets: a shortfall of speed kept for the whole leg. Integrate the newest samples
        // again, with the attitude carried from before them (at rest the compensated
        // acceleration is noise of zero mean, so this costs little).
        const std::size_t m = std::min(lookback_samples_, delay_count_);
        Eigen::Quaterniond qk = q_base_;
        Eigen::Vector3d v{0, 0, 0};
        Eigen::Vector3d a_prev{0, 0, 0};
        for (std::size_t i = 0; i < delay_count_; ++i) {
            const Delayed& d = delay_line_[(delay_head_ + i) % capacity];
            const double step = std::isfinite(d.dt_s) && d.dt_s > 0.0 ? d.dt_s : 0.0;
            qk = carry(qk, d.sample.gyro_rads, step);
            const Eigen::Vector3d a = linear_acceleration_enu(qk, d.sample.acc_mps2, g);
            if (i + m == delay_count_) {
                a_prev = a;  // the first sample of the lookback: integration starts here
            } else if (i + m > delay_count_) {
                const Eigen::Vector3d v_prev = v;
                v = constrained(v + 0.5 * (a_prev + a) * step);
                state_.pos_m += 0.5 * (v_prev + v) * step;
                a_prev = a;
            }
        }
        state_.vel_mps = v;
        prev_acc_enu_ = a_prev;
    } else {
        const Eigen::Vector3d v_prev = state_.vel_mps;
        state_.vel_mps = constrained(state_.vel_mps + 0.5 * (prev_acc_enu_ + acc_enu) * dt);
        state_.pos_m += 0.5 * (v_prev + state_.vel_mps) * dt;
        test_vel_mps_ = constrained(test_vel_mps_ + 0.5 * (prev_test_acc_enu_ + test_acc_enu) * dt);
    }
    // A motion onset's velocity comes from the samples it integrates again, with the attitude
    // carried from before them: the test's starts from it (a tilt error leaks little in that time).
    if (onset) test_vel_mps_ = state_.vel_mps;
    prev_test_acc_enu_ = state_.stationary && !settling ? Eigen::Vector3d::Zero() : test_acc_enu;
    if (!state_.stationary) segment_open_ = true;
    if (!(onset && lookback_samples_ > 0)) {
        prev_acc_enu_ = state_.stationary && !settling ? Eigen::Vector3d::Zero() : acc_enu;
    }
    // The newest window of compensated accelerations (oldest first from recent_head_), for the
    // next motion onset.
    if (!recent_.empty()) {
        recent_[recent_head_] = {acc_enu, dt};
        recent_head_ = (recent_head_ + 1) % recent_.size();
    }
    return state_;
}

}  // namespace reckon
