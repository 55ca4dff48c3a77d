// The WebSocket feed's bounds, against a real GatewayApp on loopback: real Beast clients, fixes
// that arrive as sealed frames on the virtual air, and /api/stats read over HTTP.
#include "gateway/gateway_app.hpp"

#include "common/hw/sx127x/virtual_air.hpp"
#include "common/wire/v1_frame.hpp"
#include "common/wire/v1_position.hpp"
#include "test_db.hpp"
#include "tests/support/polling.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/http/write.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace reckon::gateway {
namespace websocket_session_test {  // not anonymous: a unity build merges its binary's anonymous namespaces

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace v1 = wire::v1;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr std::uint16_t kNode = 5;
const wire::AesKey kKey = {9, 8, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2, 3, 4, 5, 6};

// Drives `io` until `done` or `deadline`; async operations so that every step is bounded in time.
bool run_until(asio::io_context& io, const bool& done, Clock::time_point deadline) {
    io.restart();
    while (!done) {
        if (io.run_one_until(deadline) == 0) break;
    }
    return done;
}

bool eventually(const std::function<bool()>& probe, std::chrono::milliseconds timeout) {
    return reckon::testing::eventually(probe, timeout, 20ms);
}

/// One request on a fresh connection, answered within 5 s or throws.
http::response<http::string_body> http_exchange(std::uint16_t port, http::request<http::string_body> req) {
    asio::io_context io;
    beast::tcp_stream stream(io);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    beast::error_code result;
    bool done = false;
    req.set(http::field::host, "127.0.0.1");
    req.prepare_payload();
    stream.expires_after(5s);
    stream.async_connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port), [&](beast::error_code ec) {
        if (ec) {
            result = ec;
            done = true;
            return;
        }
        http::async_write(stream, req, [&](beast::error_code wec, std::size_t) {
            if (wec) {
                result = wec;
                done = true;
                return;
            }
            http::async_read(stream, buffer, res, [&](beast::error_code rec, std::size_t) {
                result = rec;
                done = true;
            });
        });
    });
    if (!run_until(io, done, Clock::now() + 6s) || result) {
        throw std::runtime_error("GET " + std::string(req.target()) + ": " + (done ? result.message() : "timed out"));
    }
    return res;
}

/// A feed client. `receive_buffer_bytes` > 0 shrinks its socket's receive buffer (a client that
/// does not read then stalls the gateway's writes sooner).
class FeedClient {
public:
    explicit FeedClient(std::uint16_t port, int receive_buffer_bytes = 0) : ws_(io_) {
        auto& socket = beast::get_lowest_layer(ws_).socket();
        if (receive_buffer_bytes > 0) {
            socket.open(tcp::v4());
            socket.set_option(asio::socket_base::receive_buffer_size(receive_buffer_bytes));
        }
        beast::error_code result;
        bool done = false;
        beast::get_lowest_layer(ws_).expires_after(5s);
        beast::get_lowest_layer(ws_).async_connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port),
                                                   [&](beast::error_code ec) {
                                                       if (ec) {
                                                           result = ec;
                                                           done = true;
                                                           return;
                                                       }
                                                       ws_.async_handshake("127.0.0.1", "/ws", [&](beast::error_code hec) {
                                                           result = hec;
                                                           done = true;
                                                       });
                                                   });
        if (!run_until(io_, done, Clock::now() + 6s) || result) {
            throw std::runtime_error("websocket handshake: " + (done ? result.message() : std::string("timed out")));
        }
        beast::get_lowest_layer(ws_).expires_never();
    }

    /// Sends one text message; the error (none, or how the gateway cut the connection).
    beast::error_code send(const std::string& text) {
        beast::error_code result;
        bool done = false;
        ws_.async_write(asio::buffer(text), [&](beast::error_code ec, std::size_t) {
            result = ec;
            done = true;
        });
        if (!run_until(io_, done, Clock::now() + 10s)) return beast::error::timeout;
        return result;
    }

    /// The next message, or the error that ended the connection; std::nullopt error and no text
    /// when nothing came within `timeout` (the read stays pending for the next call).
    struct Read {
        std::optional<std::string> text;
        beast::error_code ec;
    };
    Read read(std::chrono::milliseconds timeout) {
        if (!pending_) {
            pending_ = true;
            done_ = false;
            ws_.async_read(buffer_, [this](beast::error_code ec, std::size_t) {
                ec_ = ec;
                done_ = true;
            });
        }
        if (!run_until(io_, done_, Clock::now() + timeout)) return {};
        pending_ = false;
        if (ec_) return {std::nullopt, ec_};
        std::string text = beast::buffers_to_string(buffer_.data());
        buffer_.consume(buffer_.size());
        return {std::move(text), {}};
    }

    websocket::close_reason reason() const { return ws_.reason(); }

