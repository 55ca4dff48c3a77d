#pragma once
// The v1 frame envelope (docs/wire-format.md, "Wire format v1"): header byte, node id, the low
// 16 (or, in the compact form, 8) bits of the frame counter, a payload, and a 4-byte
// AES-128-CMAC MIC over a block B0 (which binds direction, node id and the FULL 32-bit counter)
// followed by the frame bytes.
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

/// Header bit 4: the counter goes on air as its low 8 bits (1 byte instead of 2). A node sends
/// it only on a position batch and only when a receipt has shown the gateway a counter at most
/// 255 below this one, so the gateway's reconstruction is unambiguous (docs/wire-format.md).
inline constexpr std::uint8_t kHeaderShortCounter = 0x10;
/// Header bit 3 (position batch only): the key fix's time went on air as its low 16 bits, to be
/// placed next to the newest fix the gateway holds of the track (resolve_wrapped_time).
inline constexpr std::uint8_t kHeaderWrappedTime = 0x08;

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

/// The compact forms of a frame (header bits 4 and 3); both only on a position batch.
struct FrameForm {
    bool short_counter = false;  ///< 1-byte counter on air
    bool wrapped_time = false;   ///< the key fix's time as its low 16 bits
    bool operator==(const FrameForm&) const = default;
};

/// A parsed but not yet authenticated frame; the spans point into the caller's buffer.
struct Envelope {
    FrameType type = FrameType::position_batch;
    FrameForm form;
    std::uint16_t node_id = 0;
    std::uint16_t counter_low = 0;           ///< low 16 (short counter: 8) bits of the frame counter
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

/// Builds a complete frame. Throws std::invalid_argument for node id 0, a frame longer than
/// kMaxFrameSize (the encoders of the payloads never produce one that is), or a compact form on
/// a frame other than a position batch.
std::vector<std::uint8_t> seal_frame(FrameType type, std::uint16_t node_id, std::uint32_t counter,
                                     std::span<const std::uint8_t> payload, const AesKey& key,
                                     FrameForm form = {});

/// Bytes of a frame around its payload: header, node id, counter and MIC.
std::size_t envelope_size(std::uint16_t node_id, bool short_counter = false) noexcept;

/// Splits a frame into its fields without checking the MIC: bad_version (not v1), bad_type
/// (unknown type, or a compact-form bit on a type other than a position batch), too_short (truncated before the MIC), too_long (over 255 bytes), bad_value
/// (node id 0, above 65535, or not minimally encoded).
std::error_code open_envelope(std::span<const std::uint8_t> frame, Envelope& out) noexcept;

/// The full 32-bit counter a receiver assumes for `low` after having accepted `last` (as LoRaWAN
/// does with FCnt): the smallest value above `last` whose low `low_bits` (16 or 8) bits are
/// `low`. Without a last accepted counter (first contact) the high bits are 0. std::nullopt when
/// the counter space is exhausted (no such value below 2^32).
std::optional<std::uint32_t> reconstruct_counter(std::optional<std::uint32_t> last, std::uint16_t low,
                                                 unsigned low_bits = 16) noexcept;

}  // namespace reckon::wire::v1
