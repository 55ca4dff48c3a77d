#include "common/wire/v1_position.hpp"

#include "common/wire/varint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace reckon::wire::v1 {
namespace {

std::int32_t to_cm(double m) noexcept {
    if (!std::isfinite(m)) return 0;
    const double cm = std::round(m * 100.0);
    constexpr double lim = std::numeric_limits<std::int32_t>::max();
    return static_cast<std::int32_t>(std::clamp(cm, -lim, lim));
}

bool fits_i32(std::int64_t v) noexcept {
    return v >= std::numeric_limits<std::int32_t>::min() && v <= std::numeric_limits<std::int32_t>::max();
}

}  // namespace

WireFix to_wire(const Fix& f) noexcept {
    WireFix w;
    const double t = std::isfinite(f.t_s) ? std::round(f.t_s * 100.0) : 0.0;
    w.t_10ms = static_cast<std::uint32_t>(std::clamp(t, 0.0, 4294967295.0));
    w.x_cm = to_cm(f.pos_m.x());
    w.y_cm = to_cm(f.pos_m.y());
    w.z_cm = to_cm(f.pos_m.z());
    const Eigen::Quaterniond& q = f.q_body_to_enu;
    // Yaw of the body x axis in the world frame (the ZYX Euler yaw).
    double yaw = std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
    if (!std::isfinite(yaw)) yaw = 0.0;
    const long steps = std::lround(yaw / (2.0 * std::numbers::pi) * 256.0);
    w.heading = static_cast<std::uint8_t>(((steps % 256) + 256) % 256);
    w.stationary = f.stationary;
    return w;
}

std::vector<Fix> to_fixes(std::uint16_t node_id, const PositionBatch& b) {
    std::vector<Fix> out;
    out.reserve(b.fixes.size());
    for (const WireFix& w : b.fixes) {
        Fix f;
        f.node_id = node_id;
        f.track_id = b.track_id;
        f.seq = w.t_10ms;
        f.t_s = w.t_10ms / 100.0;
        f.pos_m = Eigen::Vector3d(w.x_cm, w.y_cm, w.z_cm) / 100.0;
        const double yaw = w.heading / 256.0 * 2.0 * std::numbers::pi;
        f.q_body_to_enu = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
        f.stationary = w.stationary;
        f.recording = b.recording;
        out.push_back(f);
    }
    for (std::size_t i = 0; i < out.size() && out.size() > 1; ++i) {
        const std::size_t a = i == 0 ? 0 : i - 1, c = i == 0 ? 1 : i;
        out[i].vel_mps = (out[c].pos_m - out[a].pos_m) / (out[c].t_s - out[a].t_s);
    }
    return out;
}

std::vector<std::uint8_t> encode_position_batch(const PositionBatch& b) {
    if (b.fixes.empty()) throw std::invalid_argument("position batch: no fixes");
    std::vector<std::uint8_t> out;
    const WireFix& k = b.fixes.front();
    put_varint(out, (static_cast<std::uint64_t>(b.track_id) << 2) | (b.recording ? 2u : 0u) | (k.stationary ? 1u : 0u));
    if (b.key_time_wrapped) {
        out.push_back(static_cast<std::uint8_t>(k.t_10ms));
        out.push_back(static_cast<std::uint8_t>(k.t_10ms >> 8));
    } else {
        put_varint(out, k.t_10ms);
    }
    put_svarint(out, k.x_cm);
    put_svarint(out, k.y_cm);
    put_svarint(out, k.z_cm);
    out.push_back(k.heading);
    std::int64_t dt = kDefaultInterval10ms;
    for (std::size_t i = 1; i < b.fixes.size(); ++i) {
        const WireFix& p = b.fixes[i - 1];
        const WireFix& pp = b.fixes[i == 1 ? 0 : i - 2];
        const WireFix& f = b.fixes[i];
        if (f.t_10ms <= p.t_10ms) throw std::invalid_argument("position batch: fix times must increase");
        // Constant-velocity prediction; the first delta fix predicts standing still.
        auto residual = [](std::int64_t now, std::int64_t prev, std::int64_t prevprev) { return now - (2 * prev - prevprev); };
        put_svarint(out, residual(f.x_cm, p.x_cm, pp.x_cm));
        put_svarint(out, residual(f.y_cm, p.y_cm, pp.y_cm));
        const std::int64_t ddz = residual(f.z_cm, p.z_cm, pp.z_cm);
        const std::int64_t new_dt = static_cast<std::int64_t>(f.t_10ms) - p.t_10ms;
        const bool dt_follows = new_dt != dt, heading_follows = f.heading != p.heading;
        put_varint(out, (zigzag_encode(ddz) << 3) | (dt_follows ? 4u : 0u) | (heading_follows ? 2u : 0u) |
                            (f.stationary ? 1u : 0u));
        if (dt_follows) put_varint(out, static_cast<std::uint64_t>(new_dt));
        if (heading_follows) out.push_back(f.heading);
        dt = new_dt;
    }
    return out;
}

