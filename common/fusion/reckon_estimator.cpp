#include "common/fusion/reckon_estimator.hpp"

#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/sensor_checks.hpp"
#include "common/math/quaternion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace reckon {
namespace {

// A step used when a sample comes without a valid one before any valid step was seen: the
// filters need some step to advance by. 100 Hz, the middle of the rates we meet.
constexpr double kNominalDt_s = 0.01;
// How often the gyro bias Kalman filter runs (see estimate_bias) [s].
constexpr double kBiasUpdateInterval_s = 0.01;

double first_order_gain(double dt_s, double tau_s) noexcept {
    return tau_s > 0.0 ? 1.0 - std::exp(-dt_s / tau_s) : 1.0;
}

// cos(a/2) and sin(a/2) / a for an angle a given as a^2. Per-sample rotations are small (a few
// degrees at most at IMU rates), where the Taylor series to a^4 is exact to 1e-13; larger ones use
// the library's functions.
void half_angle(double a2, double& cos_half, double& sin_half_over_a) noexcept {
    if (a2 < 0.0025) {
        const double h2 = 0.25 * a2;
        cos_half = 1.0 - h2 * (0.5 - h2 / 24.0);
        sin_half_over_a = 0.5 * (1.0 - h2 * (1.0 / 6.0 - h2 / 120.0));
    } else {
        const double a = std::sqrt(a2);
        cos_half = std::cos(0.5 * a);
        sin_half_over_a = std::sin(0.5 * a) / a;
    }
}

// The rotation by the rotation vector `v` [rad] (exponential map).
Eigen::Quaterniond rotation_from_vector(const Eigen::Vector3d& v) noexcept {
    double c = 1.0, s = 0.5;
    half_angle(v.squaredNorm(), c, s);
    return Eigen::Quaterniond(c, v.x() * s, v.y() * s, v.z() * s);
}

// asin by Abramowitz & Stegun 4.4.46 (|error| <= 2e-8 rad): the dip only feeds the disturbance
// test (a 10 deg threshold), and the library's asin was 5 % of an update.
double fast_asin(double x) noexcept {
    const double ax = std::abs(x);
    const double p = 1.5707963050 +
                     ax * (-0.2145988016 +
                           ax * (0.0889789874 +
                                 ax * (-0.0501743046 +
                                       ax * (0.0308918810 + ax * (-0.0170881256 + ax * (0.0066700901 - ax * 0.0012624911))))));
    const double r = std::numbers::pi / 2.0 - std::sqrt(1.0 - ax) * p;
    return x < 0.0 ? -r : r;
}

// atan2(x, y) for y > 0 and |x| < y/4 by its series (error < 4e-7 rad), else the library's.
// Heading disagreements are mostly that small, and this runs for every magnetometer sample.
double small_atan2(double x, double y) noexcept {
    if (y > 0.0 && std::abs(x) < 0.25 * y) {
        const double t = x / y, t2 = t * t;
        return t * (1.0 - t2 * (1.0 / 3.0 - t2 * (1.0 / 5.0 - t2 / 7.0)));
    }
    return std::atan2(x, y);
}

}  // namespace

ReckonCoefficients ReckonCoefficients::derive(const ReckonParams& p, double dt_s) noexcept {
    ReckonCoefficients c;
    c.dt_s = dt_s;
    c.acc_lp = Butterworth2Coefficients::for_time_constant(p.tau_acc_s, dt_s);
    c.rest_lp = Butterworth2Coefficients::for_time_constant(p.rest.filter_tau_s, dt_s);
    return c;
}

ReckonMagCoefficients ReckonMagCoefficients::derive(const ReckonParams& p, double dt_s) noexcept {
    ReckonMagCoefficients c;
    c.dt_s = dt_s;
    // Below twice its time constant the low-pass filters; from there (0.1 s, 10 Hz, by default)
    // it passes the reading through, which restarts it at that reading (LowPass2::step).
    if (dt_s < 2.0 * p.mag.current_tau_s) {
        c.mag_current_lp = Butterworth2Coefficients::for_time_constant(p.mag.current_tau_s, dt_s);
    }
    c.k_mag = first_order_gain(dt_s, p.tau_mag_s);
    c.k_mag_ref = first_order_gain(dt_s, p.mag.ref_tau_s);
    return c;
}

