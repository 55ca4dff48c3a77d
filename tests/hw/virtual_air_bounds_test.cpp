// What a hostile sender on the virtual air can make a radio hold: the peer table, the carriers
// remembered for CAD and the frames waiting for the host are bounded; datagrams that are no
// LoRa frame are refused and counted. Against the real UDP sockets on loopback.
#include "common/hw/clock.hpp"
#include "common/hw/sx127x/sx1276_emulator.hpp"
#include "common/hw/sx127x/sx127x_driver.hpp"
#include "common/hw/sx127x/virtual_air.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <limits>
#include <memory>
#include <vector>

namespace reckon::hw {
namespace {

using namespace std::chrono_literals;

/// Sends one datagram to `port` on loopback from a fresh socket (a fresh source port, as a
/// spoofer would use), then closes it.
void send_datagram_from_new_port(std::uint16_t port, const std::vector<std::uint8_t>& bytes) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    ASSERT_GE(fd, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(bytes.size()));
    ::close(fd);
}

/// A frame the default LoraConfig receiver hears.
AirFrame matching_frame(std::vector<std::uint8_t> payload, AirFrame::Kind kind = AirFrame::Kind::frame) {
    const LoraConfig c;
    AirFrame f;
    f.kind = kind;
    f.frequency_hz = c.frequency_hz;
    f.spreading_factor = static_cast<std::uint8_t>(c.spreading_factor);
    f.bandwidth_hz = c.bandwidth_hz;
    f.coding_rate_denominator = static_cast<std::uint8_t>(c.coding_rate_denominator);
    f.sync_word = c.sync_word;
    f.airtime_ns = 30'000'000;
    f.payload = std::move(payload);
    return f;
}

/// Every frame waiting on `air` (up to `wait` for the first).
std::vector<AirFrame> drain(VirtualAir& air, std::chrono::milliseconds wait = 50ms) {
    std::vector<AirFrame> out;
    while (auto f = air.receive(out.empty() ? wait : 5ms)) out.push_back(*f);
    return out;
}

TEST(VirtualAirPeers, LearnedPeersAreBoundedAndTheLeastRecentlyHeardIsForgotten) {
    ManualClock clock;
    VirtualAir gateway(0, "127.0.0.1", VirtualAirLimits{3, 60s}, &clock);
    std::vector<std::unique_ptr<VirtualAir>> senders;
    for (int i = 0; i < 5; ++i) {
        senders.push_back(std::make_unique<VirtualAir>());
        senders.back()->add_peer(gateway.port());
        senders.back()->send(matching_frame({static_cast<std::uint8_t>(i)}));
        ASSERT_TRUE(gateway.receive(500ms)) << i;
        clock.advance(1s);
    }
    EXPECT_EQ(gateway.peer_count(), 3u);
    EXPECT_EQ(gateway.peers_evicted(), 2u);
    // Senders 2, 3 and 4 are the most recently heard; 0 and 1 were forgotten.
    gateway.send(matching_frame({0xAA}));
    EXPECT_EQ(gateway.sent(), 3u);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(drain(*senders[i], 20ms).size(), i >= 2 ? 1u : 0u) << "sender " << i;

    // Heard again, sender 2 becomes the most recent: the next newcomer pushes out sender 3.
    senders[2]->send(matching_frame({2}));
    ASSERT_TRUE(gateway.receive(500ms));
    senders[0]->send(matching_frame({0}));
    ASSERT_TRUE(gateway.receive(500ms));
    EXPECT_EQ(gateway.peers_evicted(), 3u);
    gateway.send(matching_frame({0xBB}));
    for (int i : {0, 2, 4}) EXPECT_EQ(drain(*senders[i], 20ms).size(), 1u) << "sender " << i;
    for (int i : {1, 3}) EXPECT_TRUE(drain(*senders[i], 20ms).empty()) << "sender " << i;
}

TEST(VirtualAirPeers, PeersNotHeardForTheExpiryAreForgottenButAddedOnesStay) {
    ManualClock clock;
    VirtualAir gateway(0, "127.0.0.1", VirtualAirLimits{8, 10s}, &clock);
    VirtualAir fixed, learned;
    gateway.add_peer(fixed.port());
    learned.add_peer(gateway.port());
    learned.send(matching_frame({1}));
    ASSERT_TRUE(gateway.receive(500ms));
    EXPECT_EQ(gateway.peer_count(), 2u);

    clock.advance(9s);  // within the expiry: still answered
    gateway.send(matching_frame({2}));
    EXPECT_EQ(drain(learned).size(), 1u);
    clock.advance(2s);  // 11 s since last heard
    gateway.send(matching_frame({3}));
    EXPECT_TRUE(drain(learned, 20ms).empty());
    EXPECT_EQ(gateway.peers_expired(), 1u);
    EXPECT_EQ(gateway.peer_count(), 1u);
    EXPECT_EQ(drain(fixed).size(), 2u);  // the added peer heard both

    // Heard again, it is learned again.
    learned.send(matching_frame({4}));
    ASSERT_TRUE(gateway.receive(500ms));
    gateway.send(matching_frame({5}));
    EXPECT_EQ(drain(learned).size(), 1u);
}

TEST(VirtualAirPeers, AFloodOfSpoofedSendersDoesNotDrownTheAnswerToARealNode) {
    // The default table; 3000 one-shot source ports, then the real node's uplink.
    VirtualAir gateway;
    const auto spoof = encode_air_frame(matching_frame({0x55}));
    for (int i = 0; i < 3000; ++i) {
        send_datagram_from_new_port(gateway.port(), spoof);
        while (gateway.receive(0ms)) {
        }
    }
    while (gateway.receive(20ms)) {
    }
    const std::size_t limit = VirtualAirLimits{}.learned_peer_limit;
    EXPECT_EQ(gateway.peer_count(), limit);
    EXPECT_GE(gateway.peers_evicted(), 3000u - limit - 100u);  // a few may have been lost by the kernel

    VirtualAir node;
    node.add_peer(gateway.port());
    node.send(matching_frame({0x01}));
    ASSERT_TRUE(gateway.receive(500ms));
    const auto sent_before = gateway.sent() + gateway.send_errors();
    const auto t0 = std::chrono::steady_clock::now();
    gateway.send(matching_frame({0x02}));
    const auto took = std::chrono::steady_clock::now() - t0;
    // One transmission costs at most one send per peer in the table, not one per port ever seen.
    EXPECT_LE(gateway.sent() + gateway.send_errors() - sent_before, limit);
    EXPECT_LT(took, 200ms);
    const auto heard = drain(node);
    ASSERT_EQ(heard.size(), 1u);
    EXPECT_EQ(heard[0].payload, std::vector<std::uint8_t>{0x02});
}

TEST(VirtualAirDatagrams, ModulationsNoSx127xCanUseAreNotFrames) {
    VirtualAir rx;
    AirFrame bad_sf = matching_frame({1});
    bad_sf.spreading_factor = 13;
    AirFrame bad_bw = matching_frame({2});
    bad_bw.bandwidth_hz = 100'000;
    AirFrame bad_cr = matching_frame({3});
    bad_cr.coding_rate_denominator = 9;
    for (const AirFrame& f : {bad_sf, bad_bw, bad_cr}) {
        EXPECT_FALSE(decode_air_frame(encode_air_frame(f)));
        send_datagram_from_new_port(rx.port(), encode_air_frame(f));
    }
    EXPECT_FALSE(rx.receive(50ms));
    EXPECT_EQ(rx.malformed(), 3u);
    EXPECT_EQ(rx.peer_count(), 0u);  // and their senders are not learned
    // Every SX127x bandwidth step, as the emulator rounds it, is one.
    for (std::uint32_t bw : {7813u, 10417u, 15625u, 20833u, 31250u, 41667u, 62500u, 125000u, 250000u, 500000u}) {
        AirFrame f = matching_frame({4});
        f.bandwidth_hz = bw;
        EXPECT_TRUE(decode_air_frame(encode_air_frame(f))) << bw;
    }
}

TEST(VirtualAirDatagrams, AnAbsurdAirTimeIsClampedToTheLongestLoRaFrame) {
    // Semtech's formula at SF12, 7.8 kHz, CR 4/8, 8-symbol preamble, 255 bytes: 428.25 symbols
    // of 2^12 / 7812.5 s.
    EXPECT_NEAR(std::chrono::duration<double>(longest_air_time()).count(), 428.25 * 4096.0 / 7812.5, 1e-6);
    VirtualAir rx;
    AirFrame f = matching_frame({1});
    f.airtime_ns = std::numeric_limits<std::uint64_t>::max();
    send_datagram_from_new_port(rx.port(), encode_air_frame(f));
    const auto got = rx.receive(500ms);
    ASSERT_TRUE(got);
    EXPECT_EQ(got->airtime_ns, static_cast<std::uint64_t>(longest_air_time().count()));
    EXPECT_EQ(rx.airtime_clamped(), 1u);
}

// The emulated chip behind the air, driven by the driver on a manual clock.
struct Radio {
    explicit Radio(Clock& clock) : chip(clock, &air), driver(chip, chip.reset(), chip.dio0(), clock) {}
    VirtualAir air;
    Sx1276Emulator chip;
    Sx127x driver;
};

TEST(Sx1276EmulatorBounds, CarriersWithAbsurdAirTimesAreBoundedAndEnd) {
    ManualClock clock;
    Radio rx(clock);
    ASSERT_FALSE(rx.driver.init()) << rx.driver.last_error();
    ASSERT_FALSE(rx.driver.configure(LoraConfig{})) << rx.driver.last_error();
    AirFrame carrier = matching_frame({}, AirFrame::Kind::carrier);
    carrier.airtime_ns = std::uint64_t{1} << 62;  // 146 years: never over, without the clamp
    const auto bytes = encode_air_frame(carrier);
    constexpr int kCarriers = 150;
    for (int i = 0; i < kCarriers; ++i) {
        send_datagram_from_new_port(rx.air.port(), bytes);
        if (i % 50 == 49) {
            bool level = false;
            ASSERT_FALSE(rx.chip.dio0().get(level));  // lets the chip take what is on the air
        }
    }
    bool detected = false;
    ASSERT_FALSE(rx.driver.channel_activity(100ms, detected)) << rx.driver.last_error();
    EXPECT_TRUE(detected);
    EXPECT_EQ(rx.chip.carriers_on_air(), Sx1276Emulator::kMaxCarriers);
    EXPECT_EQ(rx.chip.carriers_dropped(), kCarriers - Sx1276Emulator::kMaxCarriers);
    EXPECT_EQ(rx.air.airtime_clamped(), static_cast<std::uint64_t>(kCarriers));
    // Past the longest frame every carrier is over and the channel is free.
    clock.advance(longest_air_time() + 1s);
    ASSERT_FALSE(rx.driver.channel_activity(100ms, detected));
    EXPECT_FALSE(detected);
    EXPECT_EQ(rx.chip.carriers_on_air(), 0u);
}

TEST(Sx1276EmulatorBounds, FramesWaitingForTheHostAreBoundedAndTheOldestDropped) {
    ManualClock clock;
    Radio rx(clock);
    ASSERT_FALSE(rx.driver.init());
    ASSERT_FALSE(rx.driver.configure(LoraConfig{}));
    ASSERT_FALSE(rx.driver.start_receive());
    VirtualAir tx;
    tx.add_peer(rx.air.port());
    constexpr int kFrames = 100;
    for (int i = 0; i < kFrames; ++i) tx.send(matching_frame({static_cast<std::uint8_t>(i), 0x42}));
    // One step of the chip hears them all at once: the first goes to the FIFO, the rest wait.
    bool level = false;
    ASSERT_FALSE(rx.chip.dio0().get(level));
    EXPECT_TRUE(level);
    const std::uint64_t dropped = kFrames - 1 - Sx1276Emulator::kMaxRxBacklog;
    EXPECT_EQ(rx.chip.rx_backlog_dropped(), dropped);
    std::vector<std::uint8_t> firsts;
    for (;;) {
        Packet p;
        bool got = false;
        ASSERT_FALSE(rx.driver.receive(1ms, p, got));
        if (!got) break;
        firsts.push_back(p.bytes.at(0));
    }
    // The first heard, then the newest kMaxRxBacklog in order.
    ASSERT_EQ(firsts.size(), 1u + Sx1276Emulator::kMaxRxBacklog);
    EXPECT_EQ(firsts.front(), 0);
    for (std::size_t i = 1; i < firsts.size(); ++i) EXPECT_EQ(firsts[i], dropped + i) << i;
}

}  // namespace
}  // namespace reckon::hw
