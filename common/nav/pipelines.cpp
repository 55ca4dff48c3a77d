#include "common/nav/pipelines.hpp"

#include "common/fusion/default_estimator.hpp"
#include "common/nav/gyro_bias_from_rests.hpp"
#include "common/nav/thesis_navigator.hpp"

#include <algorithm>

namespace reckon {

std::optional<Vehicle> parse_vehicle(std::string_view name) {
    if (name == "board") return Vehicle::board;
    if (name == "foot") return Vehicle::foot;
    if (name == "free") return Vehicle::free;
    return std::nullopt;
}

std::string_view vehicle_name(Vehicle v) {
    switch (v) {
        case Vehicle::board: return "board";
        case Vehicle::foot: return "foot";
        case Vehicle::free: return "free";
    }
    return "free";
}

NavigatorParams strapdown_params(Vehicle v, double sample_rate_hz) {
    NavigatorParams p;
    p.sample_rate_hz = sample_rate_hz;
    switch (v) {
        case Vehicle::board:
            p.ground_vehicle_constraint = true;
            // Boards and scooters stand on level ground (the constraint above assumes it too):
            // up to 0.1 rad (5.7 deg) at the start is the accelerometer's offset, more is a slope.
            p.level_start_max_tilt_rad = 0.1;
            // The window test is blind to a steady push and to a smooth one until it varies
            // within the window: a board eased off from rest is seen up to about two windows
            // late, and a smooth stop looks still up to a window before the board has stopped
            // (docs/notes-board.md measures both on the independent simulator's truth). So the
            // onset integrates two windows again, with an attitude no push has aided; the stop
            // closes its segment a window after the test says still; and every rest-learnt
            // quantity comes from samples the rest is confirmed for.
            p.onset_lookback_s = 2.0 * p.zero_velocity.window_s;
            p.stop_settle_s = p.zero_velocity.window_s;
            p.learn_from_confirmed_rest = true;
            // Level ground: between stops the board turns about the vertical only (the gyro's
            // pitch and roll rates are the sway and vibration about a level mean), and at rest a
            // single-sample attitude is averaged over the rest.
            p.hold_tilt_in_motion = true;
            p.average_rest_attitude = true;
            break;
        case Vehicle::foot: {
            // A stance lasts from a fifth of a second (running) to most of a second (shuffling),
            // and how still the foot gets in it depends on the gait: GaitZeroVelocityDetector
            // sets its threshold from the stride itself (docs/notes-foot.md). No speed or push
            // plausibility (a foot does stop that fast), and a short aiding delay so that
            // stances aid the attitude at all.
            const GaitZeroVelocityParams gait{};
            p.gait_zero_velocity = gait;
            p.zero_velocity.window_s = gait.window_s;  // the onset look-back spans the same window
            // A foot at stance still rolls slightly, so stances do not teach the gyro bias: that
            // comes from the rest the walk starts in.
            p.gyro_bias_learning_rate = 0.0;
            p.max_speed_at_stop_mps = 1e9;
            p.max_linear_acc_at_stop_mps2 = 1e9;
            p.aiding_delay_s = 0.03;
            p.de_drift = true;
            break;
        }
        case Vehicle::free:
            break;
    }
    return p;
}

std::string_view default_estimator_for(Vehicle v, bool use_magnetometer) noexcept {
    return v == Vehicle::board && use_magnetometer ? std::string_view("tilt") : kDefaultEstimator;
}

std::unique_ptr<NavPipeline> make_pipeline(std::string_view nav, std::unique_ptr<Estimator> estimator, Vehicle v,
                                           double sample_rate_hz, const Eigen::Quaterniond& mounting,
                                           double gyro_bias_prior_sigma_rads) {
    if (nav == "thesis") return std::make_unique<ThesisNavigator>(std::move(estimator), sample_rate_hz, mounting);
    if (nav == "strapdown") {
        NavigatorParams p = strapdown_params(v, sample_rate_hz);
        p.mounting = mounting;
        p.gyro_bias_prior_sigma_rads = gyro_bias_prior_sigma_rads;
        return std::make_unique<Navigator>(std::move(estimator), p);
    }
    return nullptr;
}

std::optional<GyroBiasSource> parse_gyro_bias_source(std::string_view name) {
    if (name == "start") return GyroBiasSource::start;
    if (name == "rests") return GyroBiasSource::rests;
    return std::nullopt;
}

GyroBiasSource default_gyro_bias_source(Vehicle v) noexcept {
    return v == Vehicle::foot ? GyroBiasSource::rests : GyroBiasSource::start;
}

std::vector<NavState> navigate_offline(std::string_view nav, std::unique_ptr<Estimator> estimator, Vehicle v,
                                       std::vector<ImuSample> samples, GyroBiasSource source,
                                       const Eigen::Quaterniond& mounting, double gyro_bias_prior_sigma_rads,
                                       std::optional<double> sample_rate_hz) {
    const double rate_hz = sample_rate_hz ? *sample_rate_hz : estimate_rate_hz(samples);
    if (source == GyroBiasSource::rests && nav == "strapdown") {
        NavigatorParams p = strapdown_params(v, rate_hz);
        p.mounting = mounting;
        p.gyro_bias_prior_sigma_rads = gyro_bias_prior_sigma_rads;
        if (const auto bias = gyro_bias_from_rests(samples, p, gyro_bias_prior_sigma_rads)) {
            for (ImuSample& s : samples) s.gyro_rads -= bias->at(s.t_s);  // sensor frame, as the rests read it
            p.learn_starting_rest_gyro_bias = false;
            Navigator navigator(std::move(estimator), p);
            return navigate_recording(navigator, samples);
        }
    }
    auto pipeline = make_pipeline(nav, std::move(estimator), v, rate_hz, mounting, gyro_bias_prior_sigma_rads);
    if (!pipeline) return {};
    return navigate_recording(*pipeline, samples);
}

double estimate_rate_hz(const std::vector<ImuSample>& samples) {
    std::vector<double> dts;
    for (std::size_t i = 1; i < samples.size(); ++i) {
        const double dt = samples[i].t_s - samples[i - 1].t_s;
        if (dt > 0.0) dts.push_back(dt);
    }
    if (dts.empty()) return 20.0;
    std::nth_element(dts.begin(), dts.begin() + static_cast<std::ptrdiff_t>(dts.size() / 2), dts.end());
    return 1.0 / dts[dts.size() / 2];
}

std::vector<NavState> navigate_recording(NavPipeline& pipeline, const std::vector<ImuSample>& samples) {
    std::vector<NavState> track;
    track.reserve(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const double dt = i == 0 ? 0.0 : samples[i].t_s - samples[i - 1].t_s;
        const NavState& s = pipeline.update(samples[i], dt);
        if (const auto c = pipeline.last_correction()) {
            // The pipeline took v T / 2 off its current position; give each earlier point of the
            // segment its share of the linearly grown velocity error: v (t - t0)^2 / (2 T).
            const double span = c->end_t_s - c->start_t_s;
            if (span > 0.0) {
                for (auto it = track.rbegin(); it != track.rend() && it->t_s > c->start_t_s; ++it) {
                    const double u = it->t_s - c->start_t_s;
                    it->pos_m -= c->velocity_error_mps * (u * u / (2.0 * span));
                    it->vel_mps -= c->velocity_error_mps * (u / span);
                }
            }
        }
        track.push_back(s);
    }
    return track;
}

}  // namespace reckon
