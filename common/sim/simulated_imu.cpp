#include "common/sim/simulated_imu.hpp"

#include "common/sim/splitmix64.hpp"
#include <algorithm>
#include <cmath>
#include <numbers>

namespace reckon::sim {
namespace {

constexpr std::uint64_t kUnitStream = 0x756e6974ULL;     // "unit"
constexpr std::uint64_t kDriftStream = 0x6472696674ULL;  // "drift"

// Uniform on [-bound, bound] from the generator's top 53 bits: the same numbers with every
// standard library (std::uniform_real_distribution's algorithm is the library's choice).
double symmetric(std::mt19937_64& g, double bound) {
    const double u = static_cast<double>(g() >> 11) * 0x1p-53;
    return bound * (2.0 * u - 1.0);
}

Eigen::Vector3d symmetric3(std::mt19937_64& g, const Eigen::Vector3d& bound) {
    const double x = symmetric(g, bound.x()), y = symmetric(g, bound.y()), z = symmetric(g, bound.z());
    return {x, y, z};
}

// Identity plus off-diagonal terms uniform on +-bound (cross-axis sensitivity).
Eigen::Matrix3d cross_axis(std::mt19937_64& g, double bound) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            if (r != c) m(r, c) = symmetric(g, bound);
        }
    }
    return m;
}

Eigen::Vector3d normal3(std::mt19937_64& g, std::normal_distribution<double>& n, double sigma) {
    if (sigma <= 0.0) return Eigen::Vector3d::Zero();
    const double x = n(g), y = n(g), z = n(g);
    return sigma * Eigen::Vector3d(x, y, z);
}

// The calibrated residuals come first from the main stream, as they always have, so that the
// calibrated preset's samples do not change when the other per-unit errors are added.
struct Residuals {
    Eigen::Vector3d gyro_bias_rads, acc_bias_mps2, acc_scale;
};
Residuals draw_residuals(const ImuErrorModel& m, std::mt19937_64& g, std::normal_distribution<double>& n) {
    Residuals r;
    r.gyro_bias_rads = normal3(g, n, m.gyro_residual_bias_sigma_rads);
    r.acc_bias_mps2 = normal3(g, n, m.acc_residual_bias_sigma_mps2);
    r.acc_scale = Eigen::Vector3d::Ones() + normal3(g, n, m.acc_scale_error_sigma);
    return r;
}

// The tolerances from a stream of their own, every draw made whatever its bound (zero included),
// so that changing one tolerance leaves the others' values alone.
UnitErrors combine(const ImuErrorModel& m, const Residuals& r, std::uint64_t seed) {
    std::mt19937_64 g(splitmix64(seed ^ kUnitStream));
    UnitErrors u;
    u.gyro_bias_rads = r.gyro_bias_rads + symmetric3(g, Eigen::Vector3d::Constant(m.gyro_bias_tolerance_rads));
    u.acc_bias_mps2 = r.acc_bias_mps2 + symmetric3(g, m.acc_bias_tolerance_mps2);
    const Eigen::Vector3d gyro_scale = Eigen::Vector3d::Ones() + symmetric3(g, Eigen::Vector3d::Constant(m.gyro_scale_tolerance));
    const Eigen::Vector3d acc_scale = Eigen::Vector3d::Ones() + symmetric3(g, Eigen::Vector3d::Constant(m.acc_scale_tolerance));
    const Eigen::Matrix3d gyro_cross = cross_axis(g, m.gyro_cross_axis_tolerance);
    const Eigen::Matrix3d acc_cross = cross_axis(g, m.acc_cross_axis_tolerance);
    u.gyro_matrix = gyro_scale.asDiagonal() * gyro_cross;
    u.acc_matrix = Eigen::Matrix3d(r.acc_scale.asDiagonal()) * (acc_scale.asDiagonal() * acc_cross);
    u.mag_hard_iron_uT = symmetric3(g, Eigen::Vector3d::Constant(m.mag_hard_iron_tolerance_uT));
    const Eigen::Vector3d diag = symmetric3(g, Eigen::Vector3d::Constant(m.mag_soft_iron_scale_tolerance));
    const double xy = symmetric(g, m.mag_soft_iron_coupling_tolerance);
    const double xz = symmetric(g, m.mag_soft_iron_coupling_tolerance);
    const double yz = symmetric(g, m.mag_soft_iron_coupling_tolerance);
    u.mag_soft_iron = Eigen::Matrix3d::Identity();
    u.mag_soft_iron.diagonal() += diag;
    u.mag_soft_iron(0, 1) = u.mag_soft_iron(1, 0) = xy;
    u.mag_soft_iron(0, 2) = u.mag_soft_iron(2, 0) = xz;
    u.mag_soft_iron(1, 2) = u.mag_soft_iron(2, 1) = yz;
    return u;
}

