// The running gateway over the emulated radio: a node's v1 frames go in over the virtual air,
// the answer comes back in the node's receive window, and what was accepted is in the database.
#include "gateway/gateway_app.hpp"

#include "common/hw/lora_link.hpp"
#include "common/hw/lora_radio.hpp"
#include "common/wire/v1_verifier.hpp"
#include "test_db.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <string>
#include <vector>

namespace reckon::gateway {
namespace gateway_app_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

namespace v1 = wire::v1;
using namespace std::chrono_literals;

constexpr std::uint16_t kNode = 7;
const wire::AesKey kKey = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};

/// The node's radio: class A, so it hears the gateway only in the window after each uplink.
class NodeRadio {
public:
    explicit NodeRadio(std::uint16_t gateway_port) {
        hw::LoraRadioSetup setup;
        setup.air_peers.push_back({"127.0.0.1", gateway_port});
        radio_ = std::make_unique<hw::LoraRadio>(setup);
        link_ = std::make_unique<hw::LoraLink>(radio_->transceiver(), hw::LoraLink::Mode::class_a, 300ms, 8,
                                               [this](hw::LoraPacket p) {
                                                   std::lock_guard lock(mutex_);
                                                   heard_.push_back(std::move(p.bytes));
                                                   cv_.notify_all();
                                               });
        link_->start();
    }
    ~NodeRadio() { link_->stop(); }

    void send(std::vector<std::uint8_t> frame) { link_->send(std::move(frame)); }
    /// The next downlink heard, or an empty vector after `wait`.
    std::vector<std::uint8_t> next(std::chrono::milliseconds wait) {
        std::unique_lock lock(mutex_);
        if (!cv_.wait_for(lock, wait, [&] { return !heard_.empty(); })) return {};
        auto f = std::move(heard_.front());
        heard_.erase(heard_.begin());
        return f;
    }

private:
    std::unique_ptr<hw::LoraRadio> radio_;
    std::unique_ptr<hw::LoraLink> link_;
    std::mutex mutex_;
    std::condition_variable cv_;
    std::vector<std::vector<std::uint8_t>> heard_;
};

std::vector<std::uint8_t> status_frame(std::uint32_t counter) {
    v1::StatusReport s;
    s.sample_rate_hz = 100;
    s.fix_interval_10ms = 100;
    return v1::seal_frame(v1::FrameType::status, kNode, counter, v1::encode_status(s), kKey);
}

TEST(GatewayApp, AnswersAStatusWithAReceiptAndStoresWhatItAccepted) {
    testing::TempDir dir;
    GatewayConfig c;
    c.db = dir.path() / "gw.db";
    c.web = RECKON_SOURCE_DIR "/web";
    c.http = {"127.0.0.1", 0};
    c.air = {"127.0.0.1", 0};
    v1::KeyTable keys;
    keys[kNode].key = kKey;
    boost::asio::io_context net;
    {
        GatewayApp app(net, c, keys);
        app.start();
        const std::string air = app.air_description();
        const auto port = static_cast<std::uint16_t>(std::stoi(air.substr(air.rfind(':') + 1)));
        NodeRadio node(port);
        v1::KeyTable node_keys = keys;

        v1::PositionBatch b;
        b.track_id = 2;
        b.fixes.push_back({100, 10, 20, 0, 0, false});
        b.fixes.push_back({200, 150, 20, 0, 0, false});
        // One after the other, each followed by the node's receive window: a batch (not
        // answered), a forgery (not answered) and a status (answered with a receipt).
        node.send(v1::seal_frame(v1::FrameType::position_batch, kNode, 1, v1::encode_position_batch(b), kKey));
        auto forged = status_frame(2);
        forged.back() ^= 1;
        node.send(forged);
        node.send(status_frame(3));
        const auto answer = node.next(2000ms);
        ASSERT_FALSE(answer.empty()) << "no receipt within 2 s";
        const v1::Verdict v = v1::verify_frame(answer, v1::Direction::downlink, node_keys);
        ASSERT_TRUE(v.accepted) << v1::reason_name(v.reason);
        EXPECT_EQ(v.type, v1::FrameType::receipt);
        EXPECT_EQ(std::get<v1::Receipt>(v.payload), (v1::Receipt{3, 0b10}));  // 1 accepted, 2 not
        EXPECT_TRUE(node.next(350ms).empty());  // and that was the only answer
        app.stop();
    }
    Store store(c.db);
    EXPECT_EQ(store.fix_count(), 2);
    EXPECT_EQ(store.last_uplink_counter(kNode), 3u);
    EXPECT_EQ(store.take_downlink_counter(kNode), 1u);  // counter 0 went out with the receipt
}

}  // namespace gateway_app_test
}  // namespace reckon::gateway
