// The v1 codec: the documented golden frames (their MICs were checked against `openssl mac
// -cipher AES-128-CBC ... CMAC`), round trips of every frame type, a property test over random
// fix sequences, every truncation, and the frame sizes the issue targets.
#include "common/wire/lora_airtime.hpp"
#include "common/wire/v1_frame.hpp"
#include "common/wire/v1_messages.hpp"
#include "common/wire/v1_position.hpp"
#include "common/wire/varint.hpp"

#include "wire_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace reckon::wire::v1 {
namespace {

using testing::from_hex;
using testing::test_key;
using testing::to_hex;

PositionBatch single_fix() {
    PositionBatch b;
    b.track_id = 3;
    b.recording = true;
    b.fixes.push_back({12345, 1234, -567, 8, 32, false});  // 123.45 s, (12.34, -5.67, 0.08) m, 45 deg
    return b;
}

/// Ten fixes one second apart walking at 1.4 m/s on a 30 degree course, an hour into the run,
/// starting 20 m east and 15 m south of the track's start.
PositionBatch walk(std::size_t n = 10) {
    PositionBatch b;
    b.track_id = 3;
    for (std::size_t k = 0; k < n; ++k) {
        const double t = static_cast<double>(k);
        b.fixes.push_back({static_cast<std::uint32_t>(360000 + 100 * k), static_cast<std::int32_t>(std::lround(2000 + 121.24 * t)),
                           static_cast<std::int32_t>(std::lround(-1500 + 70.0 * t)), 0, 21, false});
    }
    return b;
}

StatusReport status() {
    StatusReport s;
    s.battery_percent = 87;
    s.recording = true;
    s.track_id = 3;
    s.sample_rate_hz = 100;
    s.fix_interval_10ms = 100;
    s.estimator_id = 2;
    s.queue_depth = 12;
    s.imu_errors = 1;
    return s;
}

std::string sealed(FrameType t, std::uint32_t counter, const std::vector<std::uint8_t>& payload) {
    return to_hex(seal_frame(t, 7, counter, payload, test_key()));
}

TEST(WireV1Varint, ZigzagAndLengths) {
    EXPECT_EQ(zigzag_encode(0), 0u);
    EXPECT_EQ(zigzag_encode(-1), 1u);
    EXPECT_EQ(zigzag_encode(1), 2u);
    EXPECT_EQ(zigzag_encode(-64), 127u);
    EXPECT_EQ(zigzag_decode(zigzag_encode(-2147483648LL)), -2147483648LL);
    EXPECT_EQ(varint_size(127), 1u);
    EXPECT_EQ(varint_size(128), 2u);
    std::vector<std::uint8_t> v;
    put_varint(v, 300);
    EXPECT_EQ(to_hex(v), "ac02");
    const std::vector<std::uint8_t> non_minimal{0x81, 0x00};
    EXPECT_FALSE(VarReader(non_minimal).varint());
}

TEST(WireV1Golden, SingleFixFrame) {
    const auto payload = encode_position_batch(single_fix());
    EXPECT_EQ(to_hex(payload), "0eb960a413ed081020");
    EXPECT_EQ(sealed(FrameType::position_batch, 0x00012345, payload), "210745230eb960a413ed08102066fed6ca");
}

// The compact single fix: 1-byte counter (header bit 4) and the key time as its low 16 bits
// (bit 3), an hour into the run: 16 bytes.
TEST(WireV1Golden, CompactSingleFixFrame) {
    PositionBatch b = single_fix();
    b.fixes[0].t_10ms = 360000;  // 3600 s: low 16 bits 0x7e40
    b.key_time_wrapped = true;
    const auto payload = encode_position_batch(b);
    EXPECT_EQ(to_hex(payload), "0e407ea413ed081020");
    const auto frame = seal_frame(FrameType::position_batch, 7, 0x00012345, payload, test_key(), {true, true});
    // MIC checked with `openssl mac` over B0 526b000700452301000000000000000c ‖ the 12 frame bytes.
    EXPECT_EQ(to_hex(frame), "3907450e407ea413ed0810205d2fbca5");
    EXPECT_EQ(frame.size(), 16u);
    Envelope env;
    ASSERT_FALSE(open_envelope(frame, env));
    EXPECT_EQ(env.form, (FrameForm{true, true}));
    EXPECT_EQ(env.counter_low, 0x45);
    PositionBatch back;
    ASSERT_FALSE(decode_position_batch(env.payload, back, true));
    EXPECT_EQ(back.fixes[0].t_10ms, 0x7e40u);
    ASSERT_TRUE(resolve_wrapped_time(back, 359900));  // the gateway's newest fix: 1 s earlier
    EXPECT_EQ(back.fixes, b.fixes);
}

TEST(WireV1Golden, WalkingBatch) {
    const auto payload = encode_position_batch(walk());
    EXPECT_EQ(sealed(FrameType::position_batch, 42, payload),
              "21072a000cc0fc15a01fb7170015f2018c0100000000020000010000000000000000020000010000000000b944d9ad");
}

TEST(WireV1Golden, StatusCommandAck) {
    EXPECT_EQ(sealed(FrameType::status, 43, encode_status(status())), "22072b000357036464020c0100000b2a5d4c");
    EXPECT_EQ(sealed(FrameType::command, 9, encode_command({5, CommandCode::set_fix_interval, 50})), "23070900050332d1fc123e");
    EXPECT_EQ(sealed(FrameType::command_ack, 44, encode_ack({5, AckResult::done})), "24072c0005002fad325f");
}

// The magnetometer block (issue 15): a status without it is the original layout byte for byte (the
// golden vector above did not change), so a new gateway reads an old node's frame; with it, flag
// bit 2 (and bit 3 while disturbed) and one varint after the counters.
TEST(WireV1Golden, StatusWithMagnetometerBlock) {
    StatusReport s = status();
    s.mag = MagStatus{true, 300};
    EXPECT_EQ(to_hex(encode_status(s)), "0f57036464020c010000" "ac02");
    s.mag = MagStatus{false, 0};
    EXPECT_EQ(to_hex(encode_status(s)), "0757036464020c010000" "00");
    EXPECT_EQ(sealed(FrameType::status, 43, encode_status(s)).size(), sealed(FrameType::status, 43, encode_status(status())).size() + 2);
}

TEST(WireV1RoundTrip, StatusFromAnOlderNodeHasNoMagnetometerBlock) {
    StatusReport back;
    ASSERT_FALSE(decode_status(from_hex("0357036464020c010000"), back));  // the original layout, as an old node sends it
    EXPECT_FALSE(back.mag.has_value());
    EXPECT_EQ(back, status());
}

TEST(WireV1Golden, MicBlock) {
    EXPECT_EQ(to_hex(mic_block_b0(Direction::uplink, 7, 0x00012345, 13)), "526b000700452301000000000000000d");
    EXPECT_EQ(to_hex(mic_block_b0(Direction::downlink, 0x1234, 0xAABBCCDD, 7)), "526b013412ddccbbaa00000000000007");
}

// Targets of issue 6: a single fix <= 16 bytes, ten walking fixes <= 48 bytes. The single fix
// is measured early in a run and an hour in (its time then takes 3 bytes instead of 2).
TEST(WireV1Size, MeasuredFrameSizes) {
    const auto one = seal_frame(FrameType::position_batch, 7, 1, encode_position_batch(single_fix()), test_key());
    PositionBatch late = single_fix();
    late.fixes[0].t_10ms = 360000;
    const auto one_late = seal_frame(FrameType::position_batch, 7, 1, encode_position_batch(late), test_key());
    const auto ten = seal_frame(FrameType::position_batch, 7, 1, encode_position_batch(walk()), test_key());
    std::cout << "single fix at 123 s: " << one.size() << " bytes, at 1 h: " << one_late.size()
              << " bytes; 10 walking fixes: " << ten.size() << " bytes\n";
    // The compact forms the node uses once receipts flow (a 1-byte counter; from 163 s on the
    // key time as its low 16 bits).
    const auto one_compact = seal_frame(FrameType::position_batch, 7, 1, encode_position_batch(single_fix()), test_key(),
                                        {true, false});
    late.key_time_wrapped = true;
    const auto one_late_compact = seal_frame(FrameType::position_batch, 7, 1, encode_position_batch(late), test_key(),
                                             {true, true});
    PositionBatch ten_wrapped = walk();
    ten_wrapped.key_time_wrapped = true;
    const auto ten_compact = seal_frame(FrameType::position_batch, 7, 1, encode_position_batch(ten_wrapped), test_key(),
                                        {true, true});
    std::cout << "compact: single fix at 123 s " << one_compact.size() << " bytes, at 1 h " << one_late_compact.size()
              << " bytes; 10 walking fixes " << ten_compact.size() << " bytes\n";
    EXPECT_EQ(one.size(), 17u);
    EXPECT_EQ(one_late.size(), 18u);
    EXPECT_LE(ten.size(), 48u);
    EXPECT_EQ(one_compact.size(), 16u);
    EXPECT_EQ(one_late_compact.size(), 16u);
    EXPECT_EQ(ten_compact.size(), 45u);
    LoraModulation sf7;
    EXPECT_NEAR(time_on_air_s(sf7, ten.size()) * 1e3, 92.4, 0.1);  // 47 bytes at SF7/125 kHz
    // LoRa codes the payload in blocks of 4 SF bits: the single fix's extra bytes cost no air time.
    LoraModulation sf12;
    sf12.spreading_factor = 12;
    for (const LoraModulation& m : {sf7, sf12}) {
        EXPECT_EQ(time_on_air_s(m, one.size()), time_on_air_s(m, 16));
        EXPECT_EQ(time_on_air_s(m, one_late.size()), time_on_air_s(m, 16));
    }
}

TEST(WireV1Envelope, ParsesWhatItSeals) {
    const auto frame = seal_frame(FrameType::status, 300, 0x1234ABCD, encode_status(status()), test_key());
    Envelope env;
    ASSERT_FALSE(open_envelope(frame, env));
    EXPECT_EQ(env.type, FrameType::status);
    EXPECT_EQ(env.node_id, 300);  // a two-byte varint
    EXPECT_EQ(env.counter_low, 0xABCD);
    EXPECT_EQ(env.payload.size(), encode_status(status()).size());
    EXPECT_EQ(env.signed_bytes.size(), frame.size() - kMicSize);
}

TEST(WireV1Envelope, RefusesOtherVersionsTypesAndIds) {
    Envelope env;
    auto frame = seal_frame(FrameType::status, 7, 1, encode_status(status()), test_key());
    auto v0 = frame;
    v0[0] = 0x01;  // a v0 fix header
    EXPECT_EQ(open_envelope(v0, env), WireError::bad_version);
    auto bad_type = frame;
    bad_type[0] = 0x26;  // type 6: none yet
    EXPECT_EQ(open_envelope(bad_type, env), WireError::bad_type);
    auto id0 = frame;
    id0[1] = 0;
    EXPECT_EQ(open_envelope(id0, env), WireError::bad_value);
    std::vector<std::uint8_t> id_too_big{0x22, 0xFF, 0xFF, 0x04, 0, 0, 0, 0, 0, 0};  // 131071
    EXPECT_EQ(open_envelope(id_too_big, env), WireError::bad_value);
    std::vector<std::uint8_t> huge(256, 0);
    huge[0] = 0x21;
    EXPECT_EQ(open_envelope(huge, env), WireError::too_long);
    EXPECT_THROW(seal_frame(FrameType::status, 0, 1, {}, test_key()), std::invalid_argument);
    // The compact-form bits belong to position batches only.
    EXPECT_THROW(seal_frame(FrameType::status, 7, 1, encode_status(status()), test_key(), {true, false}),
                 std::invalid_argument);
    EXPECT_THROW(seal_frame(FrameType::command_ack, 7, 1, encode_ack({1, AckResult::done}), test_key(), {false, true}),
                 std::invalid_argument);
    for (std::uint8_t bit : {kHeaderShortCounter, kHeaderWrappedTime}) {
        auto flagged = frame;
        flagged[0] |= bit;
        EXPECT_EQ(open_envelope(flagged, env), WireError::bad_type);
    }
    auto type7 = frame;
    type7[0] = 0x27;
    EXPECT_EQ(open_envelope(type7, env), WireError::bad_type);
    // A short-counter frame is one byte shorter at the least: 7 bytes.
    const std::vector<std::uint8_t> short_min{0x31, 0x07, 0x01, 0, 0, 0, 0};
    EXPECT_FALSE(open_envelope(short_min, env));
    EXPECT_TRUE(env.payload.empty());
    EXPECT_EQ(open_envelope(std::span(short_min).first(6), env), WireError::too_short);
}

TEST(WireV1RoundTrip, Messages) {
    StatusReport s = status(), back;
    ASSERT_FALSE(decode_status(encode_status(s), back));
    EXPECT_EQ(back, s);
    s.battery_percent.reset();
    s.queue_depth = 70000;
    ASSERT_FALSE(decode_status(encode_status(s), back));
    EXPECT_EQ(back, s);
    for (const MagStatus& m : {MagStatus{false, 0}, MagStatus{true, 1}, MagStatus{false, 0xFFFFFFFFu}}) {
        s.mag = m;
        ASSERT_FALSE(decode_status(encode_status(s), back));
        EXPECT_EQ(back, s);
    }
    for (const NodeCommand& c : {NodeCommand{1, CommandCode::start_recording, 0}, NodeCommand{2, CommandCode::stop_recording, 0},
                                 NodeCommand{300, CommandCode::set_fix_interval, 1000}, NodeCommand{4, CommandCode::set_estimator, 3}}) {
        NodeCommand got;
        ASSERT_FALSE(decode_command(encode_command(c), got));
        EXPECT_EQ(got, c);
    }
    CommandAck a{77, AckResult::refused}, got;
    ASSERT_FALSE(decode_ack(encode_ack(a), got));
    EXPECT_EQ(got, a);
}

TEST(WireV1RoundTrip, RefusesBadMessageFields) {
    StatusReport s;
    NodeCommand c;
    CommandAck a;
    EXPECT_EQ(decode_status(from_hex("10006400000000000000"), s), WireError::bad_value);  // unknown flag
    EXPECT_EQ(decode_status(from_hex("080064000000000000"), s), WireError::bad_value);  // disturbed without the block
    EXPECT_EQ(decode_status(from_hex("040064000000000000"), s), WireError::too_short);  // block flagged, count missing
    EXPECT_EQ(decode_status(from_hex("040064000000000000ff"), s), WireError::too_short);  // count cut short
    EXPECT_EQ(decode_status(from_hex("0400640000000000008080808010"), s), WireError::bad_value);  // count above 32 bits
    EXPECT_EQ(decode_status(from_hex("0400640000000000000000"), s), WireError::too_long);  // bytes after the block
    EXPECT_EQ(decode_status(from_hex("0265"), s), WireError::bad_value);                 // battery 101 %
    EXPECT_EQ(decode_command(from_hex("0005"), c), WireError::bad_value);                // seq 0
    EXPECT_EQ(decode_command(from_hex("0105"), c), WireError::bad_value);                // command 5
    EXPECT_EQ(decode_command(from_hex("010300"), c), WireError::bad_value);              // interval 0
    EXPECT_EQ(decode_command(from_hex("010100"), c), WireError::too_long);               // start takes no argument
    EXPECT_EQ(decode_ack(from_hex("0102"), a), WireError::bad_value);                    // result 2
    EXPECT_THROW(encode_command({0, CommandCode::start_recording, 0}), std::invalid_argument);
    EXPECT_THROW(encode_command({1, CommandCode::stop_recording, 5}), std::invalid_argument);
    EXPECT_THROW(encode_position_batch({}), std::invalid_argument);
}

TEST(WireV1RoundTrip, EveryTruncationIsRefused) {
    std::vector<std::vector<std::uint8_t>> frames = {
        seal_frame(FrameType::position_batch, 7, 1, encode_position_batch(walk()), test_key()),
        seal_frame(FrameType::status, 7, 1, encode_status(status()), test_key()),
        seal_frame(FrameType::command, 7, 1, encode_command({5, CommandCode::set_estimator, 2}), test_key()),
        seal_frame(FrameType::command_ack, 7, 1, encode_ack({5, AckResult::done}), test_key()),
        seal_frame(FrameType::receipt, 7, 1, encode_receipt({9, 0xFFu}), test_key()),
    };
    for (const auto& f : frames) {
        for (std::size_t n = 0; n < f.size(); ++n) {
            Envelope env;
            const std::span<const std::uint8_t> cut(f.data(), n);
            // Too short for an envelope, or the payload shorter than its fields: either the
            // envelope or the payload decoder refuses (the MIC would too, see the verifier tests).
            if (open_envelope(cut, env)) continue;
            std::error_code e;
            switch (env.type) {
                case FrameType::position_batch: { PositionBatch b; e = decode_position_batch(env.payload, b); break; }
                case FrameType::status: { StatusReport s; e = decode_status(env.payload, s); break; }
                case FrameType::command: { NodeCommand c; e = decode_command(env.payload, c); break; }
                case FrameType::command_ack: { CommandAck a; e = decode_ack(env.payload, a); break; }
                case FrameType::receipt: { Receipt r; e = decode_receipt(env.payload, r); break; }
            }
            // A batch cut exactly between two fixes is a valid shorter batch: the MIC catches it.
            if (!e) {
                EXPECT_EQ(env.type, FrameType::position_batch) << "cut at " << n;
                continue;
            }
        }
    }
}

TEST(WireV1Position, TruncatedPayloadsAreTooShort) {
    const auto p = encode_position_batch(single_fix());
    for (std::size_t n = 0; n < p.size(); ++n) {
        PositionBatch b;
        EXPECT_EQ(decode_position_batch(std::span<const std::uint8_t>(p.data(), n), b), WireError::too_short) << n;
    }
}

TEST(WireV1Position, IrregularIntervalsHeadingChangesAndStops) {
    PositionBatch b = walk(6);
    b.fixes[2].t_10ms += 37;     // a late fix: dt 137 then 63
    b.fixes[3].heading = 200;    // a turn
    b.fixes[4].stationary = true;
    b.fixes[5].z_cm = -250;      // a step down
    PositionBatch back;
    ASSERT_FALSE(decode_position_batch(encode_position_batch(b), back));
    EXPECT_EQ(back, b);
    PositionBatch not_increasing = walk(3);
    not_increasing.fixes[2].t_10ms = not_increasing.fixes[1].t_10ms;
    EXPECT_THROW(encode_position_batch(not_increasing), std::invalid_argument);
}

TEST(WireV1Position, NonCanonicalDeltasAreRefused) {
    // Key fix, then a delta that sends dt = 100 (the default) explicitly: refused, so each batch
    // has one encoding. Then one that repeats the heading.
    const std::string key = "0c" "00" "00" "00" "00" "15";
    PositionBatch b;
    EXPECT_EQ(decode_position_batch(from_hex(key + "000004" "64"), b), WireError::bad_value);
    EXPECT_EQ(decode_position_batch(from_hex(key + "000002" "15"), b), WireError::bad_value);
    EXPECT_EQ(decode_position_batch(from_hex(key + "000004" "00"), b), WireError::bad_value);  // dt 0
    ASSERT_FALSE(decode_position_batch(from_hex(key + "000002" "16"), b));
    EXPECT_EQ(b.fixes.size(), 2u);
    EXPECT_EQ(b.fixes[1].t_10ms, 100u);
    EXPECT_EQ(b.fixes[1].heading, 0x16);
}

// decode(encode(x)) == x within the wire's resolution, over random walks with turns, stops,
// jitter, missed fixes and far excursions.
TEST(WireV1Position, PropertyRandomFixSequencesRoundTrip) {
    std::mt19937 rng(20261214);
    std::normal_distribution<double> noise(0.0, 0.05);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int trial = 0; trial < 300; ++trial) {
        const std::size_t n = 1 + rng() % 40;
        std::vector<Fix> in;
        double t = unit(rng) * 20000.0, heading = unit(rng) * 6.28;
        Eigen::Vector3d p(unit(rng) * 4000 - 2000, unit(rng) * 4000 - 2000, unit(rng) * 20 - 10);
        const double speed = unit(rng) * 3.0;
        for (std::size_t k = 0; k < n; ++k) {
            Fix f;
            f.t_s = t;
            f.pos_m = p;
            const double roll = noise(rng), pitch = noise(rng);
            f.q_body_to_enu = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
            f.stationary = unit(rng) < 0.2;
            f.recording = trial % 2 == 0;
            in.push_back(f);
            const double dt = unit(rng) < 0.8 ? 1.0 : 0.01 * static_cast<double>(1 + rng() % 500);
            t += dt;
            heading += noise(rng) * 4;
            p += dt * speed * Eigen::Vector3d(std::cos(heading), std::sin(heading), noise(rng)) + Eigen::Vector3d(noise(rng), noise(rng), 0);
        }
        PositionBatch b;
        b.track_id = static_cast<std::uint16_t>(rng() % 65536);
        b.recording = in.front().recording;
        for (const Fix& f : in) b.fixes.push_back(to_wire(f));
        const auto payload = encode_position_batch(b);
        PositionBatch back;
        ASSERT_FALSE(decode_position_batch(payload, back)) << "trial " << trial;
        ASSERT_EQ(back, b);
        const std::vector<Fix> out = to_fixes(9, back);
        ASSERT_EQ(out.size(), in.size());
        for (std::size_t k = 0; k < n; ++k) {
            EXPECT_NEAR(out[k].t_s, in[k].t_s, 0.005 + 1e-9);
            EXPECT_LE((out[k].pos_m - in[k].pos_m).cwiseAbs().maxCoeff(), 0.005 + 1e-9);
            // Heading within half a step (1/512 turn), compared as the yaw of the body x axis.
            const Eigen::Vector3d xi = in[k].q_body_to_enu * Eigen::Vector3d::UnitX(), xo = out[k].q_body_to_enu * Eigen::Vector3d::UnitX();
            const double d = std::remainder(std::atan2(xi.y(), xi.x()) - std::atan2(xo.y(), xo.x()), 2 * std::numbers::pi);
            EXPECT_LE(std::abs(d), std::numbers::pi / 256 + 1e-9);
            EXPECT_EQ(out[k].stationary, in[k].stationary);
            EXPECT_EQ(out[k].recording, b.recording);
            EXPECT_EQ(out[k].track_id, b.track_id);
            EXPECT_EQ(out[k].node_id, 9);
        }
    }
}

