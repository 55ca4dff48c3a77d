#include "common/wire/v1_verifier.hpp"

#include <openssl/crypto.h>

namespace reckon::wire::v1 {
namespace {

bool mic_matches(const NodeKeyState& k, const Envelope& env, Direction dir, std::uint32_t counter) {
    const auto mic = compute_mic(k.key, dir, env.node_id, counter, env.signed_bytes);
    // Constant time, so that timing does not reveal how many MIC bytes an attacker got right.
    return CRYPTO_memcmp(mic.data(), env.mic.data(), kMicSize) == 0;
}

std::error_code decode_payload(const Envelope& env, Payload& out) {
    const std::span<const std::uint8_t> bytes = env.payload;
    switch (env.type) {
        case FrameType::position_batch: {
            PositionBatch b;
            if (auto e = decode_position_batch(bytes, b, env.form.wrapped_time)) return e;
            out = std::move(b);
            return {};
        }
        case FrameType::status: {
            StatusReport s;
            if (auto e = decode_status(bytes, s)) return e;
            out = s;
            return {};
        }
        case FrameType::command: {
            NodeCommand c;
            if (auto e = decode_command(bytes, c)) return e;
            out = c;
            return {};
        }
        case FrameType::command_ack: {
            CommandAck a;
            if (auto e = decode_ack(bytes, a)) return e;
            out = a;
            return {};
        }
        case FrameType::receipt: {
            Receipt r;
            if (auto e = decode_receipt(bytes, r)) return e;
            out = r;
            return {};
        }
    }
    return WireError::bad_type;
}

}  // namespace

std::string_view reason_name(RejectReason r) noexcept {
    switch (r) {
        case RejectReason::malformed: return "malformed";
        case RejectReason::unknown_node: return "unknown_node";
        case RejectReason::mic: return "mic";
        case RejectReason::replay: return "replay";
    }
    return "malformed";
}

Verdict verify_frame(std::span<const std::uint8_t> frame, Direction expected, KeyTable& table) {
    return verify_frame(frame, expected, table, nullptr, 0);
}

Verdict verify_frame(std::span<const std::uint8_t> frame, Direction expected, KeyTable& table,
                     FirstContactLimiter* limiter, std::int64_t now_ms) {
    Verdict v;
    Envelope env;
    if (auto e = open_envelope(frame, env)) {
        v.wire_error = e;
        return v;
    }
    v.type = env.type;
    v.node_id = env.node_id;
    if (direction_of(env.type) != expected) {
        v.wire_error = WireError::bad_type;
        return v;
    }
    const auto it = table.find(env.node_id);
    if (it == table.end()) {
        v.reason = RejectReason::unknown_node;
        return v;
    }
    NodeKeyState& node = it->second;
    const unsigned low_bits = env.form.short_counter ? 8 : 16;
    const std::int64_t round = std::int64_t{1} << low_bits;
    std::optional<std::uint32_t> counter = reconstruct_counter(node.last_counter, env.counter_low, low_bits);
    if (!node.last_counter) {
        // A short counter cannot be placed without a last accepted one (2^24 rounds to try): the
        // node sends it only after a receipt, so here it means this database lost the node's
        // counter (a new database). Unverifiable, so `mic`; the node's next status (always the
        // long form) is a first contact, and its receipt makes the node send this frame's fixes again.
        if (env.form.short_counter) {
            v.reason = RejectReason::mic;
            return v;
        }
        // First contact (a new gateway database, or a node that has sent before): the node's
        // counter may be past 65535, so try each high half up to kFirstContactRounds rounds.
        // The first round costs what any frame costs; the rest only as often as the limiter
        // allows, so that forged first frames cannot spend the receiver's time at will.
        std::uint32_t c = env.counter_low;
        bool found = mic_matches(node, env, expected, c);
        if (!found && limiter && !limiter->try_take(env.node_id, now_ms)) {
            v.reason = RejectReason::mic;
            v.first_contact_throttled = true;
            return v;
        }
        for (std::uint32_t r = 1; r < kFirstContactRounds && !found; ++r) {
            c = (r << 16) | env.counter_low;
            found = mic_matches(node, env, expected, c);
        }
        if (!found) {
            v.reason = RejectReason::mic;
            return v;
        }
        counter = c;
    }
    if (!counter || !mic_matches(node, env, expected, *counter)) {
        // The same low bits one round back in the counter space: if the MIC holds there, the
        // frame is authentic but old.
        if (node.last_counter) {
            std::int64_t old = (std::int64_t{*node.last_counter} & ~(round - 1)) | env.counter_low;
            if (old > *node.last_counter) old -= round;
            if (old >= 0 && mic_matches(node, env, expected, static_cast<std::uint32_t>(old))) {
                v.reason = RejectReason::replay;
                v.counter = static_cast<std::uint32_t>(old);
                return v;
            }
        }
        v.reason = RejectReason::mic;
        return v;
    }
    v.counter = *counter;
    if (auto e = decode_payload(env, v.payload)) {
        v.wire_error = e;
        v.reason = RejectReason::malformed;
        return v;
    }
    v.accepted = true;
    v.previous_counter = node.last_counter;
    node.last_counter = *counter;
    return v;
}

}  // namespace reckon::wire::v1
