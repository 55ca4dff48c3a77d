#pragma once
// The v1 frame envelope (docs/wire-format.md, "Wire format v1"): header byte, node id, the low
// 16 bits of the frame counter, a payload, and a 4-byte AES-128-CMAC MIC over a block B0 (which
// binds direction, node id and the FULL 32-bit counter) followed by the frame bytes.
#include "common/wire/aes_cmac.hpp"
#include "common/wire/wire_error.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <system_error>
#include <vector>

namespace reckon::wire::v1 {

inline constexpr std::uint8_t kVersion = 1;  ///< high 3 bits of the header byte
inline constexpr std::size_t kMicSize = 4;
inline constexpr std::size_t kMaxFrameSize = 255;  ///< a LoRa payload

enum class FrameType : std::uint8_t {
    position_batch = 1,  ///< uplink: a key fix and delta-encoded fixes
    status = 2,          ///< uplink: battery, rates, estimator, recording, errors, queue
    command = 3,         ///< downlink: one command for one node
    command_ack = 4,     ///< uplink: the node carried out (or refused) a command
    receipt = 5,         ///< downlink: which of the node's recent uplink frames the gateway accepted
};

/// Frames of each direction are counted and authenticated separately (B0 byte 2), so that a
/// downlink can never be replayed as an uplink with the same counter.
enum class Direction : std::uint8_t { uplink = 0, downlink = 1 };

Direction direction_of(FrameType t) noexcept;

/// A parsed but not yet authenticated frame; the spans point into the caller's buffer.
struct Envelope {
    FrameType type = FrameType::position_batch;
    std::uint16_t node_id = 0;
    std::uint16_t counter_low = 0;           ///< low 16 bits of the frame counter
    std::span<const std::uint8_t> signed_bytes;  ///< header .. last payload byte (the MIC input after B0)
    std::span<const std::uint8_t> payload;
    std::array<std::uint8_t, kMicSize> mic{};
};

/// The 16-byte block that precedes the frame bytes in the MIC input.
std::array<std::uint8_t, 16> mic_block_b0(Direction dir, std::uint16_t node_id, std::uint32_t counter,
                                          std::size_t signed_length) noexcept;

/// First 4 bytes of AES-128-CMAC(key, B0 || signed_bytes).
std::array<std::uint8_t, kMicSize> compute_mic(const AesKey& key, Direction dir, std::uint16_t node_id,
                                               std::uint32_t counter, std::span<const std::uint8_t> signed_bytes);

/// Builds a complete frame. Throws std::invalid_argument for node id 0 or a frame longer than
/// kMaxFrameSize (the encoders of the payloads never produce one that is).
std::vector<std::uint8_t> seal_frame(FrameType type, std::uint16_t node_id, std::uint32_t counter,
                                     std::span<const std::uint8_t> payload, const AesKey& key);

/// Splits a frame into its fields without checking the MIC: bad_version (not v1), bad_type
/// (unknown type), too_short (truncated before the MIC), too_long (over 255 bytes), bad_value
/// (node id 0, above 65535, or not minimally encoded).
std::error_code open_envelope(std::span<const std::uint8_t> frame, Envelope& out) noexcept;

/// The full 32-bit counter a receiver assumes for `low` after having accepted `last` (as LoRaWAN
/// does with FCnt): the smallest value above `last` whose low 16 bits are `low`. Without a last
/// accepted counter (first contact) the high bits are 0. std::nullopt when the counter space is
/// exhausted (no such value below 2^32).
std::optional<std::uint32_t> reconstruct_counter(std::optional<std::uint32_t> last, std::uint16_t low) noexcept;

}  // namespace reckon::wire::v1