ReckonEstimator::ReckonEstimator(const ReckonParams& p) noexcept
    : params_(p), configured_rest_bias_(p.rest_bias_estimation), configured_motion_bias_(p.motion_bias_estimation) {
    state_.bias.reset(params_.bias_sigma_init_rads);
}

const ReckonCoefficients& ReckonEstimator::coefficients_for(double dt_s) noexcept {
    if (!(coeffs_.dt_s > 0.0) || std::abs(dt_s - coeffs_.dt_s) > ReckonCoefficients::kDtTolerance * coeffs_.dt_s) {
        coeffs_ = ReckonCoefficients::derive(params_, dt_s);
    }
    return coeffs_;
}

const ReckonMagCoefficients& ReckonEstimator::mag_coefficients_for(double dt_s) noexcept {
    if (mag_coeffs_[0].is_for(dt_s)) return mag_coeffs_[0];
    if (mag_coeffs_[1].is_for(dt_s)) return mag_coeffs_[1];
    ReckonMagCoefficients& c = mag_coeffs_[mag_coeffs_next_];
    mag_coeffs_next_ = 1 - mag_coeffs_next_;
    c = ReckonMagCoefficients::derive(params_, dt_s);
    return c;
}

Eigen::Quaterniond ReckonEstimator::orientation_6d() const noexcept {
    return (state_.q_acc * state_.q_gyro).normalized();
}

// Every factor is stored normalised, so their product is unit to a few ulp and needs no square
// root; the heading factor is a pure turn about z (w, 0, 0, z), so its product is written out.
// Both matter: the attitude is read after every update (7 % of it).
Eigen::Quaterniond ReckonEstimator::orientation() const noexcept {
    const Eigen::Quaterniond q6 = state_.q_acc * state_.q_gyro;
    if (!params_.use_magnetometer) return q6;
    const double hw = state_.q_heading.w(), hz = state_.q_heading.z();
    return Eigen::Quaterniond(hw * q6.w() - hz * q6.z(), hw * q6.x() - hz * q6.y(), hw * q6.y() + hz * q6.x(),
                              hw * q6.z() + hz * q6.w());
}

double ReckonEstimator::heading_offset_rad() const noexcept {
    return 2.0 * std::atan2(state_.q_heading.z(), state_.q_heading.w());
}

double ReckonEstimator::mag_delay_s() const noexcept {
    return params_.mag_delay_estimation ? state_.mag_delay.delay_s(params_.mag_delay) : params_.mag_delay.prior_s;
}

void ReckonEstimator::reset(const Eigen::Quaterniond& q0_body_to_enu) noexcept {
    state_ = ReckonState{};
    state_.q_gyro = q0_body_to_enu.normalized();
    state_.bias.reset(params_.bias_sigma_init_rads);
    state_.flags.initialising = false;
}