// The 16-bit ADC: whole counts, saturating at the ends of the range.
double adc(double v, double lsb, double min_counts, double max_counts) {
    return std::clamp(std::round(v / lsb), min_counts, max_counts) * lsb;
}

Eigen::Vector3d adc(const Eigen::Vector3d& v, double lsb, double min_counts, double max_counts) {
    return {adc(v.x(), lsb, min_counts, max_counts), adc(v.y(), lsb, min_counts, max_counts),
            adc(v.z(), lsb, min_counts, max_counts)};
}

}  // namespace

UnitErrors draw_unit_errors(const ImuErrorModel& errors, std::uint64_t seed) {
    std::mt19937_64 g(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    return combine(errors, draw_residuals(errors, g, n), seed);
}

SimulatedImu::SimulatedImu(GroundPath path, const ImuErrorModel& errors, double rate_hz, std::uint64_t seed,
                           const RollingVibration& vibration)
    : SimulatedImu(std::make_shared<const GroundPath>(std::move(path)), errors, rate_hz, seed, vibration) {}

SimulatedImu::SimulatedImu(std::shared_ptr<const Trajectory> trajectory, const ImuErrorModel& errors, double rate_hz,
                           std::uint64_t seed, const RollingVibration& vibration)
    : trajectory_(std::move(trajectory)),
      errors_(errors),
      vibration_(vibration),
      rate_hz_(rate_hz),
      rng_(seed),
      drift_rng_(splitmix64(seed ^ kDriftStream)) {
    // Per-unit constants are drawn first, so they depend on the seed alone, not on the rate or
    // the trajectory.
    unit_ = combine(errors_, draw_residuals(errors_, rng_, unit_normal_), seed);
    std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
    for (auto& sensor : phases_rad_) {
        for (auto& axis : sensor) {
            for (double& p : axis) p = phase(rng_);
        }
    }
}

Eigen::Vector3d SimulatedImu::vibration(double t_s, int sensor) const {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int axis = 0; axis < 3; ++axis) {
        for (int k = 0; k < 3; ++k) {
            v[axis] += std::sin(2.0 * std::numbers::pi * vibration_.frequencies_hz[k] * t_s + phases_rad_[sensor][axis][k]);
        }
    }
    return v / 3.0;
}

Eigen::Vector3d SimulatedImu::gaussian(double sigma) { return normal3(rng_, unit_normal_, sigma); }

Eigen::Vector3d SimulatedImu::drift_step(double sigma) { return normal3(drift_rng_, drift_normal_, sigma); }

