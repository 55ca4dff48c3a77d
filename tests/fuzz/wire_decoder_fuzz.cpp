// libFuzzer target for the v1 decoders (tests/fuzz/README.md). Any input must be refused or
// decoded without a crash or sanitizer report, and whatever decodes must re-encode to exactly the
// input bytes (each value has one encoding), and an accepted frame must verify only once.
#include "common/wire/v1_frame.hpp"
#include "common/wire/v1_messages.hpp"
#include "common/wire/v1_position.hpp"
#include "common/wire/v1_verifier.hpp"

#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

namespace {

using namespace reckon::wire;
using namespace reckon::wire::v1;

void require(bool ok) {
    if (!ok) std::abort();
}

template <class T, class Decode, class Encode>
void round_trip(std::span<const std::uint8_t> bytes, Decode decode, Encode encode) {
    T value;
    if (decode(bytes, value)) return;
    const std::vector<std::uint8_t> again = encode(value);
    require(again.size() == bytes.size() && std::equal(again.begin(), again.end(), bytes.begin()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::span<const std::uint8_t> bytes(data, size);
    // The payload decoders on their own, where the fuzzer reaches them without forging a MIC.
    for (bool wrapped : {false, true}) {
        const auto decode = [wrapped](std::span<const std::uint8_t> b, PositionBatch& out) {
            return decode_position_batch(b, out, wrapped);
        };
        round_trip<PositionBatch>(bytes, decode, encode_position_batch);
    }
    round_trip<StatusReport>(bytes, decode_status, encode_status);
    round_trip<NodeCommand>(bytes, decode_command, encode_command);
    round_trip<CommandAck>(bytes, decode_ack, encode_ack);
    round_trip<Receipt>(bytes, decode_receipt, encode_receipt);
    // The whole receive path, with the node ids 1..3 known.
    KeyTable table;
    for (std::uint16_t id = 1; id <= 3; ++id) table[id] = {AesKey{static_cast<std::uint8_t>(id)}, std::nullopt};
    for (Direction d : {Direction::uplink, Direction::downlink}) {
        const Verdict v = verify_frame(bytes, d, table);
        if (v.accepted) require(!verify_frame(bytes, d, table).accepted);
    }
    // Sealing the input as a payload is either refused (too long) or verifies, once.
    if (size + 9 <= kMaxFrameSize) {
        KeyTable t2;
        t2[1] = {AesKey{1}, std::nullopt};
        const auto frame = seal_frame(FrameType::status, 1, static_cast<std::uint32_t>(size), bytes, AesKey{1});
        const Verdict v = verify_frame(frame, Direction::uplink, t2);
        StatusReport s;
        require(v.accepted == !decode_status(bytes, s));
        // The compact forms: a position batch with the 1-byte counter, placed after a last
        // accepted counter, verifies exactly when its payload decodes, and only once.
        KeyTable t3;
        t3[1] = {AesKey{1}, 1000u};
        const FrameForm form{true, (size & 1) != 0};
        const auto compact = seal_frame(FrameType::position_batch, 1, 1000u + 1u + (size & 0x7F), bytes, AesKey{1}, form);
        const Verdict c = verify_frame(compact, Direction::uplink, t3);
        PositionBatch b;
        require(c.accepted == !decode_position_batch(bytes, b, form.wrapped_time));
        if (c.accepted) require(c.counter == 1000u + 1u + (size & 0x7F) && !verify_frame(compact, Direction::uplink, t3).accepted);
    }
    return 0;
}