void ReckonEstimator::update(const ImuSample& s, double dt_s) noexcept {
    ReckonState& st = state_;
    st.flags.input_rejected = !finite_inertial(s);
    if (st.flags.input_rejected) return;
    const bool acc_ok = usable_direction(s.acc_mps2);
    st.flags.acc_ignored = !acc_ok;
    st.flags.mag_ignored = !(params_.use_magnetometer && plausible_magnetometer(s.mag_uT));

    if (st.flags.initialising) {
        // Start from the first sample: a TRIAD-style acc + mag construction (exact at any
        // attitude and heading), or the tilt alone. The filters then average from here.
        if (!acc_ok) return;
        const bool mag_ignored = st.flags.mag_ignored;
        reset(mag_ignored ? orientation_from_acc(s.acc_mps2) : orientation_from_acc_mag(s.acc_mps2, *s.mag_uT));
        st.flags.mag_ignored = mag_ignored;
        if (!mag_ignored) st.mag_interval_s = 0.0;  // this reading starts the magnetometer's clock
        return;
    }

    // A sample without a valid step is not propagated by the gyro, but its acc and mag are still
    // filtered, as if the last valid step had passed.
    const bool step_ok = std::isfinite(dt_s) && dt_s > 0.0;
    if (step_ok) st.last_dt_s = dt_s;
    const double dt = step_ok ? dt_s : (st.last_dt_s > 0.0 ? st.last_dt_s : kNominalDt_s);
    const ReckonCoefficients& c = coefficients_for(dt);
    // The magnetometer's own clock: the time since its last reading, bounded (see
    // ReckonMagCoefficients::kMaxStep_s); correct_heading() restarts it at every reading.
    if (st.mag_interval_s >= 0.0) st.mag_interval_s = std::min(st.mag_interval_s + dt, ReckonMagCoefficients::kMaxStep_s);

    // Strapdown integration of the bias-corrected angular rate into the almost-inertial frame
    // (VQF: gyroscope strapdown integration), with the exponential map.
    const Eigen::Vector3d omega = s.gyro_rads - st.bias.bias_rads;
    if (step_ok) st.q_gyro = (st.q_gyro * rotation_from_vector(omega * dt_s)).normalized();

    bool at_rest = false;
    if (acc_ok && params_.rest_bias_estimation) {
        at_rest = st.rest.update(s.gyro_rads, s.acc_mps2, dt, params_.rest, c.rest_lp);
    } else {
        st.rest.at_rest = false;
    }
    const Eigen::Vector2d correction_xy = acc_ok ? correct_inclination(s, dt, c) : Eigen::Vector2d::Zero();
    const bool bias_estimation = params_.rest_bias_estimation || params_.motion_bias_estimation;
    if (!(acc_ok && bias_estimation) && st.flags.mag_ignored) return;

    const Eigen::Matrix3d r6 = (st.q_acc * st.q_gyro).toRotationMatrix();  // body -> earth (6D)
    if (acc_ok && bias_estimation) estimate_bias(r6, correction_xy, at_rest, dt, c);
    if (!st.flags.mag_ignored) correct_heading(s, r6, omega, dt);
}

Eigen::Vector2d ReckonEstimator::correct_inclination(const ImuSample& s, double dt, const ReckonCoefficients& c) noexcept {
    ReckonState& st = state_;
    // VQF's inclination correction: the specific force is rotated into the almost-inertial frame
    // I by the strapdown quaternion and low-passed there. In I, gravity is a constant vector and
    // accelerations of a sensor that comes back to where it was average out, whatever the sensor
    // did in between; in the body frame the same filter would smear the rotation instead.
    const Eigen::Vector3d a_i = st.q_gyro * s.acc_mps2;
    const Eigen::Vector3d& a_i_lp = st.acc_lp.step(a_i, c.acc_lp, dt, params_.tau_acc_s);
    // Then into the earth frame by the current correction, and q_acc is turned by the smallest
    // rotation that brings it onto the vertical: the low-pass already did the smoothing, so the
    // correction itself is complete.
    Eigen::Vector3d a_e = st.q_acc * a_i_lp;
    const double n = a_e.norm();
    if (!(n > 1e-9)) return Eigen::Vector2d::Zero();
    a_e /= n;
    const double w = std::sqrt(std::max(0.0, 0.5 * (1.0 + a_e.z())));
    if (!(w > 1e-6)) {
        // Upside down relative to the estimate: a half turn about the earth x axis.
        st.q_acc = (Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0) * st.q_acc).normalized();
        return Eigen::Vector2d::Zero();
    }
    const Eigen::Quaterniond qc(w, 0.5 * a_e.y() / w, -0.5 * a_e.x() / w, 0.0);
    st.q_acc = (qc * st.q_acc).normalized();
    // The correction's rotation vector; one step's correction is tiny (its input is low-passed),
    // where 2 (x, y) is exact to third order in the angle.
    return Eigen::Vector2d(2.0 * qc.x(), 2.0 * qc.y());
}

