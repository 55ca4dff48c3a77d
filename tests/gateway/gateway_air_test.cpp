// The running gateway against a hostile air: each bound of the receive path bites and is
// counted in /api/stats (read over HTTP from the gateway's own server), and the genuine node's
// frames still get through.
#include "gateway/gateway_app.hpp"
#include "gateway/receive_queue.hpp"

#include "common/hw/lora_radio.hpp"
#include "common/hw/sx127x/virtual_air.hpp"
#include "common/wire/v1_verifier.hpp"
#include "test_db.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace reckon::gateway {
namespace gateway_air_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

namespace v1 = wire::v1;
namespace http = boost::beast::http;
using namespace std::chrono_literals;

constexpr std::uint16_t kNode = 7;
const wire::AesKey kKey = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};

std::vector<std::uint8_t> status_frame(std::uint32_t counter) {
    v1::StatusReport s;
    s.sample_rate_hz = 100;
    s.fix_interval_10ms = 100;
    return v1::seal_frame(v1::FrameType::status, kNode, counter, v1::encode_status(s), kKey);
}

std::vector<std::uint8_t> batch_frame(std::uint32_t counter) {
    v1::PositionBatch b;
    b.track_id = 1;
    b.fixes.push_back({100 * counter, static_cast<std::int32_t>(10 * counter), 20, 0, 0, false});
    return v1::seal_frame(v1::FrameType::position_batch, kNode, counter, v1::encode_position_batch(b), kKey);
}

/// A frame on the gateway's channel (the default LoRa settings), as an emulated radio sends it.
hw::AirFrame on_channel(std::vector<std::uint8_t> payload) {
    const hw::LoraConfig c = hw::lora_config_from(LoraSettings{});
    hw::AirFrame f;
    f.frequency_hz = c.frequency_hz;
    f.spreading_factor = static_cast<std::uint8_t>(c.spreading_factor);
    f.bandwidth_hz = c.bandwidth_hz;
    f.coding_rate_denominator = static_cast<std::uint8_t>(c.coding_rate_denominator);
    f.sync_word = c.sync_word;
    f.airtime_ns = 40'000'000;
    f.payload = std::move(payload);
    return f;
}

/// A gateway on loopback with its network thread running, so that /api/stats answers.
class RunningGateway {
public:
    RunningGateway(const std::filesystem::path& dir, AirLimits limits) {
        config.db = dir / "gw.db";
        config.web = RECKON_SOURCE_DIR "/web";
        config.http = {"127.0.0.1", 0};
        config.air = {"127.0.0.1", 0};
        v1::KeyTable keys;
        keys[kNode].key = kKey;
        app = std::make_unique<GatewayApp>(net, config, keys, limits);
        app->start();
        const std::string air = app->air_description();
        air_port = static_cast<std::uint16_t>(std::stoi(air.substr(air.rfind(':') + 1)));
        net_thread = std::thread([this] { net.run(); });
        // The radio's thread puts the chip into receive just after start(); what is on the air
        // before that is not heard, as on a real radio.
        std::this_thread::sleep_for(300ms);
    }
    ~RunningGateway() { stop(); }
    void stop() {
        if (!app) return;
        app->stop();
        work.reset();
        net.stop();
        if (net_thread.joinable()) net_thread.join();
        app.reset();
    }

    nlohmann::json stats() {
        namespace asio = boost::asio;
        asio::io_context io;
        asio::ip::tcp::socket s(io);
        s.connect(app->http_endpoint());
        http::request<http::empty_body> req{http::verb::get, "/api/stats", 11};
        req.set(http::field::host, "127.0.0.1");
        http::write(s, req);
        boost::beast::flat_buffer buf;
        http::response<http::string_body> res;
        http::read(s, buf, res);
        return nlohmann::json::parse(res.body());
    }
    /// Polls /api/stats until `key` reaches `value` (5 s at most); the last stats either way.
    nlohmann::json stats_when(const char* key, std::uint64_t value) {
        nlohmann::json j;
        for (int i = 0; i < 250; ++i) {
            j = stats();
            if (j.contains(key) && j.at(key).get<std::uint64_t>() >= value) return j;
            std::this_thread::sleep_for(20ms);
        }
        return j;
    }

    GatewayConfig config;
    boost::asio::io_context net;
    boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work = boost::asio::make_work_guard(net);
    std::unique_ptr<GatewayApp> app;
    std::uint16_t air_port = 0;
    std::thread net_thread;
};

void send_junk(std::uint16_t port, const std::string& junk) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    ASSERT_GE(fd, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::sendto(fd, junk.data(), junk.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(junk.size()));
    ::close(fd);
}

TEST(ReceiveQueue, DropsTheOldestWhenFullAndAsksForOneDrainAtATime) {
    ReceiveQueue q(3);
    EXPECT_TRUE(q.push({{1}, {}}));   // idle: the caller posts a drain
    EXPECT_FALSE(q.push({{2}, {}}));  // a drain is under way
    EXPECT_FALSE(q.push({{3}, {}}));
    EXPECT_FALSE(q.push({{4}, {}}));
    EXPECT_FALSE(q.push({{5}, {}}));
    EXPECT_EQ(q.dropped(), 2u);
    EXPECT_EQ(q.size(), 3u);
    for (std::uint8_t want : {3, 4, 5}) {
        auto item = q.pop();
        ASSERT_TRUE(item);
        EXPECT_EQ(item->frame, std::vector<std::uint8_t>{want});
    }
    EXPECT_FALSE(q.pop());            // empty: idle again
    EXPECT_TRUE(q.push({{6}, {}}));   // so the next frame posts a new drain
}