private:
    asio::io_context io_;
    websocket::stream<beast::tcp_stream> ws_;
    beast::flat_buffer buffer_;
    bool pending_ = false;
    bool done_ = false;
    beast::error_code ec_;
};

/// Reads on its own thread until stopped, as a browser does (and so answers the gateway's pings).
class ReadingClient {
public:
    explicit ReadingClient(std::uint16_t port) : client_(port), thread_([this] { loop(); }) {}
    ~ReadingClient() {
        stop_ = true;
        thread_.join();
    }
    std::size_t received() const { return received_; }
    bool failed() const { return failed_; }

private:
    void loop() {
        while (!stop_) {
            const auto r = client_.read(100ms);
            if (r.ec) {
                failed_ = true;
                return;
            }
            if (r.text) ++received_;
        }
    }
    FeedClient client_;
    std::atomic<bool> stop_{false};
    std::atomic<bool> failed_{false};
    std::atomic<std::size_t> received_{0};
    std::thread thread_;
};

class WebSocketBounds : public ::testing::Test {
protected:
    void start(GatewayConfig c) {
        c.db = dir_.path() / "gw.db";
        c.web = RECKON_SOURCE_DIR "/web";
        c.http = {"127.0.0.1", 0};
        c.air = {"127.0.0.1", 0};
        v1::KeyTable keys;
        keys[kNode].key = kKey;
        app_ = std::make_unique<GatewayApp>(net_, c, keys);
        app_->start();
        http_port_ = app_->http_endpoint().port();
        const std::string air = app_->air_description();
        air_.add_peer(static_cast<std::uint16_t>(std::stoi(air.substr(air.rfind(':') + 1))));
        net_thread_ = std::thread([this] { net_.run(); });
    }

    void TearDown() override {
        if (app_) app_->stop();
        work_.reset();
        net_.stop();
        if (net_thread_.joinable()) net_thread_.join();
        app_.reset();
    }

    /// `frames` position batches of `per_frame` fixes each, on the virtual air as the node's
    /// emulated radio puts them there; `gap` between frames.
    void send_fixes(int frames, int per_frame, std::chrono::milliseconds gap = 0ms) {
        for (int f = 0; f < frames; ++f) {
            v1::PositionBatch b;
            b.track_id = 1;
            for (int i = 0; i < per_frame; ++i) {
                ++fixes_sent_;
                b.fixes.push_back({fixes_sent_, static_cast<std::int32_t>(fixes_sent_), 0, 0, 0, false});
            }
            hw::AirFrame a;
            a.frequency_hz = 868100000;
            a.airtime_ns = 40'000'000;
            a.payload = v1::seal_frame(v1::FrameType::position_batch, kNode, ++counter_, v1::encode_position_batch(b), kKey);
            air_.send(a);
            if (gap > 0ms) std::this_thread::sleep_for(gap);
        }
    }

    nlohmann::json stats() {
        http::request<http::string_body> req{http::verb::get, "/api/stats", 11};
        return nlohmann::json::parse(http_exchange(http_port_, std::move(req)).body());
    }
    std::uint64_t stat(const char* key) { return stats().at(key).get<std::uint64_t>(); }

    testing::TempDir dir_;
    asio::io_context net_;
    asio::executor_work_guard<asio::io_context::executor_type> work_ = asio::make_work_guard(net_);
    std::thread net_thread_;
    std::unique_ptr<GatewayApp> app_;
    hw::VirtualAir air_;
    std::uint16_t http_port_ = 0;
    std::uint32_t fixes_sent_ = 0;
    std::uint32_t counter_ = 0;
};

TEST_F(WebSocketBounds, AClientSendingAMessageOverTheCapIsClosedAndCountedWhileOthersAreServed) {
    start({});
    FeedClient big(http_port_);
    FeedClient other(http_port_);
    ASSERT_TRUE(eventually([&] { return stat("ws_clients") == 2; }, 5s));

    // The attack of issue 12: one 15 MB message (20 of them took the gateway to 325 MB).
    big.send(std::string(15 * 1024 * 1024, 'x'));  // cut short or not, the gateway must refuse it
    const auto r = big.read(5s);
    ASSERT_TRUE(r.ec) << "the gateway kept a client that sent 15 MB";
    if (r.ec == websocket::error::closed) {
        EXPECT_EQ(big.reason().code, websocket::close_code::too_big);
    }
    EXPECT_TRUE(eventually([&] { return stat("ws_oversize_closed") == 1; }, 5s)) << stats().dump();

    // The others still get the feed, and a message under the cap is no reason to close.
    EXPECT_FALSE(other.send(std::string(1000, 'y')));
    send_fixes(1, 1);
    const auto fix = other.read(5s);
    ASSERT_TRUE(fix.text) << fix.ec.message();
    EXPECT_EQ(nlohmann::json::parse(*fix.text).at("type"), "fix");
    const auto s = stats();
    EXPECT_EQ(s.at("ws_clients"), 1) << s.dump();
    EXPECT_EQ(s.at("ws_oversize_closed"), 1) << s.dump();
}

