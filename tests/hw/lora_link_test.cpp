#include "common/hw/hw_error.hpp"
#include "common/hw/lora_link.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

namespace reckon::hw {
namespace {

using namespace std::chrono_literals;

// A radio whose air is a list: packets "arrive" only while it is receiving, as on a real chip.
class FakeRadio final : public LoraTransceiver {
public:
    std::error_code transmit(std::span<const std::uint8_t> payload) override {
        std::lock_guard lock(m);
        receiving = false;
        if (fail_tx) return make_error_code(Errc::timeout);
        sent.emplace_back(payload.begin(), payload.end());
        // The other side answers the n-th uplink right away, as a gateway does in the window.
        if (answer_each_uplink) pending.push_back({{0xAC, static_cast<std::uint8_t>(sent.size())}, -80.0, 7.5, false});
        return {};
    }
    std::error_code start_receive() override {
        std::lock_guard lock(m);
        receiving = true;
        ++receive_starts;
        return {};
    }
    std::error_code receive(std::chrono::nanoseconds timeout, std::optional<LoraPacket>& out) override {
        {
            std::lock_guard lock(m);
            if (receiving && !pending.empty()) {
                out = pending.front();
                pending.erase(pending.begin());
                return {};
            }
        }
        std::this_thread::sleep_for(std::min<std::chrono::nanoseconds>(timeout, 1ms));
        return {};
    }
    std::error_code standby() override {
        std::lock_guard lock(m);
        receiving = false;
        // Whatever is on air while the radio does not listen is lost.
        pending.clear();
        return {};
    }
    std::string describe() const override { return "fake radio"; }

    void put_on_air(LoraPacket p) {
        std::lock_guard lock(m);
        pending.push_back(std::move(p));
    }

    std::mutex m;
    bool receiving = false;
    bool fail_tx = false;
    bool answer_each_uplink = false;
    int receive_starts = 0;
    std::vector<std::vector<std::uint8_t>> sent;
    std::vector<LoraPacket> pending;
};

template <class Pred>
bool eventually(Pred p) {
    for (int i = 0; i < 2000; ++i) {
        if (p()) return true;
        std::this_thread::sleep_for(1ms);
    }
    return false;
}

TEST(LoraLink, ClassAHearsTheAnswerInTheWindowAfterEachUplink) {
    FakeRadio radio;
    radio.answer_each_uplink = true;
    std::mutex m;
    std::vector<LoraPacket> heard;
    LoraLink link(radio, LoraLink::Mode::class_a, 50ms, 8, [&](LoraPacket p) {
        std::lock_guard lock(m);
        heard.push_back(std::move(p));
    });
    link.start();
    link.send({1, 2, 3});
    link.send({4, 5});
    ASSERT_TRUE(eventually([&] { return link.stats().received == 2; }));
    link.stop();
    ASSERT_EQ(radio.sent.size(), 2u);
    EXPECT_EQ(radio.sent[0], (std::vector<std::uint8_t>{1, 2, 3}));
    ASSERT_EQ(heard.size(), 2u);
    EXPECT_EQ(heard[1].bytes, (std::vector<std::uint8_t>{0xAC, 2}));
    EXPECT_DOUBLE_EQ(heard[0].rssi_dbm, -80.0);
    EXPECT_FALSE(radio.receiving);  // back to standby after the window
}

TEST(LoraLink, ClassADoesNotHearOutsideItsWindow) {
    FakeRadio radio;
    std::atomic<int> heard{0};
    LoraLink link(radio, LoraLink::Mode::class_a, 10ms, 8, [&](LoraPacket) { ++heard; });
    link.start();
    link.send({1});
    ASSERT_TRUE(eventually([&] { return link.stats().sent == 1; }));
    std::this_thread::sleep_for(40ms);  // the window has closed
    radio.put_on_air({{9}, -90.0, 1.0, false});
    std::this_thread::sleep_for(20ms);
    link.stop();
    EXPECT_EQ(heard.load(), 0);
}

TEST(LoraLink, AlwaysListeningHearsAndSendsAndListensAgain) {
    FakeRadio radio;
    std::atomic<int> heard{0};
    LoraLink link(radio, LoraLink::Mode::always_listening, 0ms, 8, [&](LoraPacket p) {
        if (p.crc_error) return;
        ++heard;
    });
    link.start();
    radio.put_on_air({{7, 7}, -70.0, 9.0, false});
    ASSERT_TRUE(eventually([&] { return heard.load() == 1; }));
    link.send({0xD0});
    ASSERT_TRUE(eventually([&] { return link.stats().sent == 1; }));
    radio.put_on_air({{8}, -70.0, 9.0, true});
    ASSERT_TRUE(eventually([&] { return link.stats().crc_errors == 1; }));
    link.stop();
    EXPECT_EQ(heard.load(), 1);
    EXPECT_GE(radio.receive_starts, 2);  // once at start, once after sending
}

TEST(LoraLink, AFullQueueDropsTheOldestAndCountsIt) {
    FakeRadio radio;
    LoraLink link(radio, LoraLink::Mode::class_a, 0ms, 2, [](LoraPacket) {});
    EXPECT_TRUE(link.send({1}));
    EXPECT_TRUE(link.send({2}));
    EXPECT_FALSE(link.send({3}));
    EXPECT_EQ(link.stats().dropped, 1u);
    link.start();
    ASSERT_TRUE(eventually([&] { return link.stats().sent == 2; }));
    link.stop();
    EXPECT_EQ(radio.sent[0], (std::vector<std::uint8_t>{2}));
}

TEST(LoraLink, TransmitFailuresAreCountedWithTheRadioNamed) {
    FakeRadio radio;
    radio.fail_tx = true;
    LoraLink link(radio, LoraLink::Mode::class_a, 0ms, 4, [](LoraPacket) {});
    link.start();
    link.send({1});
    ASSERT_TRUE(eventually([&] { return link.stats().tx_errors == 1; }));
    link.stop();
    const auto s = link.stats();
    EXPECT_EQ(s.sent, 0u);
    EXPECT_NE(s.last_error.find("fake radio"), std::string::npos);
    EXPECT_NE(s.last_error.find("timed out"), std::string::npos);
}

}  // namespace
}  // namespace reckon::hw
