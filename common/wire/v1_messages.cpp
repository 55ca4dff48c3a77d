#include "common/wire/v1_messages.hpp"

#include "common/wire/varint.hpp"

#include <stdexcept>

namespace reckon::wire::v1 {
namespace {

constexpr std::uint64_t kU32Max = 0xFFFFFFFFu;

// The status frame's flags byte (docs/wire-format.md).
constexpr unsigned kStatusRecording = 1u;
constexpr unsigned kStatusBattery = 2u;
constexpr unsigned kStatusMag = 4u;            ///< the magnetometer block (one varint) follows the counters
constexpr unsigned kStatusMagDisturbed = 8u;   ///< the newest reading was rejected (only with kStatusMag)

/// Reads a varint of at most 32 bits into `out`; the error to return otherwise.
std::error_code read_u32(VarReader& r, std::uint32_t& out) {
    const auto v = r.varint(5);
    if (!v) return r.at_end() ? WireError::too_short : WireError::bad_value;
    if (*v > kU32Max) return WireError::bad_value;
    out = static_cast<std::uint32_t>(*v);
    return {};
}

bool has_argument(CommandCode c) noexcept {
    return c == CommandCode::set_fix_interval || c == CommandCode::set_estimator;
}

}  // namespace

std::vector<std::uint8_t> encode_status(const StatusReport& s) {
    if (s.battery_percent && *s.battery_percent > 100) throw std::invalid_argument("status: battery above 100 %");
    std::vector<std::uint8_t> out;
    out.push_back(static_cast<std::uint8_t>((s.recording ? kStatusRecording : 0u) | (s.battery_percent ? kStatusBattery : 0u) |
                                            (s.mag ? kStatusMag : 0u) | (s.mag && s.mag->disturbed ? kStatusMagDisturbed : 0u)));
    if (s.battery_percent) out.push_back(*s.battery_percent);
    for (std::uint32_t v : {std::uint32_t{s.track_id}, s.sample_rate_hz, s.fix_interval_10ms, s.estimator_id, s.queue_depth,
                            s.imu_errors, s.radio_errors, s.storage_errors})
        put_varint(out, v);
    if (s.mag) put_varint(out, s.mag->rejected_samples);
    return out;
}

std::error_code decode_status(std::span<const std::uint8_t> payload, StatusReport& out) {
    VarReader r(payload);
    StatusReport s;
    const auto flags = r.u8();
    if (!flags) return WireError::too_short;
    if (*flags & ~(kStatusRecording | kStatusBattery | kStatusMag | kStatusMagDisturbed)) return WireError::bad_value;
    // "Disturbed" without the magnetometer block says something about nothing.
    if ((*flags & kStatusMagDisturbed) && !(*flags & kStatusMag)) return WireError::bad_value;
    s.recording = (*flags & kStatusRecording) != 0;
    if (*flags & kStatusBattery) {
        const auto b = r.u8();
        if (!b) return WireError::too_short;
        if (*b > 100) return WireError::bad_value;
        s.battery_percent = *b;
    }
    std::uint32_t track = 0;
    if (auto e = read_u32(r, track)) return e;
    if (track > 0xFFFF) return WireError::bad_value;
    s.track_id = static_cast<std::uint16_t>(track);
    for (std::uint32_t* f : {&s.sample_rate_hz, &s.fix_interval_10ms, &s.estimator_id, &s.queue_depth, &s.imu_errors,
                             &s.radio_errors, &s.storage_errors})
        if (auto e = read_u32(r, *f)) return e;
    if (*flags & kStatusMag) {
        MagStatus m;
        m.disturbed = (*flags & kStatusMagDisturbed) != 0;
        if (auto e = read_u32(r, m.rejected_samples)) return e;
        s.mag = m;
    }
    if (!r.at_end()) return WireError::too_long;
    out = s;
    return {};
}

std::vector<std::uint8_t> encode_command(const NodeCommand& c) {
    if (c.seq == 0) throw std::invalid_argument("command: sequence number 0 is reserved for \"none\"");
    if (!has_argument(c.code) && c.argument != 0) throw std::invalid_argument("command: start/stop recording take no argument");
    if (c.code == CommandCode::set_fix_interval && c.argument == 0) throw std::invalid_argument("command: fix interval 0");
    std::vector<std::uint8_t> out;
    put_varint(out, c.seq);
    out.push_back(static_cast<std::uint8_t>(c.code));
    if (has_argument(c.code)) put_varint(out, c.argument);
    return out;
}

std::error_code decode_command(std::span<const std::uint8_t> payload, NodeCommand& out) {
    VarReader r(payload);
    NodeCommand c;
    if (auto e = read_u32(r, c.seq)) return e;
    if (c.seq == 0) return WireError::bad_value;
    const auto code = r.u8();
    if (!code) return WireError::too_short;
    if (*code < 1 || *code > 4) return WireError::bad_value;
    c.code = static_cast<CommandCode>(*code);
    if (has_argument(c.code)) {
        if (auto e = read_u32(r, c.argument)) return e;
        if (c.code == CommandCode::set_fix_interval && c.argument == 0) return WireError::bad_value;
    }
    if (!r.at_end()) return WireError::too_long;
    out = c;
    return {};
}

std::vector<std::uint8_t> encode_ack(const CommandAck& a) {
    if (a.seq == 0) throw std::invalid_argument("ack: sequence number 0 is reserved for \"none\"");
    std::vector<std::uint8_t> out;
    put_varint(out, a.seq);
    out.push_back(static_cast<std::uint8_t>(a.result));
    return out;
}

std::error_code decode_ack(std::span<const std::uint8_t> payload, CommandAck& out) {
    VarReader r(payload);
    CommandAck a;
    if (auto e = read_u32(r, a.seq)) return e;
    if (a.seq == 0) return WireError::bad_value;
    const auto res = r.u8();
    if (!res) return WireError::too_short;
    if (*res > 1) return WireError::bad_value;
    a.result = static_cast<AckResult>(*res);
    if (!r.at_end()) return WireError::too_long;
    out = a;
    return {};
}

bool Receipt::shows(std::uint32_t newest_counter, std::uint32_t counter) const noexcept {
    if (counter == newest_counter) return true;
    if (counter > newest_counter || newest_counter - counter > 32) return false;
    return (earlier >> (newest_counter - counter - 1)) & 1u;
}

std::optional<std::uint32_t> receipt_newest_counter(std::uint32_t highest_sent, std::uint16_t low) noexcept {
    std::int64_t c = (std::int64_t{highest_sent} & 0xFFFF0000) | low;
    if (c > highest_sent) c -= 0x10000;
    if (c < 0) return std::nullopt;
    return static_cast<std::uint32_t>(c);
}

std::vector<std::uint8_t> encode_receipt(const Receipt& r) {
    std::vector<std::uint8_t> out;
    out.push_back(static_cast<std::uint8_t>(r.newest_counter_low));
    out.push_back(static_cast<std::uint8_t>(r.newest_counter_low >> 8));
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(r.earlier >> (8 * i)));
    return out;
}

std::error_code decode_receipt(std::span<const std::uint8_t> payload, Receipt& out) {
    if (payload.size() < 6) return WireError::too_short;
    if (payload.size() > 6) return WireError::too_long;
    Receipt r;
    r.newest_counter_low = static_cast<std::uint16_t>(payload[0] | (payload[1] << 8));
    for (int i = 0; i < 4; ++i) r.earlier |= std::uint32_t{payload[2 + i]} << (8 * i);
    out = r;
    return {};
}

}  // namespace reckon::wire::v1