TEST(GatewayAir, NonFramesPeersAndThrottledFirstContactsAreCountedAndTheRealNodeGetsIn) {
    testing::TempDir dir;
    AirLimits limits;
    limits.peers = {3, 60s};
    limits.first_contact = {0, 1};  // one search, never refilled: every later forgery is throttled
    RunningGateway gw(dir.path(), limits);

    for (int i = 0; i < 5; ++i) send_junk(gw.air_port, "not a LoRa frame " + std::to_string(i));
    // Six forged first frames of the keyed node, each from a sender of its own.
    std::vector<std::unique_ptr<hw::VirtualAir>> spoofers;
    for (std::uint32_t i = 0; i < 6; ++i) {
        auto forged = status_frame(70000 + i);
        forged.back() ^= 0x01;
        spoofers.push_back(std::make_unique<hw::VirtualAir>());
        spoofers.back()->add_peer(gw.air_port);
        spoofers.back()->send(on_channel(forged));
    }
    // The real node's first frame: in the counter's first round, verified at once.
    hw::VirtualAir node;
    node.add_peer(gw.air_port);
    node.send(on_channel(status_frame(1)));

    const nlohmann::json st = gw.stats_when("frames_received", 7);
    EXPECT_EQ(st.at("frames_received"), 7) << st.dump();
    EXPECT_EQ(st.at("air_non_frame_datagrams"), 5) << st.dump();
    EXPECT_EQ(st.at("air_peers"), 3) << st.dump();
    EXPECT_EQ(st.at("air_peers_evicted"), 4) << st.dump();  // 7 senders, 3 kept
    EXPECT_EQ(st.at("first_contact_throttled"), 5) << st.dump();
    EXPECT_EQ(st.at("rejected_by_reason").at("mic"), 6) << st.dump();
    EXPECT_EQ(st.at("frames_rejected"), 6) << st.dump();
    EXPECT_EQ(st.at("crc_errors"), 0) << st.dump();
    EXPECT_EQ(st.at("rx_queue_dropped"), 0) << st.dump();
    // The receipt for the real node's status went to it (it is among the most recently heard).
    std::optional<hw::AirFrame> answer;
    do answer = node.receive(2s);  // the carrier comes first, then the frame
    while (answer && answer->kind != hw::AirFrame::Kind::frame);
    ASSERT_TRUE(answer);
    v1::KeyTable node_side;
    node_side[kNode].key = kKey;
    const v1::Verdict v = v1::verify_frame(answer->payload, v1::Direction::downlink, node_side);
    ASSERT_TRUE(v.accepted) << v1::reason_name(v.reason);
    EXPECT_EQ(v.type, v1::FrameType::receipt);
    gw.stop();
    EXPECT_EQ(Store(dir.path() / "gw.db").last_uplink_counter(kNode), 1u);
}

TEST(GatewayAir, CrcErrorPacketsAreCountedAndNotIngested) {
    testing::TempDir dir;
    AirLimits limits;
    limits.emulated_link.corruption_probability = 1.0;  // every packet heard with a flipped byte
    RunningGateway gw(dir.path(), limits);
    hw::VirtualAir node;
    node.add_peer(gw.air_port);
    for (std::uint32_t c = 1; c <= 3; ++c) node.send(on_channel(status_frame(c)));
    const nlohmann::json st = gw.stats_when("crc_errors", 3);
    EXPECT_EQ(st.at("crc_errors"), 3) << st.dump();
    EXPECT_EQ(st.at("frames_received"), 0) << st.dump();
}

TEST(GatewayAir, AFullReceiveQueueDropsTheOldestFramesAndCountsThem) {
    testing::TempDir dir;
    AirLimits limits;
    limits.rx_queue_limit = 4;
    RunningGateway gw(dir.path(), limits);
    // Another writer holds the database: the first frame's transaction waits (busy timeout 5 s)
    // and the database thread with it, while the radio keeps hearing.
    sqlite3* other = nullptr;
    ASSERT_EQ(sqlite3_open((dir.path() / "gw.db").c_str(), &other), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(other);
    hw::VirtualAir node;
    node.add_peer(gw.air_port);
    node.send(on_channel(batch_frame(1)));
    std::this_thread::sleep_for(500ms);  // ingest has taken frame 1 and waits for the database
    for (std::uint32_t c = 2; c <= 11; ++c) node.send(on_channel(batch_frame(c)));
    std::this_thread::sleep_for(1000ms);  // the radio hears them all; 4 fit
    ASSERT_EQ(sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(other);

    const nlohmann::json st = gw.stats_when("frames_received", 5);
    EXPECT_EQ(st.at("rx_queue_dropped"), 6) << st.dump();  // frames 2..7, the oldest waiting
    EXPECT_EQ(st.at("frames_received"), 5) << st.dump();
    EXPECT_EQ(st.at("frames_rejected"), 0) << st.dump();
    gw.stop();
    Store store(dir.path() / "gw.db");
    EXPECT_EQ(store.last_uplink_counter(kNode), 11u);
    EXPECT_EQ(store.fix_count(), 5);  // frames 1 and 8..11
}

}  // namespace gateway_air_test
}  // namespace reckon::gateway