TEST(WireV1Position, QuantisationSaturatesAndZeroesNonFinite) {
    Fix f;
    f.t_s = std::nan("");
    f.pos_m = Eigen::Vector3d(1e9, -1e9, std::numeric_limits<double>::infinity());
    const WireFix w = to_wire(f);
    EXPECT_EQ(w.t_10ms, 0u);
    EXPECT_EQ(w.x_cm, std::numeric_limits<std::int32_t>::max());
    EXPECT_EQ(w.y_cm, -std::numeric_limits<std::int32_t>::max());
    EXPECT_EQ(w.z_cm, 0);
    PositionBatch b;
    b.fixes = {w, w};
    b.fixes[1].t_10ms = 1;
    b.fixes[1].x_cm = std::numeric_limits<std::int32_t>::min();
    PositionBatch back;
    ASSERT_FALSE(decode_position_batch(encode_position_batch(b), back));
    EXPECT_EQ(back, b);
}

TEST(WireV1Counter, ReconstructsAcrossTheWrap) {
    EXPECT_EQ(reconstruct_counter(std::nullopt, 5), 5u);
    EXPECT_EQ(reconstruct_counter(4u, 5), 5u);
    EXPECT_EQ(reconstruct_counter(0xFFFFu, 0x0000), 0x10000u);  // the wrap
    EXPECT_EQ(reconstruct_counter(0x1FFF0u, 0x0003), 0x20003u);
    EXPECT_EQ(reconstruct_counter(0x12345u, 0x2345), 0x22345u);  // the same low bits: the next round
    EXPECT_EQ(reconstruct_counter(0x12345u, 0x2000), 0x22000u);  // older low bits: the next round
    EXPECT_EQ(reconstruct_counter(0xFFFF0000u, 0xFFFF), 0xFFFFFFFFu);
    EXPECT_FALSE(reconstruct_counter(0xFFFFFFFFu, 0x0000));  // exhausted
    EXPECT_FALSE(reconstruct_counter(0xFFFF1234u, 0x1234));
    // The 8-bit form (the short counter).
    EXPECT_EQ(reconstruct_counter(0x1234u, 0x35, 8), 0x1235u);
    EXPECT_EQ(reconstruct_counter(0x12FFu, 0x02, 8), 0x1302u);  // across its wrap
    EXPECT_EQ(reconstruct_counter(0x1234u, 0x34, 8), 0x1334u);  // the same low bits: the next round
    EXPECT_EQ(reconstruct_counter(0x1234u, 0x33, 8), 0x1333u);  // 255 ahead: the farthest it reaches
    EXPECT_EQ(reconstruct_counter(std::nullopt, 0x1FF, 8), 0xFFu);  // only the low bits count
    EXPECT_FALSE(reconstruct_counter(0xFFFFFFF0u, 0x05, 8));
}

