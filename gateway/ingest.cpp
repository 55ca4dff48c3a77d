#include "gateway/ingest.hpp"

#include <algorithm>
#include <type_traits>
#include <variant>

namespace reckon::gateway {

namespace v1 = wire::v1;

Ingest::Ingest(Store& store, CommandBook& commands, IngestStats& stats, NodeStatusBook& status, v1::KeyTable keys,
               v1::FirstContactLimiter::Params first_contact)
    : store_(store), commands_(commands), stats_(stats), status_(status), keys_(std::move(keys)),
      first_contact_(first_contact) {
    for (auto& [node_id, state] : keys_) state.last_counter = store_.last_uplink_counter(node_id);
}

IngestResult Ingest::on_frame(std::span<const std::uint8_t> frame, std::int64_t now_ms, const RadioMeta& meta) {
    IngestResult r;
    stats_.frames_received.fetch_add(1, std::memory_order_relaxed);
    stats_.payload_bytes.fetch_add(frame.size(), std::memory_order_relaxed);

    v1::Verdict v = v1::verify_frame(frame, v1::Direction::uplink, keys_, &first_contact_, now_ms);
    r.node_id = v.node_id;
    r.type = v.type;
    const auto refuse = [&](v1::RejectReason reason, std::string why) {
        stats_.frames_rejected.fetch_add(1, std::memory_order_relaxed);
        stats_.rejected(reason).fetch_add(1, std::memory_order_relaxed);
        r.reason = reason;
        r.rejected = std::move(why);
    };
    if (!v.accepted) {
        refuse(v.reason, std::string(v1::reason_name(v.reason)));
        if (v.wire_error) r.rejected += ": " + v.wire_error.message();
        if (v.first_contact_throttled) {
            stats_.first_contact_throttled.fetch_add(1, std::memory_order_relaxed);
            r.rejected += " (first contact: counter search throttled)";
        }
        if (v.reason == v1::RejectReason::replay) {
            r.rejected += " (counter " + std::to_string(v.counter) + ")";
            if (const auto it = memory_.find(v.node_id); it != memory_.end()) {
                const auto& recent = it->second.recent;
                r.duplicate_frame = std::any_of(recent.begin(), recent.end(), [&](const std::vector<std::uint8_t>& f) {
                    return std::equal(f.begin(), f.end(), frame.begin(), frame.end());
                });
            }
            if (r.duplicate_frame) stats_.duplicate_frames.fetch_add(1, std::memory_order_relaxed);
        }
        return r;
    }

    if (auto* batch = std::get_if<v1::PositionBatch>(&v.payload); batch && batch->key_time_wrapped) {
        // The key time came as its low 16 bits: place it next to the newest fix of the track
        // stored here. With none (a database that lost the track) the frame is refused as
        // malformed and not counted as received, so the node's next receipt shows it missing and
        // the fixes come again in the long form.
        const auto reference = store_.newest_fix_seq(v.node_id, batch->track_id);
        if (!reference || *reference < 0 || *reference > 0xFFFFFFFF ||
            !v1::resolve_wrapped_time(*batch, static_cast<std::uint32_t>(*reference))) {
            keys_[v.node_id].last_counter = v.previous_counter;
            refuse(v1::RejectReason::malformed, "malformed: a wrapped key time and no stored fix of node track " +
                                                    std::to_string(batch->track_id) + " to place it by");
            return r;
        }
    }

    try {
        act(v, now_ms, r);
    } catch (...) {
        // Not stored: undo the verifier's advance, so that the retransmission is not a "replay".
        keys_[v.node_id].last_counter = v.previous_counter;
        throw;
    }
    r.accepted = true;

    NodeMemory& m = memory_[v.node_id];
    m.window.accept(v.counter);
    m.recent.emplace_back(frame.begin(), frame.end());
    if (m.recent.size() > kRecentFrames) m.recent.pop_front();
    status_.on_heard(v.node_id, now_ms, meta.rssi_dbm, meta.snr_db);

    try {
        r.downlink = pick_downlink(v, r.downlink_type);
    } catch (const StoreError& e) {
        // The frame itself is stored; only this answer is lost (the node asks again).
        r.downlink_error = e.what();
    }
    return r;
}

void Ingest::act(const v1::Verdict& v, std::int64_t now_ms, IngestResult& r) {
    std::visit(
        [&](const auto& p) {
            using T = std::decay_t<decltype(p)>;
            if constexpr (std::is_same_v<T, v1::PositionBatch>) {
                const std::vector<Fix> fixes = v1::to_fixes(v.node_id, p);
                BatchResult b = store_.accept_batch(v.node_id, v.counter, fixes, now_ms);
                stats_.duplicates.fetch_add(b.duplicates, std::memory_order_relaxed);
                r.stored = std::move(b.stored);
            } else if constexpr (std::is_same_v<T, v1::StatusReport>) {
                store_.accept_frame(v.node_id, v.counter, now_ms, p.recording);
                status_.on_status(v.node_id, p, now_ms);
            } else if constexpr (std::is_same_v<T, v1::CommandAck>) {
                store_.accept_frame(v.node_id, v.counter, now_ms);
                commands_.on_ack(v.node_id, p, now_ms);
            } else {
                // Downlink payloads never pass verify_frame(..., uplink, ...); should one, the
                // counter is still recorded and the payload ignored.
                store_.accept_frame(v.node_id, v.counter, now_ms);
            }
        },
        v.payload);
}

std::optional<std::vector<std::uint8_t>> Ingest::pick_downlink(const v1::Verdict& v, v1::FrameType& type) {
    std::vector<std::uint8_t> payload;
    if (const auto cmd = commands_.pending(v.node_id)) {
        type = v1::FrameType::command;
        payload = v1::encode_command(*cmd);
    } else if (v.type == v1::FrameType::status || v.type == v1::FrameType::command_ack) {
        const auto receipt = memory_[v.node_id].window.receipt();
        if (!receipt) return std::nullopt;  // cannot happen: this very frame was just accepted
        type = v1::FrameType::receipt;
        payload = v1::encode_receipt(*receipt);
    } else {
        return std::nullopt;  // position batches are not answered one by one
    }
    // Persisted before the frame exists, so a crash after sending can never reuse the counter.
    const std::uint32_t counter = store_.take_downlink_counter(v.node_id);
    return v1::seal_frame(type, v.node_id, counter, payload, keys_.at(v.node_id).key);
}

}  // namespace reckon::gateway