ImuSample SimulatedImu::next() {
    ImuSample s;
    s.t_s = static_cast<double>(index_) / rate_hz_;
    truth_ = trajectory_->at(s.t_s);

    // The bias random walk: zero at the first sample, then a step of sigma * sqrt(dt) each.
    if (index_ > 0) {
        const double sqrt_dt = std::sqrt(1.0 / rate_hz_);
        gyro_drift_rads_ += drift_step(errors_.gyro_bias_random_walk_rads_per_s_sqrt_s * sqrt_dt);
        acc_drift_mps2_ += drift_step(errors_.acc_bias_random_walk_mps2_per_sqrt_s * sqrt_dt);
    }
    ++index_;

    // White noise seen through the DLPF: its variance is density^2 times the bandwidth, which the
    // sampling cannot exceed (the driver sets the DLPF at or below Nyquist).
    const double nyquist_hz = 0.5 * rate_hz_;
    const double gyro_sigma =
        errors_.gyro_noise_density_rads_per_sqrt_hz * std::sqrt(std::min(errors_.gyro_dlpf_bandwidth_hz, nyquist_hz));
    const double acc_sigma =
        errors_.acc_noise_density_mps2_per_sqrt_hz * std::sqrt(std::min(errors_.acc_dlpf_bandwidth_hz, nyquist_hz));

    const Eigen::Quaterniond q_world_to_body = truth_.q_body_to_enu.conjugate();
    const Eigen::Vector3d specific_force =
        q_world_to_body * (truth_.acc_mps2 + Eigen::Vector3d(0.0, 0.0, errors_.gravity_mps2));
    const double shake = trajectory_->on_wheels() && vibration_.full_at_speed_mps > 0.0
                             ? std::min(1.0, truth_.vel_mps.norm() / vibration_.full_at_speed_mps)
                             : 0.0;
    const Eigen::Vector3d acc_vibration = shake * vibration_.acc_amplitude_mps2 * vibration(s.t_s, 0);
    const Eigen::Vector3d gyro_vibration = shake * vibration_.gyro_amplitude_rads * vibration(s.t_s, 1);

    s.gyro_rads = unit_.gyro_matrix * (truth_.gyro_rads + gyro_vibration) + unit_.gyro_bias_rads + gyro_drift_rads_ +
                  gaussian(gyro_sigma);
    s.acc_mps2 = unit_.acc_matrix * (specific_force + acc_vibration) + unit_.acc_bias_mps2 + acc_drift_mps2_ +
                 gaussian(acc_sigma);
    if (errors_.adc) {
        s.gyro_rads = adc(s.gyro_rads, errors_.gyro_lsb_rads(), -32768.0, 32767.0);
        s.acc_mps2 = adc(s.acc_mps2, errors_.acc_lsb_mps2(), -32768.0, 32767.0);
    }

    // The AK8963 measures at its own rate: a sample carries a reading only when a new one is
    // ready. Hard and soft iron belong to the board, so they act in the body frame; the ADC
    // works on the chip's own axes.
    const auto mag_tick = static_cast<std::int64_t>(std::floor(s.t_s * errors_.mag_rate_hz + 1e-9));
    if (mag_tick != last_mag_tick_) {
        last_mag_tick_ = mag_tick;
        // A disturbing field is outside the board like the earth's, so the board's soft iron
        // bends it too; the motor cable's field rides with the board (body frame).
        const Eigen::Vector3d external =
            mag_env_ ? Eigen::Vector3d(q_world_to_body * (errors_.mag_field_enu_uT + mag_env_->world_field_uT(truth_.pos_m)) +
                                       mag_env_->body_field_uT(truth_, trajectory_->on_wheels()))
                     : Eigen::Vector3d(q_world_to_body * errors_.mag_field_enu_uT);
        const Eigen::Vector3d body = unit_.mag_soft_iron * external + unit_.mag_hard_iron_uT + gaussian(errors_.mag_noise_uT);
        Eigen::Vector3d chip = body_to_ak8963(body);
        if (errors_.adc) chip = adc(chip, errors_.mag_lsb_uT(), -errors_.mag_max_counts(), errors_.mag_max_counts());
        s.mag_uT = errors_.mag_axes == MagAxes::chip ? chip : ak8963_to_body(chip);
    }
    return s;
}

}  // namespace reckon::sim