void ReckonEstimator::estimate_bias(const Eigen::Matrix3d& r, const Eigen::Vector2d& correction_xy, bool at_rest,
                                    double dt, const ReckonCoefficients& c) noexcept {
    ReckonState& st = state_;
    // Gyro bias estimation (VQF): a random walk, observed at rest by the low-passed gyro and in
    // motion by the inclination correction. The motion measurement needs LP(R) and LP(R b_est)
    // through the accelerometer's filter, so those run at every sample.
    Eigen::Matrix<double, 6, 1> rows;
    rows << r.row(0).transpose(), r.row(1).transpose();
    const auto& r_lp = st.rotation_lp.step(rows, c.acc_lp, dt, params_.tau_acc_s);
    const auto& rb_lp = st.rotated_bias_lp.step(r.topRows<2>() * st.bias.bias_rads, c.acc_lp, dt, params_.tau_acc_s);

    // Both measurements come out of low-pass filters (0.5 s and more): the Kalman filter itself
    // loses nothing by running every kBiasUpdateInterval_s instead of every sample, with the
    // inclination corrections of the interval summed.
    st.bias_interval_s += dt;
    st.bias_correction_xy += correction_xy;
    if (st.bias_interval_s < kBiasUpdateInterval_s) return;
    const double t = st.bias_interval_s;
    const Eigen::Vector2d correction = st.bias_correction_xy;
    st.bias_interval_s = 0.0;
    st.bias_correction_xy.setZero();

    // The bias is a random walk that wanders by sigma_drift in the forgetting time: v = sigma_d^2 t / T
    // (VQF's process noise: 0.1 deg/s per 100 s). It used to be the prior (0.5 deg/s per 100 s),
    // 25 times the variance, which let the motion measurement below pull the estimate around
    // within seconds (BROAD trial 29: -0.2 -> -1.5 deg/s during fast motion, true -0.2, a heading
    // lag of bias error x tau_mag, 5-9 deg).
    // In motion the vertical earth-frame part of the bias is not observable from the
    // accelerometer; it is forgotten much more slowly so that what rest phases taught survives.
    const double sd = params_.bias_sigma_drift_rads;
    const double v = params_.bias_forgetting_time_s > 0.0 ? sd * sd * t / params_.bias_forgetting_time_s : 0.0;
    st.bias.predict(v, r.row(2).transpose(), at_rest ? 1.0 : params_.bias_vertical_forgetting_factor);

    // Successive low-passed values are not independent: one filter time constant carries about
    // one measurement of the stated noise, so a measurement every t seconds gets the variance
    // sigma^2 tau / t. The information per second, and so the behaviour, does not depend on the
    // sampling rate.
    if (at_rest) {
        // At rest the low-passed angular rate is the bias itself.
        const double sr = params_.bias_sigma_rest_rads;
        const double var = sr * sr * std::max(params_.rest.filter_tau_s, t) / t;
        for (int i = 0; i < 3; ++i) st.bias.correct(Eigen::Vector3d::Unit(i), st.rest.gyro_mean_rads()[i], var);
    } else if (params_.motion_bias_estimation && st.acc_lp.warm) {
        // In motion a residual bias e = b - b_est turns the strapdown frame at R e (earth frame);
        // the low-passed specific force follows that drift through the same filter, and the
        // correction takes it out, so correction / t = -LP(R e) in the horizontal plane. LP is
        // linear, so: LP(R) b = LP(R b_est) - correction / t, a linear measurement of b.
        // Its error is not sensor noise but whatever non-gravitational specific force survives
        // the low-pass in I (centripetal force of a lever arm, gyro scale error smearing I): it
        // is correlated over the motion's own time scale, seconds, so it must be averaged over
        // far longer. VQF's noise does that: with r = s^4 / v + s^2 the estimate settles at std
        // s under continuous motion, with a time constant of about T s / sigma_d (100 s).
        // (Before: one measurement of std s per tau_acc, a 3.5 s time constant.)
        const double sm2 = params_.bias_sigma_motion_rads * params_.bias_sigma_motion_rads;
        const double var = v > 0.0 ? sm2 * sm2 / v + sm2 : sm2 * std::max(params_.tau_acc_s, t) / t;
        const Eigen::Vector2d z = rb_lp - correction / t;
        st.bias.correct(r_lp.head<3>(), z.x(), var);
        st.bias.correct(r_lp.tail<3>(), z.y(), var);
    }
    st.bias.clip(params_.bias_clip_rads);
}

