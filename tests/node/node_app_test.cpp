// The node speaking wire v1 on the virtual air to a small gateway in the test: frames are
// authenticated with the node key, receipts confirm fixes, commands are carried out once and
// acked (refused when impossible, re-acked when repeated), and after a restart the node counts on
// from its persisted counter, opens a new track and delivers the fixes it had not got confirmed.
#include "node/node_app.hpp"

#include "common/hw/lora_link.hpp"
#include "common/hw/lora_radio.hpp"
#include "common/wire/v1_frame.hpp"
#include "common/wire/v1_verifier.hpp"
#include "node/mpu9250_source.hpp"
#include "tests/node/node_test_util.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <mutex>
#include <set>

namespace reckon::node {
namespace {

using namespace std::chrono_literals;
namespace v1 = wire::v1;

/// The gateway's part of the contract, on its own radio: verify uplinks, keep fixes by (track,
/// time), answer an uplink with the pending command, else a status or ack with a receipt.
class TestGateway {
public:
    TestGateway(const wire::AesKey& key, std::uint16_t node_id) : node_id_(node_id) {
        hw::LoraRadioSetup setup;
        radio_ = std::make_unique<hw::LoraRadio>(setup);
        keys_[node_id] = {key, std::nullopt};
        key_ = key;
        link_ = std::make_unique<hw::LoraLink>(radio_->transceiver(), hw::LoraLink::Mode::always_listening, 0ms, 64,
                                               [this](hw::LoraPacket p) { on_packet(p); });
        link_->start();
    }
    ~TestGateway() { link_->stop(); }

    std::uint16_t port() { return radio_->air()->port(); }
    void set_deaf(bool deaf) {
        std::lock_guard lock(mutex_);
        deaf_ = deaf;
    }
    void command(const v1::NodeCommand& c) {
        std::lock_guard lock(mutex_);
        pending_ = c;
    }
    template <class F>
    auto with(F f) {
        std::lock_guard lock(mutex_);
        return f(*this);
    }

    std::map<std::pair<std::uint16_t, std::uint32_t>, int> stored;  // (track, t_10ms) -> times heard
    std::set<std::uint32_t> counters;
    std::vector<v1::CommandAck> acks;
    std::map<std::string, int> rejected;
    std::uint32_t statuses = 0;
    std::optional<v1::StatusReport> last_status;

private:
    void on_packet(const hw::LoraPacket& p) {
        if (p.crc_error) return;
        std::lock_guard lock(mutex_);
        if (deaf_) return;
        const v1::Verdict v = v1::verify_frame(p.bytes, v1::Direction::uplink, keys_);
        if (!v.accepted) {
            ++rejected[std::string(v1::reason_name(v.reason))];
            return;
        }
        counters.insert(v.counter);
        if (const auto* b = std::get_if<v1::PositionBatch>(&v.payload)) {
            for (const auto& f : b->fixes) ++stored[{b->track_id, f.t_10ms}];
        } else if (const auto* s = std::get_if<v1::StatusReport>(&v.payload)) {
            ++statuses;
            last_status = *s;
        } else if (const auto* a = std::get_if<v1::CommandAck>(&v.payload)) {
            acks.push_back(*a);
            if (pending_ && pending_->seq == a->seq) pending_.reset();
        }
        if (pending_) {
            send(v1::FrameType::command, v1::encode_command(*pending_));
        } else if (v.type == v1::FrameType::status || v.type == v1::FrameType::command_ack) {
            const std::uint32_t newest = *counters.rbegin();
            v1::Receipt r;
            r.newest_counter_low = static_cast<std::uint16_t>(newest);
            for (std::uint32_t i = 0; i < 32 && i < newest; ++i) {
                if (counters.count(newest - 1 - i)) r.earlier |= 1u << i;
            }
            send(v1::FrameType::receipt, v1::encode_receipt(r));
        }
    }
    void send(v1::FrameType t, const std::vector<std::uint8_t>& payload) {
        link_->send(v1::seal_frame(t, node_id_, downlink_counter_++, payload, key_));
    }

