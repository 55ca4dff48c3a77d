#include "common/hw/clock.hpp"
#include "common/hw/hw_error.hpp"
#include "common/hw/sx127x/sx1276_emulator.hpp"
#include "common/hw/sx127x/sx127x_driver.hpp"
#include "common/hw/sx127x/sx127x_registers.hpp"
#include "common/hw/sx127x/virtual_air.hpp"
#include "common/wire/lora_airtime.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <memory>
#include <system_error>
#include <vector>

namespace reckon::hw {
namespace {

using namespace std::chrono_literals;

// One emulated radio with its own socket on the virtual air; all radios share one manual clock.
struct Node {
    Node(Clock& clock, LinkModel link = {}) : chip(clock, &air, link), radio(chip, chip.reset(), chip.dio0(), clock) {}
    VirtualAir air;
    Sx1276Emulator chip;
    Sx127x radio;
};

class VirtualAirLink : public ::testing::Test {
protected:
    void SetUp() override {
        a = std::make_unique<Node>(clock);
        LinkModel link;
        link.rssi_dbm = -97.0;
        link.snr_db = 7.5;
        link.noise_floor_dbm = -118.0;
        b = std::make_unique<Node>(clock, link);
        // Only A knows B; B learns A from the first frame it hears.
        a->air.add_peer(b->air.port());
        ASSERT_FALSE(a->radio.init()) << a->radio.last_error();
        ASSERT_FALSE(b->radio.init()) << b->radio.last_error();
        ASSERT_FALSE(a->radio.configure(config)) << a->radio.last_error();
        ASSERT_FALSE(b->radio.configure(config)) << b->radio.last_error();
    }
    ManualClock clock;
    LoraConfig config;
    std::unique_ptr<Node> a, b;
    const std::vector<std::uint8_t> payload = {0x52, 0x4B, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07};
};

TEST_F(VirtualAirLink, PacketArrivesWithConfiguredRssiAndSnr) {
    ASSERT_FALSE(b->radio.start_receive());
    const auto t0 = clock.now();
    ASSERT_FALSE(a->radio.transmit(payload, 1s)) << a->radio.last_error();
    LoraModulation mod;
    const double toa = time_on_air_s(mod, payload.size());
    EXPECT_NEAR(std::chrono::duration<double>(clock.now() - t0).count(), toa, 1e-9);

    Packet p;
    bool got = false;
    ASSERT_FALSE(b->radio.receive(100ms, p, got)) << b->radio.last_error();
    ASSERT_TRUE(got);
    EXPECT_EQ(p.bytes, payload);
    EXPECT_FALSE(p.crc_error);
    EXPECT_DOUBLE_EQ(p.snr_db, 7.5);
    EXPECT_DOUBLE_EQ(p.rssi_dbm, -97.0);
    double noise = 0;
    ASSERT_FALSE(b->radio.current_rssi_dbm(noise));
    EXPECT_DOUBLE_EQ(noise, -118.0);

    // Nothing more on the air: the next receive times out on the clock.
    const auto t1 = clock.now();
    ASSERT_FALSE(b->radio.receive(50ms, p, got));
    EXPECT_FALSE(got);
    EXPECT_EQ(clock.now() - t1, 50ms);
}

TEST_F(VirtualAirLink, ReceiverAnswersASenderItLearnedFromTheAir) {
    ASSERT_FALSE(b->radio.start_receive());
    ASSERT_FALSE(a->radio.transmit(payload, 1s));
    Packet p;
    bool got = false;
    ASSERT_FALSE(b->radio.receive(100ms, p, got));
    ASSERT_TRUE(got);
    EXPECT_EQ(b->air.peer_count(), 1u);

    ASSERT_FALSE(a->radio.start_receive());
    const std::vector<std::uint8_t> reply = {0xAC, 0x4B};
    ASSERT_FALSE(b->radio.transmit(reply, 1s));
    ASSERT_FALSE(a->radio.receive(100ms, p, got));
    ASSERT_TRUE(got);
    EXPECT_EQ(p.bytes, reply);
    EXPECT_DOUBLE_EQ(p.rssi_dbm, -80.0);  // A's default link
    EXPECT_DOUBLE_EQ(p.snr_db, 9.0);
}

TEST_F(VirtualAirLink, SeveralPacketsAreReceivedInOrder) {
    ASSERT_FALSE(b->radio.start_receive());
    for (std::uint8_t i = 1; i <= 3; ++i) {
        const std::vector<std::uint8_t> pl(40, i);
        ASSERT_FALSE(a->radio.transmit(pl, 1s));
    }
    for (std::uint8_t i = 1; i <= 3; ++i) {
        Packet p;
        bool got = false;
        ASSERT_FALSE(b->radio.receive(100ms, p, got));
        ASSERT_TRUE(got) << int(i);
        EXPECT_EQ(p.bytes, std::vector<std::uint8_t>(40, i));
    }
}

TEST_F(VirtualAirLink, MismatchedSpreadingFactorSyncWordOrFrequencyIsNotHeard) {
    for (int variant = 0; variant < 3; ++variant) {
        LoraConfig other = config;
        if (variant == 0) other.spreading_factor = 8;
        if (variant == 1) other.sync_word = 0x34;
        if (variant == 2) other.frequency_hz = 868'300'000;
        ASSERT_FALSE(b->radio.configure(other));
        ASSERT_FALSE(b->radio.start_receive());
        ASSERT_FALSE(a->radio.transmit(payload, 2s));
        Packet p;
        bool got = true;
        ASSERT_FALSE(b->radio.receive(20ms, p, got));
        EXPECT_FALSE(got) << "variant " << variant;
    }
    EXPECT_EQ(b->chip.frames_received(), 0u);
    // Matching again: heard.
    ASSERT_FALSE(b->radio.configure(config));
    ASSERT_FALSE(b->radio.start_receive());
    ASSERT_FALSE(a->radio.transmit(payload, 1s));
    Packet p;
    bool got = false;
    ASSERT_FALSE(b->radio.receive(20ms, p, got));
    EXPECT_TRUE(got);
}

TEST_F(VirtualAirLink, ReceiverNotInRxHearsNothing) {
    ASSERT_FALSE(a->radio.transmit(payload, 1s));  // B is in standby
    ASSERT_FALSE(b->radio.start_receive());
    Packet p;
    bool got = true;
    ASSERT_FALSE(b->radio.receive(20ms, p, got));
    EXPECT_FALSE(got);
}

TEST_F(VirtualAirLink, CorruptedPacketSurfacesAsCrcError) {
    LinkModel bad;
    bad.corruption_probability = 1.0;
    b->chip.set_link(bad);
    ASSERT_FALSE(b->radio.start_receive());
    ASSERT_FALSE(a->radio.transmit(payload, 1s));
    Packet p;
    bool got = false;
    ASSERT_FALSE(b->radio.receive(100ms, p, got));
    ASSERT_TRUE(got);
    EXPECT_TRUE(p.crc_error);
    EXPECT_EQ(p.bytes.size(), payload.size());
    EXPECT_NE(p.bytes, payload);
}

TEST_F(VirtualAirLink, LossModelDropsFramesDeterministically) {
    LinkModel lossy;
    lossy.loss_probability = 0.5;
    lossy.seed = 7;
    b->chip.set_link(lossy);
    ASSERT_FALSE(b->radio.start_receive());
    int heard = 0;
    for (int i = 0; i < 20; ++i) {
        ASSERT_FALSE(a->radio.transmit(payload, 1s));
        Packet p;
        bool got = false;
        ASSERT_FALSE(b->radio.receive(1ms, p, got));
        heard += got ? 1 : 0;
    }
    EXPECT_EQ(heard + static_cast<int>(b->chip.frames_lost()), 20);
    EXPECT_GT(heard, 3);
    EXPECT_LT(heard, 17);
}

TEST_F(VirtualAirLink, ChannelActivityDetectsATransmissionInProgress) {
    bool detected = true;
    ASSERT_FALSE(b->radio.channel_activity(100ms, detected)) << b->radio.last_error();
    EXPECT_FALSE(detected);

    LoraConfig slow = config;
    slow.spreading_factor = 10;
    ASSERT_FALSE(a->radio.configure(slow));
    ASSERT_FALSE(b->radio.configure(slow));
    ASSERT_FALSE(a->radio.start_transmit(payload));
    ASSERT_FALSE(b->radio.channel_activity(100ms, detected)) << b->radio.last_error();
    EXPECT_TRUE(detected);
    ASSERT_FALSE(a->radio.finish_transmit(1s)) << a->radio.last_error();
    // Once it is over the channel is free again.
    ASSERT_FALSE(b->radio.channel_activity(100ms, detected));
    EXPECT_FALSE(detected);
}

TEST_F(VirtualAirLink, Sf6ImplicitHeaderPacketsOfTheAgreedLength) {
    LoraConfig sf6 = config;
    sf6.spreading_factor = 6;
    sf6.explicit_header = false;
    sf6.implicit_payload_length = payload.size();
    ASSERT_FALSE(a->radio.configure(sf6)) << a->radio.last_error();
    ASSERT_FALSE(b->radio.configure(sf6));
    ASSERT_FALSE(b->radio.start_receive());
    ASSERT_FALSE(a->radio.transmit(payload, 1s)) << a->radio.last_error();
    Packet p;
    bool got = false;
    ASSERT_FALSE(b->radio.receive(100ms, p, got));
    ASSERT_TRUE(got);
    EXPECT_EQ(p.bytes, payload);
    // An explicit-header receiver at SF7 does not hear SF6 frames.
    ASSERT_FALSE(b->radio.configure(config));
    ASSERT_FALSE(b->radio.start_receive());
    ASSERT_FALSE(a->radio.transmit(payload, 1s));
    ASSERT_FALSE(b->radio.receive(10ms, p, got));
    EXPECT_FALSE(got);
}

TEST(VirtualAir, FrameEncodingRoundTripsAndRejectsGarbage) {
    AirFrame f;
    f.kind = AirFrame::Kind::frame;
    f.frequency_hz = 868'100'000;
    f.spreading_factor = 9;
    f.bandwidth_hz = 250'000;
    f.coding_rate_denominator = 7;
    f.sync_word = 0x34;
    f.crc_on = false;
    f.implicit_header = true;
    f.airtime_ns = 123'456'789;
    f.payload = {1, 2, 3};
    const auto bytes = encode_air_frame(f);
    EXPECT_EQ(bytes.size(), 27u + 3u);
    const auto back = decode_air_frame(bytes);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->frequency_hz, f.frequency_hz);
    EXPECT_EQ(back->spreading_factor, 9);
    EXPECT_EQ(back->bandwidth_hz, 250'000u);
    EXPECT_EQ(back->coding_rate_denominator, 7);
    EXPECT_EQ(back->sync_word, 0x34);
    EXPECT_FALSE(back->crc_on);
    EXPECT_TRUE(back->implicit_header);
    EXPECT_EQ(back->airtime_ns, 123'456'789u);
    EXPECT_EQ(back->payload, f.payload);

    auto truncated = bytes;
    truncated.pop_back();
    EXPECT_FALSE(decode_air_frame(truncated));
    auto bad_magic = bytes;
    bad_magic[0] = 'X';
    EXPECT_FALSE(decode_air_frame(bad_magic));
    auto bad_kind = bytes;
    bad_kind[5] = 9;
    EXPECT_FALSE(decode_air_frame(bad_kind));
}

TEST(VirtualAir, GarbageDatagramsAreCountedAndSkipped) {
    VirtualAir rx;
    VirtualAir tx;
    tx.add_peer(rx.port());
    {
        const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
        ASSERT_GE(fd, 0);
        sockaddr_in to{};
        to.sin_family = AF_INET;
        to.sin_port = htons(rx.port());
        to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        const char junk[] = "not a LoRa frame at all";
        EXPECT_EQ(::sendto(fd, junk, sizeof junk, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
                  static_cast<ssize_t>(sizeof junk));
        ::close(fd);
    }
    AirFrame f;
    f.payload = {9};
    tx.send(f);
    EXPECT_EQ(tx.sent(), 1u);
    const auto got = rx.receive(100ms);
    ASSERT_TRUE(got);
    EXPECT_EQ(got->payload, f.payload);
    EXPECT_EQ(rx.malformed(), 1u);
    EXPECT_EQ(rx.peer_count(), 1u);  // the junk sender is not learned; tx is
    EXPECT_FALSE(rx.receive(0ms));
}

TEST(VirtualAir, LowBandPacketUsesTheLfOffsetAndNegativeSnr) {
    ManualClock clock;
    LinkModel weak;
    weak.rssi_dbm = -118.0;
    weak.snr_db = -7.25;
    Node a(clock), b(clock, weak);
    a.air.add_peer(b.air.port());
    LoraConfig c;
    c.frequency_hz = 433'175'000;
    c.spreading_factor = 12;  // LDRO on, 1.3 s packets, on the manual clock
    ASSERT_FALSE(a.radio.init());
    ASSERT_FALSE(b.radio.init());
    ASSERT_FALSE(a.radio.configure(c));
    ASSERT_FALSE(b.radio.configure(c));
    ASSERT_FALSE(b.radio.start_receive());
    const std::vector<std::uint8_t> payload(16, 0x42);
    const auto t0 = clock.now();
    ASSERT_FALSE(a.radio.transmit(payload, 3s)) << a.radio.last_error();
    EXPECT_EQ(clock.now() - t0, 1318912us);
    Packet p;
    bool got = false;
    ASSERT_FALSE(b.radio.receive(100ms, p, got));
    ASSERT_TRUE(got);
    EXPECT_EQ(p.bytes, payload);
    EXPECT_DOUBLE_EQ(p.snr_db, -7.25);
    EXPECT_NEAR(p.rssi_dbm, -118.0, 0.5);  // PacketRssi is whole dB
    EXPECT_EQ(b.chip.peek(sx127x::RegPktRssiValue), 53);  // -118 + 164 + 7.25, rounded
}

TEST(VirtualAir, RealTimeClockTransmitAndReceive) {
    // The path the demo runs: SteadyClock, so TX really lasts its 31 ms and RX really waits.
    SteadyClock clock;
    Node a(clock), b(clock);
    a.air.add_peer(b.air.port());
    ASSERT_FALSE(a.radio.init());
    ASSERT_FALSE(b.radio.init());
    ASSERT_FALSE(a.radio.configure(LoraConfig{}));
    ASSERT_FALSE(b.radio.configure(LoraConfig{}));
    ASSERT_FALSE(b.radio.start_receive());
    const std::vector<std::uint8_t> payload(5, 0x07);
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_FALSE(a.radio.transmit(payload, 1s)) << a.radio.last_error();
    EXPECT_GE(std::chrono::steady_clock::now() - t0, 30ms);
    Packet p;
    bool got = false;
    ASSERT_FALSE(b.radio.receive(500ms, p, got));
    ASSERT_TRUE(got);
    EXPECT_EQ(p.bytes, payload);
}

TEST(VirtualAir, BindingAPortInUseNamesTheAddress) {
    VirtualAir first;
    try {
        VirtualAir second(first.port());
        FAIL() << "second bind succeeded";
    } catch (const std::system_error& e) {
        EXPECT_EQ(e.code().value(), EADDRINUSE);
        EXPECT_NE(std::string(e.what()).find(std::to_string(first.port())), std::string::npos) << e.what();
    }
    EXPECT_THROW(VirtualAir(0, "not-an-address"), std::invalid_argument);
}

}  // namespace
}  // namespace reckon::hw