void ReckonEstimator::correct_heading(const ImuSample& s, const Eigen::Matrix3d& r6, const Eigen::Vector3d& omega,
                                      double dt) noexcept {
    ReckonState& st = state_;
    // Every magnetometer time constant (detector low-pass and timers, reference and delay
    // filters, heading gain) counts the time since the previous reading: with a reading on every
    // n-th IMU sample, the IMU step would stretch them n times. The first reading after reset()
    // has no previous one and counts as one IMU step.
    const double dt_mag = st.mag_interval_s > 0.0 ? st.mag_interval_s : dt;
    st.mag_interval_s = 0.0;
    const ReckonMagCoefficients& c = mag_coefficients_for(dt_mag);

    // The field in the earth frame of the 6D estimate: its horizontal direction gives the heading
    // offset, its angle to the horizontal (dip) and its norm tell a homogeneous field from a
    // disturbed one, independently of any heading error (VQF: magnetometer heading correction).
    const Eigen::Vector3d m_measured_e = r6 * *s.mag_uT;
    const Eigen::Vector3d omega_e = r6 * omega;
    // The reading is older than the gyro's: turn it forward by the rotation since it was taken,
    // theta = -omega_E d (our addition to VQF, see MagDelayEstimator). Second-order Rodrigues:
    // theta is at most a few degrees.
    const Eigen::Vector3d theta = -mag_delay_s() * omega_e;
    const Eigen::Vector3d txm = theta.cross(m_measured_e);
    const Eigen::Vector3d m_e = m_measured_e + txm + 0.5 * theta.cross(txm);
    const double norm = m_e.norm();
    double factor = 1.0;
    if (params_.mag_disturbance_rejection) {
        const double dip = fast_asin(std::clamp(m_e.z() / norm, -1.0, 1.0));
        factor = st.mag.update(norm, dip, omega_e.norm(), dt_mag, params_.mag, c.mag_current_lp, c.k_mag_ref);
    }
    if (factor <= 0.0) {
        st.flags.mag_ignored = true;
        return;
    }
    if (params_.mag_delay_estimation && !st.mag.disturbed) {
        st.mag_delay.update(m_measured_e / m_measured_e.norm(), omega_e, dt_mag, params_.mag_delay, c.k_mag_ref);
    }

    // Magnetic north is +y. The field turned by the current offset delta points at +y when delta
    // is right; its remaining angle is the disagreement, in (-pi, pi].
    const double hw = st.q_heading.w(), hz = st.q_heading.z();
    const double cos_d = hw * hw - hz * hz, sin_d = 2.0 * hw * hz;
    const double disagreement =
        small_atan2(cos_d * m_e.x() - sin_d * m_e.y(), sin_d * m_e.x() + cos_d * m_e.y());
    double k = c.k_mag;
    if (st.heading_init_samples >= 0) {
        // At the start delta is the plain mean of the readings so far (gain 1/n) until that falls
        // below the steady gain: fast initial convergence, then a fixed time constant.
        ++st.heading_init_samples;
        const double k_init = 1.0 / st.heading_init_samples;
        if (k_init <= k) {
            st.heading_init_samples = -1;
        } else {
            k = k_init;
        }
    }
    // delta += factor k disagreement, kept as the quaternion q_z(delta).
    const double step = factor * k * disagreement;
    double ch = 1.0, sh = 0.5;
    half_angle(step * step, ch, sh);
    sh *= step;
    const double w = ch * hw - sh * hz, z = ch * hz + sh * hw;
    const double inv = 1.0 / std::sqrt(w * w + z * z);
    st.q_heading = Eigen::Quaterniond(w * inv, 0.0, 0.0, z * inv);
}

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