TEST_F(WebSocketBounds, UpgradesPastMaxClientsAreRefusedWith503AndCounted) {
    GatewayConfig c;
    c.max_ws_clients = 2;
    start(c);
    auto first = std::make_unique<FeedClient>(http_port_);
    FeedClient second(http_port_);

    http::request<http::string_body> req{http::verb::get, "/ws", 11};
    req.set(http::field::connection, "Upgrade");
    req.set(http::field::upgrade, "websocket");
    req.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
    req.set(http::field::sec_websocket_version, "13");
    const auto res = http_exchange(http_port_, req);
    EXPECT_EQ(res.result(), http::status::service_unavailable);
    EXPECT_EQ(res[http::field::content_type], "application/json");
    const auto body = nlohmann::json::parse(res.body());
    ASSERT_TRUE(body.contains("error")) << res.body();
    EXPECT_NE(body["error"].get<std::string>().find("at most 2"), std::string::npos) << res.body();
    EXPECT_THROW(FeedClient{http_port_}, std::runtime_error);

    auto s = stats();
    EXPECT_EQ(s.at("ws_refused"), 2) << s.dump();
    EXPECT_EQ(s.at("ws_clients"), 2) << s.dump();
    // REST is not a WebSocket client: it still answers (it just did), and a place that is given
    // back is taken again.
    first.reset();
    EXPECT_TRUE(eventually([&] { return stat("ws_clients") == 1; }, 5s));
    EXPECT_NO_THROW(FeedClient{http_port_});
}

TEST_F(WebSocketBounds, ASlowClientDropsItsOwnOldestMessagesCountedPerClient) {
    // The reader must keep up, or it drops too: it may fall behind by a whole queue, 256 messages,
    // 16 frames of 10 ms or 160 ms of being descheduled (a loaded CI machine, the sanitizers). At
    // 64 messages and 2 ms the reader lost 2 of 1600 once beside the fuzz targets.
    GatewayConfig c;
    c.ws_queue_limit = 256;
    start(c);
    FeedClient stalled(http_port_, 4096);  // never reads
    ReadingClient reader(http_port_);
    ASSERT_TRUE(eventually([&] { return stat("ws_clients") == 2; }, 5s));

    constexpr int kFrames = 100;
    constexpr int kPerFrame = 16;  // 1600 messages: the stalled client's queue overflows many times
    send_fixes(kFrames, kPerFrame, 10ms);
    ASSERT_TRUE(eventually([&] { return reader.received() == kFrames * kPerFrame; }, 10s))
        << "the reading client got " << reader.received() << " of " << kFrames * kPerFrame;

    const auto s = stats();
    ASSERT_TRUE(s.at("ws_client_queues").is_array()) << s.dump();
    ASSERT_EQ(s["ws_client_queues"].size(), 2u) << s.dump();
    const auto& slow = s["ws_client_queues"][0];  // admitted first
    const auto& fast = s["ws_client_queues"][1];
    EXPECT_LT(slow.at("id").get<std::uint64_t>(), fast.at("id").get<std::uint64_t>());
    EXPECT_GT(slow.at("dropped").get<std::uint64_t>(), 0u) << s.dump();
    EXPECT_EQ(slow.at("queued"), c.ws_queue_limit) << s.dump();  // full, and no more than its limit
    EXPECT_EQ(fast.at("dropped"), 0) << s.dump();
    EXPECT_EQ(fast.at("queued"), 0) << s.dump();
    EXPECT_EQ(s.at("ws_dropped"), slow.at("dropped")) << s.dump();
    EXPECT_FALSE(reader.failed());
}

TEST_F(WebSocketBounds, AClientThatNeverReadsIsClosedAfterTheIdleTimeoutAndCounted) {
    GatewayConfig c;
    c.ws_idle_timeout_s = 2;
    start(c);
    FeedClient stalled(http_port_);  // never reads, so never answers a ping
    ReadingClient reader(http_port_);
    ASSERT_TRUE(eventually([&] { return stat("ws_clients") == 2; }, 5s));
    send_fixes(5, 1);

    EXPECT_TRUE(eventually([&] { return stat("ws_unresponsive_closed") == 1; }, 8s)) << stats().dump();
    // The reader answered its pings and stays, idle or not.
    std::this_thread::sleep_for(2500ms);
    const auto s = stats();
    EXPECT_EQ(s.at("ws_clients"), 1) << s.dump();
    EXPECT_EQ(s.at("ws_unresponsive_closed"), 1) << s.dump();
    EXPECT_EQ(reader.received(), 5u);
    EXPECT_FALSE(reader.failed());
}

}  // namespace websocket_session_test
}  // namespace reckon::gateway