TEST(WireV1Position, WrappedKeyTimeIsPlacedNearestItsReference) {
    PositionBatch b = walk(3);  // times 360000, 360100, 360200 (low 16 bits 0x7e40...)
    b.key_time_wrapped = true;
    const std::vector<WireFix> truth = b.fixes;
    PositionBatch d;
    ASSERT_FALSE(decode_position_batch(encode_position_batch(b), d, true));
    EXPECT_TRUE(d.key_time_wrapped);
    EXPECT_EQ(d.fixes[0].t_10ms, 360000u & 0xFFFF);
    EXPECT_EQ(d.fixes[2].t_10ms - d.fixes[0].t_10ms, 200u);  // the deltas ride along
    for (std::int64_t off : {-kWrappedTimeReach10ms, std::int64_t{-1}, std::int64_t{0}, std::int64_t{5000},
                             kWrappedTimeReach10ms}) {
        PositionBatch r = d;
        ASSERT_TRUE(resolve_wrapped_time(r, static_cast<std::uint32_t>(360000 + off))) << off;
        EXPECT_EQ(r.fixes, truth) << "reference " << off << " ticks from the key time";
        EXPECT_FALSE(r.key_time_wrapped);
    }
    // Past the reach the nearest value is a wrap away: this is why the node sends the form only
    // within reach of everything the gateway may hold.
    PositionBatch far = d;
    ASSERT_TRUE(resolve_wrapped_time(far, 360000 + kWrappedTimeReach10ms + 2));
    EXPECT_EQ(far.fixes[0].t_10ms, 360000u + 65536u);
    // A result below 0 or above 2^32 - 1 is refused.
    PositionBatch early;
    early.fixes.push_back({0xFFF0, 0, 0, 0, 0, false});
    early.key_time_wrapped = true;
    EXPECT_FALSE(resolve_wrapped_time(early, 5));
    EXPECT_TRUE(early.key_time_wrapped);
    PositionBatch late;
    late.fixes.push_back({0x0010, 0, 0, 0, 0, false});
    late.key_time_wrapped = true;
    EXPECT_FALSE(resolve_wrapped_time(late, 0xFFFFFFF0u));
    // A batch in the long form is left alone.
    PositionBatch plain = walk(2);
    EXPECT_TRUE(resolve_wrapped_time(plain, 5));
    EXPECT_EQ(plain.fixes, walk(2).fixes);
    // Cut inside the 2-byte key time: too short.
    const auto bytes = encode_position_batch(b);
    EXPECT_EQ(decode_position_batch(std::span(bytes).first(2), d, true), WireError::too_short);
}

}  // namespace
}  // namespace reckon::wire::v1