constexpr ParamSpec kReckonParams[] = {
    {"tau_acc", "s", 3.0, 3.0, 0.0, 100.0, "time constant of the accelerometer low-pass (inclination correction)"},
    {"tau_mag", "s", 9.0, 9.0, 0.0, 1000.0, "time constant of the heading correction"},
    {"rest_bias", "1", 1.0, 1.0, 0.0, 1.0, "1: estimate the gyro bias at rest"},
    {"motion_bias", "1", 1.0, 1.0, 0.0, 1.0, "1: estimate the gyro bias in motion"},
    {"mag_rejection", "1", 1.0, 1.0, 0.0, 1.0, "1: reject the magnetometer while it is disturbed"},
    {"bias_sigma_init", "rad/s", 0.5 * kDeg, 0.5 * kDeg, 0.0, 1.0, "prior std of the gyro bias"},
    {"bias_forgetting_time", "s", 100.0, 100.0, 1.0, 1e6, "the bias wanders by bias_sigma_drift in this time"},
    {"bias_sigma_drift", "rad/s", 0.1 * kDeg, 0.1 * kDeg, 1e-6, 1.0, "how far the true bias wanders in bias_forgetting_time"},
    {"bias_sigma_motion", "rad/s", 0.1 * kDeg, 0.1 * kDeg, 1e-6, 1.0, "std the bias estimate settles at in continuous motion"},
    {"bias_sigma_rest", "rad/s", 0.03 * kDeg, 0.03 * kDeg, 1e-6, 1.0, "noise of the rest bias measurement"},
    {"rest_gyro_threshold", "rad/s", 2.0 * kDeg, 2.0 * kDeg, 0.0, 1.0, "rest: gyro deviation and magnitude"},
    {"rest_acc_threshold", "m/s^2", 0.5, 0.5, 0.0, 10.0, "rest: specific-force deviation"},
    {"mag_norm_threshold", "1", 0.1, 0.1, 0.0, 1.0, "accepted relative deviation of the field norm"},
    {"mag_dip_threshold", "rad", 10.0 * kDeg, 10.0 * kDeg, 0.0, 1.6, "accepted deviation of the dip angle"},
    {"mag_delay_estimation", "1", 1.0, 1.0, 0.0, 1.0, "1: estimate the magnetometer's delay behind the gyro"},
    {"mag_delay", "s", 0.0, 0.0, -0.05, 0.1, "magnetometer delay: the prior (estimating) or the value used (not)"},
};

}  // namespace

EstimatorInfo reckon_registration() {
    EstimatorInfo info;
    info.name = "reckon";
    info.citation = "after Laidig, Seel, VQF, Information Fusion 91 (2023) 187-204";
    info.recursive = true;
    info.gyro = SensorUse::required;
    info.magnetometer = SensorUse::optional;
    info.params = kReckonParams;
    info.make = [](const ParamValues& v, bool use_mag) -> std::unique_ptr<Estimator> {
        ReckonParams p;
        p.use_magnetometer = use_mag;
        p.tau_acc_s = v.at("tau_acc");
        p.tau_mag_s = v.at("tau_mag");
        p.rest_bias_estimation = v.at("rest_bias") >= 0.5;
        p.motion_bias_estimation = v.at("motion_bias") >= 0.5;
        p.mag_disturbance_rejection = v.at("mag_rejection") >= 0.5;
        p.bias_sigma_init_rads = v.at("bias_sigma_init");
        p.bias_forgetting_time_s = v.at("bias_forgetting_time");
        p.bias_sigma_drift_rads = v.at("bias_sigma_drift");
        p.bias_sigma_motion_rads = v.at("bias_sigma_motion");
        p.bias_sigma_rest_rads = v.at("bias_sigma_rest");
        p.rest.gyro_threshold_rads = v.at("rest_gyro_threshold");
        p.rest.acc_threshold_mps2 = v.at("rest_acc_threshold");
        p.mag.norm_threshold = v.at("mag_norm_threshold");
        p.mag.dip_threshold_rad = v.at("mag_dip_threshold");
        p.mag_delay_estimation = v.at("mag_delay_estimation") >= 0.5;
        p.mag_delay.prior_s = v.at("mag_delay");
        return std::make_unique<ReckonEstimator>(p);
    };
    return info;
}

}  // namespace reckon
