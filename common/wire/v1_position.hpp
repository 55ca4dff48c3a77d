#pragma once
// The v1 position batch payload: one key fix with absolute values, then fixes coded against a
// constant-velocity prediction, as zigzag varints (docs/wire-format.md). Walking in a straight
// line, a delta fix costs 3 bytes.
#include "common/nav/fix.hpp"
#include "common/wire/wire_error.hpp"

#include <cstdint>
#include <span>
#include <system_error>
#include <vector>

namespace reckon::wire::v1 {

inline constexpr std::int64_t kDefaultInterval10ms = 100;  ///< assumed dt of the first delta fix: 1 s

/// One fix as it goes on air: integers at the wire's resolution.
struct WireFix {
    std::uint32_t t_10ms = 0;           ///< node time since start, 10 ms ticks
    std::int32_t x_cm = 0, y_cm = 0, z_cm = 0;  ///< ENU from the track's start point
    std::uint8_t heading = 0;           ///< yaw, 1/256 turn, counter-clockwise from east (ENU)
    bool stationary = false;
    bool operator==(const WireFix&) const = default;
};

struct PositionBatch {
    std::uint16_t track_id = 0;
    bool recording = false;
    /// The key fix's time goes on air as its low 16 bits (2 bytes instead of 3 from 163 s of node
    /// time on), signalled by header bit 3. Encoding: the fixes hold their full times. Decoded:
    /// the times are the key's low 16 bits plus the deltas, until resolve_wrapped_time() places
    /// them; the node uses the form only when the receiver can place it (docs/wire-format.md).
    bool key_time_wrapped = false;
    std::vector<WireFix> fixes;  ///< oldest first, strictly increasing time; at least one
    bool operator==(const PositionBatch&) const = default;
};

/// Quantises a fix: position to 1 cm (saturating at +-21474 km), time to 10 ms, orientation to
/// its heading (the yaw of the body's x axis; roll and pitch are not sent). Non-finite values
/// become 0.
WireFix to_wire(const Fix& f) noexcept;

/// The fixes of a decoded batch: Fix::seq is the time in 10 ms ticks (v1 sends no separate
/// sequence number; the time is unique per fix), the orientation is the heading as a rotation
/// about up, and the velocity the finite difference to the neighbouring fix of the batch (zero
/// for a batch of one).
std::vector<Fix> to_fixes(std::uint16_t node_id, const PositionBatch& b);

/// Payload bytes. Throws std::invalid_argument for an empty batch or times that do not increase.
std::vector<std::uint8_t> encode_position_batch(const PositionBatch& b);
/// bad_value for a field out of range or a non-canonical encoding, too_short for a payload cut
/// inside a fix. `key_time_wrapped`: the frame's header bit 3. A decoded batch re-encodes to the
/// same bytes.
std::error_code decode_position_batch(std::span<const std::uint8_t> payload, PositionBatch& out,
                                      bool key_time_wrapped = false);

/// Half the wrap of a 16-bit key time: a wrapped time is placed within this many ticks of the
/// reference (327.68 s), so the node uses the form only while every time the receiver may hold
/// as its reference is that close.
inline constexpr std::int64_t kWrappedTimeReach10ms = 32767;

/// Places a decoded wrapped-time batch: its key time becomes the value with the same low 16 bits
/// nearest to `reference_10ms` (the newest fix time the receiver holds of the node's track),
/// and every fix moves with it. Returns false (and leaves the batch) when the result would fall
/// outside 0..2^32-1. A batch not in the wrapped form is left as it is (true).
bool resolve_wrapped_time(PositionBatch& b, std::uint32_t reference_10ms) noexcept;

}  // namespace reckon::wire::v1