std::error_code decode_position_batch(std::span<const std::uint8_t> payload, PositionBatch& out,
                                      bool key_time_wrapped) {
    VarReader r(payload);
    PositionBatch b;
    b.key_time_wrapped = key_time_wrapped;
    const auto a = r.varint(3);
    if (!a) return r.at_end() ? WireError::too_short : WireError::bad_value;
    if ((*a >> 2) > 0xFFFF) return WireError::bad_value;
    b.track_id = static_cast<std::uint16_t>(*a >> 2);
    b.recording = (*a & 2) != 0;
    WireFix k;
    k.stationary = (*a & 1) != 0;
    if (key_time_wrapped) {
        const auto t = r.u16();
        if (!t) return WireError::too_short;
        k.t_10ms = *t;
    } else {
        const auto t = r.varint(5);
        if (!t) return r.at_end() ? WireError::too_short : WireError::bad_value;
        if (*t > 0xFFFFFFFFu) return WireError::bad_value;
        k.t_10ms = static_cast<std::uint32_t>(*t);
    }
    std::int32_t* key_pos[3] = {&k.x_cm, &k.y_cm, &k.z_cm};
    for (std::int32_t* c : key_pos) {
        const auto v = r.svarint(5);
        if (!v) return r.at_end() ? WireError::too_short : WireError::bad_value;
        if (!fits_i32(*v)) return WireError::bad_value;
        *c = static_cast<std::int32_t>(*v);
    }
    const auto h = r.u8();
    if (!h) return WireError::too_short;
    k.heading = *h;
    b.fixes.push_back(k);
    std::int64_t dt = kDefaultInterval10ms;
    while (!r.at_end()) {
        const WireFix& p = b.fixes.back();
        const WireFix& pp = b.fixes.size() == 1 ? p : b.fixes[b.fixes.size() - 2];
        const auto ddx = r.svarint(5);
        if (!ddx) return r.at_end() ? WireError::too_short : WireError::bad_value;
        const auto ddy = r.svarint(5);
        if (!ddy) return r.at_end() ? WireError::too_short : WireError::bad_value;
        const auto tail = r.varint(6);
        if (!tail) return r.at_end() ? WireError::too_short : WireError::bad_value;
        WireFix f;
        const std::int64_t x = 2 * std::int64_t{p.x_cm} - pp.x_cm + *ddx;
        const std::int64_t y = 2 * std::int64_t{p.y_cm} - pp.y_cm + *ddy;
        const std::int64_t z = 2 * std::int64_t{p.z_cm} - pp.z_cm + zigzag_decode(*tail >> 3);
        if (!fits_i32(x) || !fits_i32(y) || !fits_i32(z)) return WireError::bad_value;
        f.x_cm = static_cast<std::int32_t>(x);
        f.y_cm = static_cast<std::int32_t>(y);
        f.z_cm = static_cast<std::int32_t>(z);
        f.stationary = (*tail & 1) != 0;
        if (*tail & 4) {
            const auto v = r.varint(5);
            if (!v) return r.at_end() ? WireError::too_short : WireError::bad_value;
            // Canonical: a dt is sent only when it changes, and time moves forward.
            if (*v == 0 || static_cast<std::int64_t>(*v) == dt) return WireError::bad_value;
            dt = static_cast<std::int64_t>(*v);
        }
        if (*tail & 2) {
            const auto hd = r.u8();
            if (!hd) return WireError::too_short;
            if (*hd == p.heading) return WireError::bad_value;
            f.heading = *hd;
        } else {
            f.heading = p.heading;
        }
        const std::int64_t tf = std::int64_t{p.t_10ms} + dt;
        if (tf > 0xFFFFFFFF) return WireError::bad_value;
        f.t_10ms = static_cast<std::uint32_t>(tf);
        b.fixes.push_back(f);
    }
    out = std::move(b);
    return {};
}

bool resolve_wrapped_time(PositionBatch& b, std::uint32_t reference_10ms) noexcept {
    if (!b.key_time_wrapped) return true;
    if (b.fixes.empty()) return false;
    const std::int64_t low = b.fixes.front().t_10ms & 0xFFFF;
    // The signed distance from the reference's low 16 bits to the key's, in -32768..32767.
    std::int64_t d = (low - (std::int64_t{reference_10ms} & 0xFFFF)) & 0xFFFF;
    if (d >= 0x8000) d -= 0x10000;
    const std::int64_t shift = std::int64_t{reference_10ms} + d - b.fixes.front().t_10ms;
    if (std::int64_t{b.fixes.front().t_10ms} + shift < 0 || std::int64_t{b.fixes.back().t_10ms} + shift > 0xFFFFFFFF)
        return false;
    for (WireFix& f : b.fixes) f.t_10ms = static_cast<std::uint32_t>(std::int64_t{f.t_10ms} + shift);
    b.key_time_wrapped = false;
    return true;
}

}  // namespace reckon::wire::v1
