#include "common/wire/v1_frame.hpp"

#include "common/wire/varint.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace reckon::wire::v1 {

Direction direction_of(FrameType t) noexcept {
    return t == FrameType::command || t == FrameType::receipt ? Direction::downlink : Direction::uplink;
}

std::array<std::uint8_t, 16> mic_block_b0(Direction dir, std::uint16_t node_id, std::uint32_t counter,
                                          std::size_t signed_length) noexcept {
    std::array<std::uint8_t, 16> b0{};
    b0[0] = 0x52;  // 'R' 'k': separates Reckon MICs from any other use of the key
    b0[1] = 0x6B;
    b0[2] = static_cast<std::uint8_t>(dir);
    b0[3] = static_cast<std::uint8_t>(node_id);
    b0[4] = static_cast<std::uint8_t>(node_id >> 8);
    for (int i = 0; i < 4; ++i) b0[5 + i] = static_cast<std::uint8_t>(counter >> (8 * i));
    b0[15] = static_cast<std::uint8_t>(signed_length);
    return b0;
}

std::array<std::uint8_t, kMicSize> compute_mic(const AesKey& key, Direction dir, std::uint16_t node_id,
                                               std::uint32_t counter, std::span<const std::uint8_t> signed_bytes) {
    std::vector<std::uint8_t> msg(16 + signed_bytes.size());
    const auto b0 = mic_block_b0(dir, node_id, counter, signed_bytes.size());
    std::copy(b0.begin(), b0.end(), msg.begin());
    std::copy(signed_bytes.begin(), signed_bytes.end(), msg.begin() + 16);
    const CmacTag tag = aes128_cmac(key, msg);
    std::array<std::uint8_t, kMicSize> mic{};
    std::copy_n(tag.begin(), kMicSize, mic.begin());
    return mic;
}

std::size_t envelope_size(std::uint16_t node_id, bool short_counter) noexcept {
    return 1 + varint_size(node_id) + (short_counter ? 1 : 2) + kMicSize;
}

std::vector<std::uint8_t> seal_frame(FrameType type, std::uint16_t node_id, std::uint32_t counter,
                                     std::span<const std::uint8_t> payload, const AesKey& key, FrameForm form) {
    if (node_id == 0) throw std::invalid_argument("v1 frame: node id 0 is not a node");
    if ((form.short_counter || form.wrapped_time) && type != FrameType::position_batch)
        throw std::invalid_argument("v1 frame: only a position batch has compact forms");
    std::vector<std::uint8_t> out;
    out.reserve(8 + payload.size());
    std::uint8_t header = static_cast<std::uint8_t>((kVersion << 5) | static_cast<std::uint8_t>(type));
    if (form.short_counter) header |= kHeaderShortCounter;
    if (form.wrapped_time) header |= kHeaderWrappedTime;
    out.push_back(header);
    put_varint(out, node_id);
    out.push_back(static_cast<std::uint8_t>(counter));
    if (!form.short_counter) out.push_back(static_cast<std::uint8_t>(counter >> 8));
    out.insert(out.end(), payload.begin(), payload.end());
    if (out.size() + kMicSize > kMaxFrameSize)
        throw std::invalid_argument("v1 frame: " + std::to_string(out.size() + kMicSize) + " bytes exceed a LoRa payload");
    const auto mic = compute_mic(key, direction_of(type), node_id, counter, out);
    out.insert(out.end(), mic.begin(), mic.end());
    return out;
}

std::error_code open_envelope(std::span<const std::uint8_t> frame, Envelope& out) noexcept {
    if (frame.empty()) return WireError::too_short;
    if ((frame[0] >> 5) != kVersion) return WireError::bad_version;
    const std::uint8_t type = frame[0] & 0x07;
    if (type < 1 || type > 5) return WireError::bad_type;
    FrameForm form;
    form.short_counter = (frame[0] & kHeaderShortCounter) != 0;
    form.wrapped_time = (frame[0] & kHeaderWrappedTime) != 0;
    if ((form.short_counter || form.wrapped_time) && static_cast<FrameType>(type) != FrameType::position_batch)
        return WireError::bad_type;
    if (frame.size() > kMaxFrameSize) return WireError::too_long;
    if (frame.size() < 1 + 1 + (form.short_counter ? 1u : 2u) + kMicSize) return WireError::too_short;
    const auto body = frame.first(frame.size() - kMicSize);
    VarReader r(body.subspan(1));
    const auto id = r.varint(3);  // 1..65535 needs at most 3 varint bytes
    if (!id) return r.at_end() ? WireError::too_short : WireError::bad_value;
    if (*id == 0 || *id > 0xFFFF) return WireError::bad_value;
    std::optional<std::uint16_t> counter;
    if (form.short_counter) {
        if (const auto c = r.u8()) counter = *c;
    } else {
        counter = r.u16();
    }
    if (!counter) return WireError::too_short;
    out.type = static_cast<FrameType>(type);
    out.form = form;
    out.node_id = static_cast<std::uint16_t>(*id);
    out.counter_low = *counter;
    out.signed_bytes = body;
    out.payload = body.subspan(body.size() - r.remaining());
    std::copy_n(frame.end() - kMicSize, kMicSize, out.mic.begin());
    return {};
}

std::optional<std::uint32_t> reconstruct_counter(std::optional<std::uint32_t> last, std::uint16_t low,
                                                 unsigned low_bits) noexcept {
    const std::uint64_t round = std::uint64_t{1} << low_bits;
    low = static_cast<std::uint16_t>(low & (round - 1));
    if (!last) return low;
    std::uint64_t candidate = (static_cast<std::uint64_t>(*last) & ~(round - 1) & 0xFFFFFFFFu) | low;
    if (candidate <= *last) candidate += round;
    if (candidate > 0xFFFFFFFFu) return std::nullopt;
    return static_cast<std::uint32_t>(candidate);
}

}  // namespace reckon::wire::v1
