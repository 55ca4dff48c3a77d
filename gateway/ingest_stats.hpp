#pragma once

#include "common/wire/v1_verifier.hpp"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace reckon::gateway {

/// Counters of what came in on air; written by the ingest path, read by /api/stats.
struct IngestStats {
    std::atomic<std::uint64_t> frames_received{0};
    std::atomic<std::uint64_t> frames_rejected{0};  ///< all reasons together
    std::atomic<std::uint64_t> duplicates{0};       ///< fixes already stored (re-sent or re-heard)
    std::atomic<std::uint64_t> payload_bytes{0};    ///< LoRa payload bytes of every frame received
    std::atomic<std::uint64_t> downlinks_sent{0};
    /// Replays whose bytes equal a frame of the node accepted shortly before: the same frame
    /// heard twice (a second receive path, a retry), as opposed to a recorded frame played back.
    std::atomic<std::uint64_t> duplicate_frames{0};
    /// Packets the radio heard with a bad payload CRC: noise or a collision, no one's frame.
    std::atomic<std::uint64_t> crc_errors{0};
    /// First frames of keyed nodes not yet heard refused without the full counter search
    /// (wire::v1::FirstContactLimiter); also counted as rejected `mic`.
    std::atomic<std::uint64_t> first_contact_throttled{0};
    /// Indexed by wire::v1::RejectReason.
    std::array<std::atomic<std::uint64_t>, 4> rejected_by_reason{};

    std::atomic<std::uint64_t>& rejected(wire::v1::RejectReason r) {
        return rejected_by_reason[static_cast<std::size_t>(r)];
    }
    std::uint64_t rejected(wire::v1::RejectReason r) const {
        return rejected_by_reason[static_cast<std::size_t>(r)].load(std::memory_order_relaxed);
    }
};

}  // namespace reckon::gateway
