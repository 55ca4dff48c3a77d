#pragma once
// The receiving side of v1, pure: given the frame bytes and the per-node key table (the keys and
// the last accepted counter of each node), accept the frame or say why not. The counters are the
// caller's state to persist; this code does no I/O and keeps nothing between calls.
#include "common/wire/aes_cmac.hpp"
#include "common/wire/first_contact_limiter.hpp"
#include "common/wire/v1_frame.hpp"
#include "common/wire/v1_messages.hpp"
#include "common/wire/v1_position.hpp"

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string_view>
#include <system_error>
#include <variant>

namespace reckon::wire::v1 {

struct NodeKeyState {
    AesKey key{};
    /// The highest counter accepted from this node in the verified direction (uplinks at the
    /// gateway, downlinks at the node); empty before the first frame.
    std::optional<std::uint32_t> last_counter;
};

using KeyTable = std::map<std::uint16_t, NodeKeyState>;

enum class RejectReason {
    malformed,     ///< not a v1 frame of the expected direction, or a payload that does not decode
    unknown_node,  ///< no key for the node id
    mic,           ///< the MIC does not match: corrupted, forged, or a key mismatch
    replay,        ///< an authentic frame whose counter is at or below the last accepted one
};

std::string_view reason_name(RejectReason r) noexcept;  ///< "malformed", "unknown_node", "mic", "replay"

using Payload = std::variant<PositionBatch, StatusReport, NodeCommand, CommandAck, Receipt>;

struct Verdict {
    bool accepted = false;
    RejectReason reason = RejectReason::malformed;  ///< meaningful when !accepted
    std::error_code wire_error;                     ///< the decoder's error for malformed frames
    FrameType type = FrameType::position_batch;
    std::uint16_t node_id = 0;                      ///< 0 when the frame did not parse
    std::uint32_t counter = 0;                      ///< the reconstructed full counter
    /// When accepted: the node's last_counter before this frame moved it, so that a caller whose
    /// own bookkeeping fails can put the table back (the frame then counts as never received).
    std::optional<std::uint32_t> previous_counter;
    Payload payload;                                ///< the decoded payload when accepted
    /// A first contact whose search beyond the first round was refused by the limiter: the
    /// frame is rejected as `mic` (unverified) without the search's kFirstContactRounds MICs.
    bool first_contact_throttled = false;
};

/// How many 65536-frame rounds of the counter a first contact searches: a node that has sent up
/// to 16.7 million frames (194 days at one a second) is recognised by a gateway that has never
/// heard it. The price is that a forged first frame has 256 chances in 2^32 instead of one.
inline constexpr std::uint32_t kFirstContactRounds = 256;

/// Checks, in this order: envelope and direction (malformed), key (unknown_node), MIC under the
/// reconstructed counter (on first contact: the first of kFirstContactRounds rounds whose MIC
/// matches; a short counter cannot be placed on first contact: mic) (mic; unless the MIC
/// matches a counter at or below the last accepted one: replay), payload (malformed). A position
/// batch in the wrapped-time form is returned with its times unresolved (resolve_wrapped_time). On acceptance, and only then, sets the node's
/// last_counter in `table` to the frame's counter: the caller persists it before acting on the
/// frame.
Verdict verify_frame(std::span<const std::uint8_t> frame, Direction expected, KeyTable& table);

/// The same, with the first-contact search rate-limited per node: the first round (counter
/// below 65536, every node's first 65536 frames) is always tried, as it costs one MIC like any
/// frame; the other rounds only when `limiter` grants `now_ms` a search for the node, else the
/// verdict is `mic` with first_contact_throttled set. `limiter` nullptr: unlimited.
Verdict verify_frame(std::span<const std::uint8_t> frame, Direction expected, KeyTable& table,
                     FirstContactLimiter* limiter, std::int64_t now_ms);

}  // namespace reckon::wire::v1