    std::uint16_t node_id_;
    wire::AesKey key_{};
    std::unique_ptr<hw::LoraRadio> radio_;
    std::unique_ptr<hw::LoraLink> link_;
    v1::KeyTable keys_;
    std::mutex mutex_;
    bool deaf_ = false;
    std::optional<v1::NodeCommand> pending_;
    std::uint32_t downlink_counter_ = 1;
};

std::unique_ptr<ImuSource> sim_imu(const NodeConfig& c) {
    ImuSetup s;
    s.imu = c.imu;
    s.rate_hz = c.rate_hz;
    s.seed = c.seed;
    return std::make_unique<Mpu9250Source>(s);
}

/// A node of id 6 in `dir` that talks v1 to a TestGateway on `gateway_port` over loopback, sampling
/// the emulated IMU at 50 Hz, with a status every second and no duty-cycle limit.
NodeConfig v1_node_config(const std::filesystem::path& dir, std::uint16_t gateway_port) {
    NodeConfig c;
    c.key = testing::write_key_file(dir / "node-6.json", 6);
    c.log_dir = dir / "logs";
    c.http = {"127.0.0.1", 0};
    c.air = {"127.0.0.1", gateway_port};
    c.region = "none";
    c.status_interval_s = 1.0;
    c.rate_hz = 50.0;
    return c;
}

/// Runs the node's io_context until `done` holds (checked every 20 ms) or `timeout`.
bool run_until(boost::asio::io_context& io, const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    bool met = false;
    boost::asio::steady_timer timer(io);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::function<void()> check = [&] {
        if (done()) {
            met = true;
            io.stop();
            return;
        }
        if (std::chrono::steady_clock::now() >= deadline) {
            io.stop();
            return;
        }
        timer.expires_after(20ms);
        timer.async_wait([&](const boost::system::error_code& ec) {
            if (!ec) check();
        });
    };
    check();
    io.restart();
    io.run();
    return met;
}

TEST(NodeAppV1, SpeaksV1ExecutesCommandsOnceAndDeliversAcrossARestart) {
    const testing::TempDir dir("reckon-node-v1");
    TestGateway gw(testing::test_key(1), 6);
    NodeConfig c = v1_node_config(dir.path(), gw.port());
    c.fix_rate_hz = 10.0;

    std::uint32_t run1_highest = 0;
    std::uint64_t run1_fixes = 0;
    {
        boost::asio::io_context io;
        NodeApp app(io, c, sim_imu(c));
        EXPECT_EQ(app.node_id(), 6) << "the node id comes from the key file";
        app.start();
        ASSERT_TRUE(run_until(io, [&] { return gw.with([](TestGateway& g) { return g.stored.size() >= 3 && g.statuses >= 1; }); }, 3000ms));
        // Commands: a fix interval of 0.2 s, an estimator that does not exist, and the refused
        // one again (repeated by the gateway: acked again, not carried out again).
        gw.command({1, v1::CommandCode::set_fix_interval, 20});
        ASSERT_TRUE(run_until(io, [&] { return gw.with([](TestGateway& g) { return !g.acks.empty(); }); }, 2000ms));
        gw.command({2, v1::CommandCode::set_estimator, 999});
        ASSERT_TRUE(run_until(io, [&] { return gw.with([](TestGateway& g) { return g.acks.size() >= 2; }); }, 2000ms));
        gw.command({2, v1::CommandCode::set_estimator, 999});
        ASSERT_TRUE(run_until(io, [&] { return gw.with([](TestGateway& g) { return g.acks.size() >= 3; }); }, 2000ms));
        gw.with([](TestGateway& g) {
            EXPECT_EQ(g.acks[0], (v1::CommandAck{1, v1::AckResult::done}));
            EXPECT_EQ(g.acks[1], (v1::CommandAck{2, v1::AckResult::refused}));
            EXPECT_EQ(g.acks[2], (v1::CommandAck{2, v1::AckResult::refused})) << "re-acked as it was";
            EXPECT_TRUE(g.rejected.empty());
            return 0;
        });
        nlohmann::json st = app.status();
        EXPECT_NEAR(st.at("fix_interval_s").get<double>(), 0.2, 1e-9) << st.dump();
        EXPECT_EQ(st.at("acked_command_seq").get<int>(), 2);
        EXPECT_EQ(st.at("link").get<std::string>(), "up");
        EXPECT_GT(st.at("fixes_confirmed").get<int>(), 0) << st.dump();
        EXPECT_EQ(st.at("downlink_rejected").at("mic").get<int>(), 0);
        EXPECT_EQ(st.at("region").get<std::string>(), "none");
        EXPECT_EQ(st.at("track_id").get<int>(), 1);

        // The gateway stops hearing: what is sent now is not confirmed, and the node stops.
        gw.set_deaf(true);
        run_until(io, [] { return false; }, 300ms);
        st = app.status();
        EXPECT_GT(st.at("fixes_unconfirmed").get<int>() + st.at("fixes_pending").get<int>(), 0) << st.dump();
        run1_fixes = st.at("fixes_made").get<std::uint64_t>();
        run1_highest = st.at("uplink_counter").get<std::uint32_t>() - 1;
        app.stop();
    }
    const auto run1_counters = gw.with([](TestGateway& g) { return g.counters; });

    gw.set_deaf(false);
    boost::asio::io_context io;
    NodeApp app(io, c, sim_imu(c));
    app.start();
    const auto all_of_run1_stored = [&] {
        return gw.with([&](TestGateway& g) {
            std::size_t n = 0;
            for (const auto& [key, times] : g.stored) n += key.first == 1;
            return n == run1_fixes;
        });
    };
    EXPECT_TRUE(run_until(io, all_of_run1_stored, 3000ms)) << "every fix of the first run arrives after the restart";
    const nlohmann::json st = app.status();
    EXPECT_EQ(st.at("track_id").get<int>(), 2) << "a restarted node opens a new track";
    EXPECT_GT(st.at("uplink_counter").get<std::uint32_t>(), run1_highest + 1);
    EXPECT_EQ(st.at("acked_command_seq").get<int>(), 2) << "the executed seq survives the restart";
    gw.with([&](TestGateway& g) {
        EXPECT_TRUE(g.rejected.empty()) << "no replay, no MIC failure: " << g.rejected.size();
        for (std::uint32_t c2 : g.counters) {
            if (!run1_counters.count(c2)) {
                EXPECT_GT(c2, run1_highest) << "a counter of the first run used again";
            }
        }
        return 0;
    });
    app.stop();
}

// The status frame names the running estimator by its fixed wire id, and set-estimator obeys the
// same ids (common/fusion/estimator_wire_id.cpp: madgwick 8, tilt 15); an id without an estimator
// is refused and changes nothing.
TEST(NodeAppV1, EstimatorIdsOnTheWireAreTheFixedWireIds) {
    const testing::TempDir dir("reckon-node-v1");
    TestGateway gw(testing::test_key(1), 6);
    NodeConfig c;
    c.key = testing::write_key_file(dir / "node-6.json", 6);
    c.log_dir = dir / "logs";
    c.http = {"127.0.0.1", 0};
    c.air = {"127.0.0.1", gw.port()};
    c.region = "none";
    c.status_interval_s = 1.0;
    c.rate_hz = 50.0;
    c.fix_rate_hz = 10.0;
    c.algorithm = "madgwick";
    boost::asio::io_context io;
    NodeApp app(io, c, sim_imu(c));
    app.start();
    ASSERT_TRUE(run_until(io, [&] { return gw.with([](TestGateway& g) { return g.last_status.has_value(); }); }, 3000ms));
    EXPECT_EQ(gw.with([](TestGateway& g) { return g.last_status->estimator_id; }), 8u);

    gw.command({1, v1::CommandCode::set_estimator, 15});
    ASSERT_TRUE(run_until(io, [&] { return gw.with([](TestGateway& g) { return !g.acks.empty(); }); }, 2000ms));
    gw.with([](TestGateway& g) {
        g.last_status.reset();
        return 0;
    });
    ASSERT_TRUE(run_until(io, [&] { return gw.with([](TestGateway& g) { return g.last_status.has_value(); }); }, 3000ms));
    EXPECT_EQ(gw.with([](TestGateway& g) { return g.acks[0]; }), (v1::CommandAck{1, v1::AckResult::done}));
    EXPECT_EQ(gw.with([](TestGateway& g) { return g.last_status->estimator_id; }), 15u);
    EXPECT_EQ(app.status().at("estimator").get<std::string>(), "tilt");

    gw.command({2, v1::CommandCode::set_estimator, 16});  // one past the table: no estimator
    ASSERT_TRUE(run_until(io, [&] { return gw.with([](TestGateway& g) { return g.acks.size() >= 2; }); }, 2000ms));
    gw.with([](TestGateway& g) {
        g.last_status.reset();
        return 0;
    });
    ASSERT_TRUE(run_until(io, [&] { return gw.with([](TestGateway& g) { return g.last_status.has_value(); }); }, 3000ms));
    EXPECT_EQ(gw.with([](TestGateway& g) { return g.acks[1]; }), (v1::CommandAck{2, v1::AckResult::refused}));
    EXPECT_EQ(gw.with([](TestGateway& g) { return g.last_status->estimator_id; }), 15u);
    EXPECT_EQ(app.status().at("estimator").get<std::string>(), "tilt");
    app.stop();
}

TEST(NodeAppV1, RefusesToStartWithoutAUsableKey) {
    const testing::TempDir dir("reckon-node-v1");
    boost::asio::io_context io;
    NodeConfig c;
    c.log_dir = dir.path();
    c.http = {"127.0.0.1", 0};
    EXPECT_THROW(NodeApp(io, c, sim_imu(c)), ConfigError);
    c.key = testing::write_key_file(dir / "k.json", 6);
    c.node_id = 7;
    c.node_id_given = true;
    try {
        NodeApp app(io, c, sim_imu(c));
        FAIL() << "node id 7 with node 6's key";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("--node-id 7"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "reckon-node-7.state")) << "nothing written before the key is good";
}

// Issue 15: the node's magnetometer verdicts reach its /api/status and its status frames. A
// magnet beside the emulated sensor from 3 s to 5 s (after the strapdown gate has learnt the
// field at the starting rest): a status says disturbed while it lasts, and the count grows; a
// node without the magnetometer sends the original status layout (no block).
TEST(NodeAppV1, StatusCarriesTheMagnetometerVerdictsAndNoBlockWithoutTheMagnetometer) {
    for (const bool use_mag : {true, false}) {
        const testing::TempDir dir(use_mag ? "reckon-node-mag" : "reckon-node-nomag");
        TestGateway gw(testing::test_key(1), 6);
        NodeConfig c = v1_node_config(dir.path(), gw.port());
        c.use_mag = use_mag;
        ImuSetup setup;
        setup.imu = c.imu;
        setup.rate_hz = c.rate_hz;
        setup.mag_disturbance = SimMagDisturbance{3.0, 5.0, 100.0};
        boost::asio::io_context io;
        NodeApp app(io, c, std::make_unique<Mpu9250Source>(setup));
        app.start();
        if (!use_mag) {
            ASSERT_TRUE(run_until(io, [&] { return gw.with([](TestGateway& g) { return g.statuses >= 2; }); }, 4000ms));
            gw.with([](TestGateway& g) {
                EXPECT_FALSE(g.last_status->mag.has_value()) << "a node without the magnetometer sends no block";
                return 0;
            });
            EXPECT_FALSE(app.status().at("mag_used").get<bool>());
            EXPECT_EQ(app.status().at("mag_rejected_samples").get<int>(), 0);
            app.stop();
            continue;
        }
        bool seen_disturbed = false;
        ASSERT_TRUE(run_until(io, [&] {
            return gw.with([&](TestGateway& g) {
                if (g.last_status && g.last_status->mag && g.last_status->mag->disturbed) seen_disturbed = true;
                return seen_disturbed;
            });
        }, 6000ms)) << app.status().dump();
        const nlohmann::json during = app.status();
        EXPECT_TRUE(during.at("mag_used").get<bool>());
        EXPECT_GT(during.at("mag_rejected_samples").get<int>(), 0) << during.dump();
        EXPECT_GT(during.at("mag_judged_samples").get<int>(), during.at("mag_rejected_samples").get<int>()) << during.dump();
        // After the window: a status with the field trusted again, the count kept.
        ASSERT_TRUE(run_until(io, [&] {
            return gw.with([&](TestGateway& g) { return g.last_status && g.last_status->mag && !g.last_status->mag->disturbed; });
        }, 5000ms)) << app.status().dump();
        gw.with([](TestGateway& g) {
            EXPECT_GT(g.last_status->mag->rejected_samples, 0u);
            return 0;
        });
        EXPECT_FALSE(app.status().at("mag_disturbed").get<bool>());
        app.stop();
    }
}

}  // namespace
}  // namespace reckon::node
