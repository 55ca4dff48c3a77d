// End-to-end tests: the real reckon-gateway and reckon-node binaries, started as child processes
// on loopback with ports chosen by the kernel, observed only from the outside (stdout, REST,
// WebSocket, the UDP "virtual air" and the SQLite file), the way an operator would see them.

#include "common/wire/key_file.hpp"
#include "common/wire/v1_frame.hpp"
#include "common/wire/v1_messages.hpp"
#include "common/wire/v1_position.hpp"
#include "common/wire/v1_verifier.hpp"
#include "tests/integration/air_relay.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/process.hpp"
#include "tests/support/polling.hpp"

#include "common/hw/lora_radio.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <regex>
#include <span>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace asio = boost::asio;
using json = nlohmann::json;
using namespace std::chrono_literals;
using reckon::testing::get_json;
using reckon::testing::http_get;
using reckon::testing::http_post;
using reckon::testing::HttpReply;
using reckon::testing::Process;
using reckon::testing::eventually;
using reckon::testing::read_file;
using reckon::testing::run_to_completion;
using reckon::testing::WebSocketClient;

const std::string kGatewayBin = RECKON_GATEWAY_BIN;
const std::string kNodeBin = RECKON_NODE_BIN;
const std::string kWebDir = RECKON_WEB_DIR;

// Generous enough for a loaded 2-core CI machine; the polls return as soon as the condition
// holds, so the usual run is far shorter.
constexpr auto kStartTimeout = 10s;
constexpr auto kSettleTimeout = 10s;

// A fresh directory under the system temp dir, removed with everything in it on destruction.
class TempDir {
public:
    TempDir() {
        std::string templ = (fs::temp_directory_path() / "reckon-it-XXXXXX").string();
        if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + templ);
        path_ = templ;
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

void write_file(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + p.string());
}

bool contains(const std::string& haystack, const std::string& needle) {
    return haystack.find(needle) != std::string::npos;
}

// The node with `id` in a GET /api/nodes answer, or null.
json find_node(const json& nodes, int id) {
    if (!nodes.is_array()) return nullptr;
    for (const auto& n : nodes) {
        if (n.value("id", 0) == id) return n;
    }
    return nullptr;
}

std::int64_t fix_count_of(const json& nodes, int id) {
    const json n = find_node(nodes, id);
    return n.is_object() ? n.value("fix_count", std::int64_t{0}) : 0;
}

// Ports printed on a readiness line "... http=HOST:PORT air=HOST:PORT".
struct Ports {
    std::uint16_t http = 0;
    std::uint16_t air = 0;
};

std::optional<Ports> parse_ports(const std::string& line) {
    static const std::regex re(R"(http=127\.0\.0\.1:(\d+) air=127\.0\.0\.1:(\d+))");
    std::smatch m;
    if (!std::regex_search(line, m, re)) return std::nullopt;
    return Ports{static_cast<std::uint16_t>(std::stoi(m[1])), static_cast<std::uint16_t>(std::stoi(m[2]))};
}

struct GatewayHandle {
    Process* process = nullptr;
    std::uint16_t http = 0;
    std::uint16_t air = 0;
};

struct NodeHandle {
    Process* process = nullptr;
    int id = 0;
    std::uint16_t http = 0;
    fs::path log_dir;
};

// A read-only connection of our own to the gateway's database, to check what REST says against
// what is really on disk. WAL lets it read while the gateway writes.
class Database {
public:
    explicit Database(const fs::path& file) {
        if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
            const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
            sqlite3_close(db_);
            throw std::runtime_error("cannot open " + file.string() + " read-only: " + msg);
        }
        sqlite3_busy_timeout(db_, 2000);
    }
    ~Database() { sqlite3_close(db_); }
    Database(const Database&) = delete;
    Database& operator=(const Database&) = delete;

    // Rows of a query, every column read as text (NULL as "NULL").
    std::vector<std::vector<std::string>> query(const std::string& sql) const {
        sqlite3_stmt* st = nullptr;
        if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
            throw std::runtime_error("prepare \"" + sql + "\": " + sqlite3_errmsg(db_));
        }
        std::vector<std::vector<std::string>> rows;
        int rc = 0;
        while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
            std::vector<std::string> row;
            for (int c = 0; c < sqlite3_column_count(st); ++c) {
                const auto* text = sqlite3_column_text(st, c);
                row.emplace_back(text ? reinterpret_cast<const char*>(text) : "NULL");
            }
            rows.push_back(std::move(row));
        }
        const std::string err = rc == SQLITE_DONE ? "" : sqlite3_errmsg(db_);
        sqlite3_finalize(st);
        if (!err.empty()) throw std::runtime_error("step \"" + sql + "\": " + err);
        return rows;
    }

private:
    sqlite3* db_ = nullptr;
};

// A hand-made batch as a node would send it; the values are exact at the wire's resolution.
reckon::wire::v1::PositionBatch make_batch(std::uint16_t track, std::uint32_t t_10ms, std::int32_t x_cm, std::int32_t y_cm) {
    reckon::wire::v1::PositionBatch b;
    b.track_id = track;
    b.fixes.push_back({t_10ms, x_cm, y_cm, 25, 0, false});
    return b;
}

std::vector<std::uint8_t> sealed_batch(std::uint16_t node, std::uint32_t counter, const reckon::wire::AesKey& key,
                                       const reckon::wire::v1::PositionBatch& b) {
    return reckon::wire::v1::seal_frame(reckon::wire::v1::FrameType::position_batch, node, counter,
                                        reckon::wire::v1::encode_position_batch(b), key);
}

// A radio of our own on the virtual air, with the gateway's in range: an emulated SX1276 run by
// the real driver, like a foreign node on our channel.
class AirSender {
public:
    explicit AirSender(std::uint16_t gateway_air_port) {
        reckon::hw::LoraRadioSetup setup;
        setup.air_peers.push_back({"127.0.0.1", gateway_air_port});
        radio_ = std::make_unique<reckon::hw::LoraRadio>(setup);
    }
    void send(std::span<const std::uint8_t> bytes) {
        const auto ec = radio_->transceiver().transmit(bytes);
        ASSERT_FALSE(ec) << radio_->driver().last_error();
    }

private:
    std::unique_ptr<reckon::hw::LoraRadio> radio_;
};

// Starts binaries for one test and stops all of them after it, whatever the outcome, checking
// that each one shut down cleanly on SIGTERM.
class SystemTest : public ::testing::Test {
protected:
    // Every test's gateway trusts the keys of nodes 1..4 (and 77, the hand-made frames' node),
    // provisioned as an operator would: with `reckon-gateway keygen`, one file per node.
    void SetUp() override {
        fs::create_directories(keys_dir());
        for (const int id : {1, 2, 3, 4, 77}) {
            const auto r = run_to_completion({kGatewayBin, "keygen", "--node-id", std::to_string(id), "--output",
                                              key_file(id).string()},
                                             tmp("keygen-" + std::to_string(id)));
            ASSERT_TRUE(r.status.exited && r.status.code == 0) << r.err;
        }
    }

    fs::path keys_dir() const { return tmp("keys"); }
    fs::path key_file(int id) const { return keys_dir() / ("node-" + std::to_string(id) + ".json"); }
    reckon::wire::AesKey key_of(int id) const { return reckon::wire::parse_key_file(read_file(key_file(id))).key; }

    void TearDown() override {
        // Nodes first (started after the gateway), so the gateway sees no traffic while it stops.
        for (auto it = processes_.rbegin(); it != processes_.rend(); ++it) {
            const auto status = (*it)->stop();
            EXPECT_TRUE(status.clean()) << "did not shut down cleanly on SIGTERM: " << (*it)->describe();
        }
        if (HasFailure()) {
            for (const auto& p : processes_) std::cerr << p->describe() << "\n";
        }
        processes_.clear();
    }

    fs::path tmp(const std::string& name) const { return tmp_.path() / name; }

    Process& spawn(std::vector<std::string> argv, const std::string& log_name) {
        processes_.push_back(std::make_unique<Process>(std::move(argv), tmp(log_name)));
        return *processes_.back();
    }

    GatewayHandle start_gateway(const fs::path& db, std::uint16_t air_port = 0) {
        Process& p = spawn({kGatewayBin, "serve", "--http", "127.0.0.1:0", "--air", "127.0.0.1:" + std::to_string(air_port), "--db",
                            db.string(), "--web", kWebDir, "--keys", keys_dir().string()},
                           "gateway-" + std::to_string(++gateways_started_));
        const auto line = p.wait_for_line("reckon-gateway listening", kStartTimeout);
        if (!line) throw std::runtime_error("gateway did not report its ports: " + p.describe());
        const auto ports = parse_ports(*line);
        if (!ports) throw std::runtime_error("unexpected readiness line '" + *line + "'");
        return {&p, ports->http, ports->air};
    }
    GatewayHandle start_gateway() { return start_gateway(tmp("gw.db")); }

    // Without a duty-cycle limit (--region none) the node sends a frame per fix and the tests
    // see fixes at once; StoreAndForward... and DutyCycle... run the EU868 default.
    NodeHandle start_node(int id, std::uint16_t air_port, std::vector<std::string> extra = {"--region", "none"},
                          const std::string& fix_rate = "2") {
        const fs::path log_dir = tmp("node-" + std::to_string(id) + "-logs");
        std::vector<std::string> argv = {kNodeBin, "run", "--air", "127.0.0.1:" + std::to_string(air_port), "--imu",
                                         "sim:square-4", "--node-id", std::to_string(id), "--http", "127.0.0.1:0",
                                         "--token", "secret", "--fix-rate", fix_rate, "--log-dir", log_dir.string(),
                                         "--key", key_file(id).string(), "--status-interval", "2"};
        argv.insert(argv.end(), extra.begin(), extra.end());
        Process& p = spawn(std::move(argv), "node-" + std::to_string(id) + "-" + std::to_string(++nodes_started_));
        const auto line = p.wait_for_line("reckon-node " + std::to_string(id) + " listening", kStartTimeout);
        if (!line) throw std::runtime_error("node did not report its port: " + p.describe());
        static const std::regex re(R"(http=127\.0\.0\.1:(\d+))");
        std::smatch m;
        if (!std::regex_search(*line, m, re)) throw std::runtime_error("unexpected readiness line '" + *line + "'");
        return {&p, id, static_cast<std::uint16_t>(std::stoi(m[1])), log_dir};
    }

    TempDir tmp_;  // declared first: removed only after every process has been stopped
    std::vector<std::unique_ptr<Process>> processes_;
    int gateways_started_ = 0;
    int nodes_started_ = 0;
};

// --- Two nodes, one gateway: fixes flow into REST and into the database ---------------------

TEST_F(SystemTest, TwoNodesFixesReachRestAndDatabase) {
    const auto gw = start_gateway();
    start_node(1, gw.air);
    start_node(2, gw.air);

    json nodes;
    ASSERT_TRUE(eventually(
        [&] {
            nodes = get_json(gw.http, "/api/nodes");
            return fix_count_of(nodes, 1) > 0 && fix_count_of(nodes, 2) > 0;
        },
        kSettleTimeout))
        << "both nodes should appear with fixes; last /api/nodes: " << nodes.dump();

    // The dashboard is served from --web next to the API.
    const HttpReply page = http_get(gw.http, "/");
    EXPECT_EQ(page.status, 200);
    EXPECT_TRUE(contains(page.header("Content-Type"), "text/html")) << page.header("Content-Type");
    EXPECT_TRUE(page.body == read_file(fs::path(kWebDir) / "index.html")) << "GET / should serve web/index.html";

    const json stats = get_json(gw.http, "/api/stats");
    EXPECT_GT(stats.at("frames_received").get<std::int64_t>(), 0) << stats.dump();
    EXPECT_EQ(stats.at("frames_rejected").get<std::int64_t>(), 0) << stats.dump();
    for (const char* reason : {"mic", "replay", "unknown_node", "malformed"})
        EXPECT_EQ(stats.at("rejected_by_reason").at(reason).get<std::int64_t>(), 0) << reason << ": " << stats.dump();
    EXPECT_GT(stats.at("fixes_stored").get<std::int64_t>(), 0) << stats.dump();
    EXPECT_GT(stats.at("payload_bytes").get<std::int64_t>(), 0) << stats.dump();

    for (const int id : {1, 2}) {
        const json tracks = get_json(gw.http, "/api/nodes/" + std::to_string(id) + "/tracks");
        ASSERT_TRUE(tracks.is_array() && !tracks.empty()) << "node " << id << " tracks: " << tracks.dump();
        const auto track_id = tracks.back().at("id").get<std::int64_t>();
        const json fixes = get_json(gw.http, "/api/tracks/" + std::to_string(track_id) + "/fixes");
        ASSERT_TRUE(fixes.is_array() && !fixes.empty()) << fixes.dump();
        std::int64_t last_seq = -1;
        for (const auto& f : fixes) {
            EXPECT_EQ(f.at("node_id").get<int>(), id) << f.dump();
            EXPECT_EQ(f.at("track_id").get<std::int64_t>(), track_id) << f.dump();
            const auto seq = f.at("seq").get<std::int64_t>();
            EXPECT_GT(seq, last_seq) << "fixes must come in increasing seq order: " << fixes.dump();
            last_seq = seq;
            // NaN travels as null, so "a finite number" is "a number" in JSON.
            ASSERT_TRUE(f.at("x").is_number() && f.at("y").is_number()) << f.dump();
            EXPECT_TRUE(std::isfinite(f["x"].get<double>()) && std::isfinite(f["y"].get<double>())) << f.dump();
        }
    }

    // The counts REST gives just before we look at the file: the file can only have more by then.
    nodes = get_json(gw.http, "/api/nodes");
    const std::int64_t rest1 = fix_count_of(nodes, 1);
    const std::int64_t rest2 = fix_count_of(nodes, 2);

    const Database db(tmp("gw.db"));
    const auto mode = db.query("PRAGMA journal_mode");
    ASSERT_EQ(mode.size(), 1u);
    EXPECT_EQ(mode[0][0], "wal");
    std::map<std::string, std::int64_t> on_disk;
    for (const auto& row :
         db.query("SELECT t.node_id, count(*) FROM fixes f JOIN tracks t ON t.id = f.track_id GROUP BY t.node_id")) {
        on_disk[row[0]] = std::stoll(row[1]);
    }
    EXPECT_EQ(on_disk.size(), 2u) << "only nodes 1 and 2 sent fixes";
    EXPECT_GE(on_disk["1"], rest1);
    EXPECT_GE(on_disk["2"], rest2);
    EXPECT_GT(rest1, 0);
    EXPECT_GT(rest2, 0);
}

// --- The live WebSocket feed ----------------------------------------------------------------

TEST_F(SystemTest, WebSocketStreamsFixesInSeqOrder) {
    const auto gw = start_gateway();
    // Subscribe before the nodes start, so the feed is the only way we learn of their fixes.
    WebSocketClient ws(gw.http, "/ws");
    start_node(1, gw.air);
    start_node(2, gw.air);

    std::map<int, std::vector<std::int64_t>> seqs;  // node -> seqs in arrival order
    std::vector<json> messages;
    const auto deadline = std::chrono::steady_clock::now() + kSettleTimeout;
    while ((seqs[1].size() < 3 || seqs[2].size() < 3) && std::chrono::steady_clock::now() < deadline) {
        const auto text = ws.read(std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now()));
        if (!text) break;
        const json m = json::parse(*text);
        ASSERT_TRUE(m.is_object() && m.contains("type")) << "every feed message names its type: " << *text;
        if (m["type"] != "fix") continue;  // other message kinds may share the feed
        messages.push_back(m);
        for (const char* key : {"node_id", "track_id", "seq", "x", "y"}) {
            ASSERT_TRUE(m.contains(key) && m[key].is_number()) << "missing or non-number '" << key << "': " << m.dump();
        }
        seqs[m["node_id"].get<int>()].push_back(m["seq"].get<std::int64_t>());
    }
    ASSERT_GE(seqs[1].size(), 3u) << "fix messages from node 1 within " << kSettleTimeout.count() << " s";
    ASSERT_GE(seqs[2].size(), 3u) << "fix messages from node 2 within " << kSettleTimeout.count() << " s";
    for (const auto& [node, list] : seqs) {
        for (std::size_t i = 1; i < list.size(); ++i) {
            EXPECT_LT(list[i - 1], list[i]) << "node " << node << " seq must increase on the feed";
        }
    }

    // What the feed announced is what was stored.
    const json& last = messages.back();
    const json fixes = get_json(gw.http, "/api/tracks/" + std::to_string(last["track_id"].get<std::int64_t>()) +
                                             "/fixes?after_seq=" + std::to_string(last["seq"].get<std::int64_t>() - 1) +
                                             "&limit=1");
    ASSERT_EQ(fixes.size(), 1u) << fixes.dump();
    EXPECT_EQ(fixes[0]["seq"], last["seq"]);
    EXPECT_EQ(fixes[0]["node_id"], last["node_id"]);
    EXPECT_DOUBLE_EQ(fixes[0]["x"].get<double>(), last["x"].get<double>());
}

// --- Recording started and stopped through the gateway's downlink -------------------------------

std::size_t count_lines(const fs::path& p) {
    const std::string text = read_file(p);
    return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// --- Magnetic disturbance: the node's verdict reaches /api/nodes through the status frame -----

// The emulated node's field has a magnet beside the sensor from 8 s to 20 s of its run
// (--sim-mag-disturbance). Its status (every 2 s) says so while it lasts, and not before or
// after; the count of rejected readings grows only then.
TEST_F(SystemTest, MagneticDisturbanceOfTheNodeShowsInApiNodesWhileItLasts) {
    const auto gw = start_gateway();
    const auto node = start_node(1, gw.air, {"--region", "none", "--sim-mag-disturbance", "8,20"});
    const auto mag_of = [&](const json& nodes) {
        const json n = find_node(nodes, 1);
        return n.is_object() && n.at("status").is_object() ? n.at("status") : json(nullptr);
    };
    json st, nodes;
    // Before the window: reported, not disturbed.
    ASSERT_TRUE(eventually([&] { return (st = mag_of(nodes = get_json(gw.http, "/api/nodes"))).is_object(); }, kSettleTimeout))
        << nodes.dump();
    ASSERT_TRUE(st.at("mag_disturbed").is_boolean()) << st.dump();
    EXPECT_FALSE(st.at("mag_disturbed").get<bool>()) << "disturbed before the magnet came: " << st.dump();
    const auto rejected_before = st.at("mag_rejected_samples").get<std::int64_t>();
    EXPECT_EQ(rejected_before, 0) << st.dump();
    // During it: disturbed, on the gateway and on the node itself.
    ASSERT_TRUE(eventually([&] {
        st = mag_of(get_json(gw.http, "/api/nodes"));
        return st.is_object() && st.at("mag_disturbed") == true;
    }, 20s)) << st.dump();
    EXPECT_GT(st.at("mag_rejected_samples").get<std::int64_t>(), 0) << st.dump();
    const json local = get_json(node.http, "/api/status");
    EXPECT_TRUE(local.at("mag_used").get<bool>()) << local.dump();
    EXPECT_GT(local.at("mag_rejected_samples").get<std::int64_t>(), 0) << local.dump();
    // After it: trusted again; the count stays.
    ASSERT_TRUE(eventually([&] {
        st = mag_of(get_json(gw.http, "/api/nodes"));
        return st.is_object() && st.at("mag_disturbed") == false;
    }, 25s)) << st.dump();
    const auto rejected_after = st.at("mag_rejected_samples").get<std::int64_t>();
    EXPECT_GT(rejected_after, 0);
    std::this_thread::sleep_for(5s);
    st = mag_of(get_json(gw.http, "/api/nodes"));
    EXPECT_EQ(st.at("mag_disturbed"), false) << st.dump();
    EXPECT_EQ(st.at("mag_rejected_samples").get<std::int64_t>(), rejected_after) << "readings rejected after the magnet went";
}

TEST_F(SystemTest, RecordCommandTravelsToNodeAndBack) {
    const auto gw = start_gateway();
    const auto node = start_node(1, gw.air);

    // The gateway only knows (and commands) a node it has heard from.
    json nodes;
    ASSERT_TRUE(eventually([&] { return fix_count_of(nodes = get_json(gw.http, "/api/nodes"), 1) > 0; },
                           kSettleTimeout))
        << nodes.dump();
    const auto track_before = find_node(nodes, 1).at("current_track_id").get<std::int64_t>();
    EXPECT_FALSE(find_node(nodes, 1).at("recording").get<bool>());

    // Bad requests first: they must not issue anything.
    EXPECT_EQ(http_post(gw.http, "/api/nodes/1/record", "not json").status, 400);
    EXPECT_EQ(http_post(gw.http, "/api/nodes/1/record", R"({"action":"dance"})").status, 400);
    EXPECT_EQ(http_post(gw.http, "/api/nodes/1/record", R"({"verb":"start"})").status, 400);
    EXPECT_EQ(http_post(gw.http, "/api/nodes/999/record", R"({"action":"start"})").status, 404);
    EXPECT_TRUE(find_node(get_json(gw.http, "/api/nodes"), 1).at("command").is_null())
        << "a rejected request must not leave a command behind";

    const HttpReply start = http_post(gw.http, "/api/nodes/1/record", R"({"action":"start"})");
    ASSERT_EQ(start.status, 202) << start.body;
    const json issued = start.json();
    EXPECT_EQ(issued.value("state", ""), "pending") << issued.dump();
    EXPECT_EQ(issued.value("action", ""), "start") << issued.dump();
    EXPECT_EQ(issued.value("node_id", 0), 1) << issued.dump();

    json n1;
    ASSERT_TRUE(eventually(
        [&] {
            n1 = find_node(get_json(gw.http, "/api/nodes"), 1);
            return n1.at("command").is_object() && n1["command"].value("state", "") == "acked" &&
                   n1.value("recording", false) && n1.value("current_track_id", std::int64_t{0}) != track_before;
        },
        5s))
        << "node 1 should ack, record and open a new track; last: " << n1.dump();
    EXPECT_EQ(n1["command"]["seq"], issued["seq"]);

    // The node writes the raw samples to a CSV in its log dir.
    fs::path csv;
    ASSERT_TRUE(eventually(
        [&] {
            std::error_code ec;
            for (const auto& e : fs::directory_iterator(node.log_dir, ec)) {
                if (e.path().extension() == ".csv") csv = e.path();
            }
            return !csv.empty() && count_lines(csv) >= 2;
        },
        5s))
        << "a recording with at least one row in " << node.log_dir;
    {
        std::ifstream in(csv);
        std::string header;
        std::getline(in, header);
        EXPECT_EQ(header, "t,gx,gy,gz,ax,ay,az,mx,my,mz");
    }
    const std::size_t rows_then = count_lines(csv);
    EXPECT_TRUE(eventually([&] { return count_lines(csv) > rows_then; }, 5s)) << "the recording should grow";

    const HttpReply stop = http_post(gw.http, "/api/nodes/1/record", R"({"action":"stop"})");
    ASSERT_EQ(stop.status, 202) << stop.body;
    EXPECT_EQ(stop.json().value("action", ""), "stop");
    ASSERT_TRUE(eventually(
        [&] {
            n1 = find_node(get_json(gw.http, "/api/nodes"), 1);
            return n1["command"].value("action", "") == "stop" && n1["command"].value("state", "") == "acked" &&
                   !n1.value("recording", true);
        },
        5s))
        << "node 1 should ack the stop and report recording false; last: " << n1.dump();
    const json status = get_json(node.http, "/api/status");
    EXPECT_FALSE(status.at("recording").get<bool>()) << status.dump();
}

// --- The node's own HTTP trigger ------------------------------------------------------------

TEST_F(SystemTest, NodeHttpTriggerRequiresBearerToken) {
    // The node needs somewhere to send; a radio of ours stands in for the gateway and proves the
    // node is on air with its id.
    reckon::hw::LoraRadio listener{reckon::hw::LoraRadioSetup{}};
    ASSERT_FALSE(listener.transceiver().start_receive()) << listener.driver().last_error();
    const auto node = start_node(4, listener.air()->port());

    reckon::wire::v1::KeyTable keys;
    keys[4] = {key_of(4), std::nullopt};
    EXPECT_TRUE(eventually(
        [&] {
            std::optional<reckon::hw::LoraPacket> p;
            if (listener.transceiver().receive(10ms, p) || !p || p->crc_error) return false;
            return reckon::wire::v1::verify_frame(p->bytes, reckon::wire::v1::Direction::uplink, keys).accepted;
        },
        5s, 1ms))
        << "the node should send v1 frames authenticated with its key";

    const json before = get_json(node.http, "/api/status");
    EXPECT_EQ(before.value("node_id", 0), 4) << before.dump();
    EXPECT_FALSE(before.value("recording", true)) << before.dump();

    const HttpReply none = http_post(node.http, "/api/record/start", "");
    EXPECT_EQ(none.status, 401) << none.body;
    EXPECT_EQ(none.header("WWW-Authenticate"), "Bearer");
    EXPECT_EQ(http_post(node.http, "/api/record/start", "", {{"Authorization", "Bearer wrong"}}).status, 401);
    EXPECT_EQ(http_post(node.http, "/api/record/start", "", {{"Authorization", "Bearer secre"}}).status, 401);
    EXPECT_EQ(http_post(node.http, "/api/record/start", "", {{"Authorization", "secret"}}).status, 401);
    EXPECT_FALSE(get_json(node.http, "/api/status").value("recording", true)) << "a refused request must not record";

    const HttpReply ok = http_post(node.http, "/api/record/start", "", {{"Authorization", "Bearer secret"}});
    ASSERT_EQ(ok.status, 200) << ok.body;
    const json started = ok.json();
    EXPECT_TRUE(started.value("recording", false)) << started.dump();
    const std::string log_file = started.value("log_file", "");
    EXPECT_FALSE(log_file.empty()) << started.dump();
    EXPECT_EQ(fs::path(log_file).parent_path(), node.log_dir) << started.dump();
    EXPECT_TRUE(fs::exists(log_file)) << log_file;

    const json status = get_json(node.http, "/api/status");
    EXPECT_TRUE(status.value("recording", false)) << status.dump();
    EXPECT_GT(status.value("samples", 0), 0) << status.dump();

    EXPECT_EQ(http_post(node.http, "/api/record/stop", "").status, 401);
    const HttpReply stopped = http_post(node.http, "/api/record/stop", "", {{"Authorization", "Bearer secret"}});
    ASSERT_EQ(stopped.status, 200) << stopped.body;
    EXPECT_FALSE(stopped.json().value("recording", true)) << stopped.body;
}

// --- What the gateway does with frames it should not trust -----------------------------------

TEST_F(SystemTest, UntrustedFramesAreRejectedByReasonAndDuplicatesStoredOnce) {
    const auto gw = start_gateway();  // no nodes: every frame on air is one of ours
    AirSender sender(gw.air);
    const auto stats = [&] { return get_json(gw.http, "/api/stats"); };
    const auto rejected = [&](const char* reason) { return stats().at("rejected_by_reason").at(reason).get<std::int64_t>(); };
    const auto received_at_least = [&](std::int64_t n) {
        return eventually([&] { return stats().at("frames_received").get<std::int64_t>() >= n; }, 5s, 20ms);
    };
    const reckon::wire::AesKey key = key_of(77);

    const auto valid = sealed_batch(77, 1000, key, make_batch(1, 4200, 150, -225));
    std::mt19937 rng(1234);  // fixed seed: the same "garbage" every run
    std::vector<std::uint8_t> garbage(17);
    for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());
    garbage[0] = 0x01;  // a v0 header: an old or foreign format
    auto flipped = valid;
    flipped[6] ^= 0x01;  // inside the position: only the MIC can tell
    const std::vector<std::uint8_t> truncated(valid.begin(), valid.begin() + 5);
    reckon::wire::AesKey stranger_key{};
    stranger_key.fill(0x5A);
    const auto stranger = sealed_batch(99, 1, stranger_key, make_batch(1, 100, 0, 0));   // no key file for 99
    const auto wrong_key = sealed_batch(77, 1001, stranger_key, make_batch(1, 100, 0, 0));  // 77's id, not its key

    for (const auto& f : {garbage, flipped, truncated, stranger, wrong_key}) sender.send(f);
    ASSERT_TRUE(received_at_least(5)) << stats().dump();
    json st = stats();
    EXPECT_EQ(st.at("frames_rejected").get<std::int64_t>(), 5) << st.dump();
    EXPECT_EQ(st["rejected_by_reason"]["malformed"].get<std::int64_t>(), 2) << st.dump();  // v0 header, truncated
    EXPECT_EQ(st["rejected_by_reason"]["mic"].get<std::int64_t>(), 2) << st.dump();        // flipped, wrong key
    EXPECT_EQ(st["rejected_by_reason"]["unknown_node"].get<std::int64_t>(), 1) << st.dump();
    EXPECT_EQ(st["rejected_by_reason"]["replay"].get<std::int64_t>(), 0) << st.dump();
    EXPECT_EQ(st.at("fixes_stored").get<std::int64_t>(), 0) << st.dump();
    const auto bytes_sent = garbage.size() + flipped.size() + truncated.size() + stranger.size() + wrong_key.size();
    EXPECT_EQ(st.at("payload_bytes").get<std::size_t>(), bytes_sent) << st.dump();
    EXPECT_EQ(get_json(gw.http, "/api/nodes"), json::array()) << "no node may come from a rejected frame";

    sender.send(valid);
    ASSERT_TRUE(eventually([&] { return stats().at("fixes_stored").get<std::int64_t>() == 1; }, 5s, 20ms)) << stats().dump();
    const json nodes = get_json(gw.http, "/api/nodes");
    ASSERT_EQ(nodes.size(), 1u) << nodes.dump();
    EXPECT_EQ(nodes[0].at("id").get<int>(), 77) << nodes.dump();
    const json tracks = get_json(gw.http, "/api/nodes/77/tracks");
    ASSERT_EQ(tracks.size(), 1u) << tracks.dump();
    const json fixes = get_json(gw.http, "/api/tracks/" + std::to_string(tracks[0].at("id").get<int>()) + "/fixes");
    ASSERT_EQ(fixes.size(), 1u) << fixes.dump();
    EXPECT_EQ(fixes[0].at("seq").get<int>(), 4200);  // v1: the fix's time in 10 ms ticks
    EXPECT_DOUBLE_EQ(fixes[0].at("x").get<double>(), 1.5);
    EXPECT_DOUBLE_EQ(fixes[0].at("y").get<double>(), -2.25);

    // The same frame heard again (a second gateway's copy, a retry, or an attacker's recording)
    // is a replay: counted, not stored.
    sender.send(valid);
    ASSERT_TRUE(eventually([&] { return rejected("replay") == 1; }, 5s, 20ms)) << stats().dump();
    st = stats();
    EXPECT_EQ(st.at("fixes_stored").get<std::int64_t>(), 1) << st.dump();
    EXPECT_EQ(st.at("duplicate_frames").get<std::int64_t>(), 1) << st.dump();
    // An authentic frame from further back: a replay too, though no copy of it was ever accepted.
    sender.send(sealed_batch(77, 999, key, make_batch(1, 4100, 0, 0)));
    ASSERT_TRUE(eventually([&] { return rejected("replay") == 2; }, 5s, 20ms)) << stats().dump();
    EXPECT_EQ(stats().at("fixes_stored").get<std::int64_t>(), 1);

    // The node's next frame is stored again; a fix re-sent in it (store-and-forward) only once.
    reckon::wire::v1::PositionBatch next = make_batch(1, 4200, 150, -225);
    next.fixes.push_back({4250, 175, -200, 25, 0, false});
    sender.send(sealed_batch(77, 1002, key, next));
    ASSERT_TRUE(eventually([&] { return stats().at("fixes_stored").get<std::int64_t>() == 2; }, 5s, 20ms)) << stats().dump();
    EXPECT_GE(stats().at("duplicates").get<std::int64_t>(), 1);
    EXPECT_EQ(get_json(gw.http, "/api/tracks/" + std::to_string(tracks[0].at("id").get<int>()) + "/fixes").size(), 2u);
}

// --- The database survives a gateway restart -------------------------------------------------

TEST_F(SystemTest, StoredFixesSurviveGatewayRestart) {
    const fs::path db = tmp("gw.db");
    auto gw = start_gateway(db);
    const auto node = start_node(1, gw.air);
    json nodes;
    ASSERT_TRUE(eventually([&] { return fix_count_of(nodes = get_json(gw.http, "/api/nodes"), 1) >= 3; },
                           kSettleTimeout))
        << nodes.dump();

    // Silence the node first so nothing changes between our snapshot and the restart.
    const auto node_exit = node.process->stop();
    EXPECT_TRUE(node_exit.clean()) << node.process->describe();
    const json tracks = get_json(gw.http, "/api/nodes/1/tracks");
    ASSERT_FALSE(tracks.empty());
    const std::string fixes_url = "/api/tracks/" + std::to_string(tracks.back().at("id").get<int>()) + "/fixes";
    // The last datagrams may still be on their way through the gateway's queue.
    json before;
    ASSERT_TRUE(eventually(
        [&] {
            const json now = get_json(gw.http, fixes_url);
            const bool settled = now == before;
            before = now;
            return settled;
        },
        5s, 300ms));
    ASSERT_GE(before.size(), 3u) << before.dump();

    const auto gw_exit = gw.process->stop();
    ASSERT_TRUE(gw_exit.clean()) << "SIGTERM must stop the gateway with exit code 0: " << gw.process->describe();
    EXPECT_TRUE(contains(gw.process->stderr_text(), "reckon-gateway: stopped")) << gw.process->describe();

    gw = start_gateway(db);
    const json after = get_json(gw.http, fixes_url);
    EXPECT_EQ(after, before) << "the restarted gateway must serve the same fixes";
    const json n1 = find_node(get_json(gw.http, "/api/nodes"), 1);
    ASSERT_TRUE(n1.is_object());
    EXPECT_EQ(n1.at("fix_count").get<std::size_t>(), before.size());
    EXPECT_EQ(get_json(gw.http, "/api/stats").at("fixes_stored").get<std::size_t>(), before.size());
}

// --- Frame counters survive restarts of both sides ------------------------------------------

TEST_F(SystemTest, CountersSurviveRestartsOfNodeAndGateway) {
    const fs::path db = tmp("gw.db");
    auto gw = start_gateway(db);
    const std::uint16_t air = gw.air;
    auto node = start_node(1, air);
    const auto stat = [&](const char* key) { return get_json(gw.http, "/api/stats").at(key); };
    ASSERT_TRUE(eventually([&] { return stat("fixes_stored").get<std::int64_t>() >= 3; }, kSettleTimeout))
        << get_json(gw.http, "/api/stats").dump();
    const auto counter_before = get_json(node.http, "/api/status").at("uplink_counter").get<std::int64_t>();
    ASSERT_TRUE(node.process->stop().clean()) << node.process->describe();

    // The restarted node counts on from where it was (a reused counter would be a replay) and
    // opens a new track, its clock having started again from zero.
    node = start_node(1, air);
    const auto stored_then = stat("fixes_stored").get<std::int64_t>();
    ASSERT_TRUE(eventually([&] { return stat("fixes_stored").get<std::int64_t>() >= stored_then + 3; }, kSettleTimeout))
        << get_json(gw.http, "/api/stats").dump();
    EXPECT_GT(get_json(node.http, "/api/status").at("uplink_counter").get<std::int64_t>(), counter_before);
    EXPECT_EQ(stat("rejected_by_reason").at("replay").get<std::int64_t>(), 0) << get_json(gw.http, "/api/stats").dump();
    EXPECT_EQ(stat("rejected_by_reason").at("mic").get<std::int64_t>(), 0) << get_json(gw.http, "/api/stats").dump();
    EXPECT_GE(get_json(gw.http, "/api/nodes/1/tracks").size(), 2u);

    // A command before the gateway restarts, and one after: the node takes the second only if
    // the gateway's downlink counter (and command numbering) came back from its database.
    ASSERT_EQ(http_post(gw.http, "/api/nodes/1/record", R"({"action":"start"})").status, 202);
    const auto acked = [&](const char* action) {
        return eventually(
            [&] {
                const json n = find_node(get_json(gw.http, "/api/nodes"), 1);
                return n.is_object() && n["command"].is_object() && n["command"].value("action", "") == action &&
                       n["command"].value("state", "") == "acked";
            },
            kSettleTimeout);
    };
    ASSERT_TRUE(acked("start")) << get_json(gw.http, "/api/nodes").dump();
    ASSERT_TRUE(gw.process->stop().clean()) << gw.process->describe();

    gw = start_gateway(db, air);
    const auto stored_after_restart = stat("fixes_stored").get<std::int64_t>();
    ASSERT_TRUE(eventually([&] { return stat("fixes_stored").get<std::int64_t>() >= stored_after_restart + 3; },
                           kSettleTimeout))
        << get_json(gw.http, "/api/stats").dump();
    EXPECT_EQ(stat("rejected_by_reason").at("replay").get<std::int64_t>(), 0) << get_json(gw.http, "/api/stats").dump();
    ASSERT_EQ(http_post(gw.http, "/api/nodes/1/record", R"({"action":"stop"})").status, 202);
    ASSERT_TRUE(acked("stop")) << get_json(gw.http, "/api/nodes").dump();
    EXPECT_TRUE(eventually([&] { return !get_json(node.http, "/api/status").value("recording", true); }, 5s));
}

// --- Store-and-forward across a radio outage ----------------------------------------------------

TEST_F(SystemTest, StoreAndForwardFillsA60SecondOutageWithEveryFixOnce) {
    const auto gw = start_gateway();
    reckon::testing::AirRelay relay(gw.air);
    // The EU868 duty-cycle default at SF7, one fix a second (what its 1 % sustains): fixes go in
    // batches of about ten, statuses every 2 s.
    const auto node = start_node(3, relay.port(), {}, "1");
    const auto stored = [&] { return get_json(gw.http, "/api/stats").at("fixes_stored").get<std::int64_t>(); };
    ASSERT_TRUE(eventually([&] { return stored() >= 4; }, 40s)) << get_json(gw.http, "/api/stats").dump();

    relay.set_outage(true);  // under water: nothing either way
    const auto stored_at_outage = stored();
    std::this_thread::sleep_for(60s);
    EXPECT_LE(stored(), stored_at_outage + 0) << "nothing can arrive while the air is cut";
    const json during = get_json(node.http, "/api/status");
    EXPECT_EQ(during.value("link", ""), "down") << during.dump();
    EXPECT_GT(during.value("queue_depth", 0), 40) << during.dump();
    EXPECT_GT(relay.dropped(), 0u);
    relay.set_outage(false);

    // The backlog drains while live fixes keep coming; then stop the node and compare.
    ASSERT_TRUE(eventually(
        [&] {
            const json st = get_json(node.http, "/api/status");
            return st.value("link", "") == "up" && st.value("queue_depth", 1) == 0 && st.value("fixes_unconfirmed", 1) == 0;
        },
        90s, 500ms))
        << get_json(node.http, "/api/status").dump();
    const json final_status = get_json(node.http, "/api/status");
    // The node noticed the outage (three unanswered statuses) and kept what it could not send.
    EXPECT_GT(final_status.value("fixes_backlogged", 0), 40) << final_status.dump();
    EXPECT_LE(final_status.value("duty_used_s", 1e9), 36.0) << final_status.dump();
    // Once receipts flowed, live batches went with the 1-byte counter (and the gateway placed
    // every one: the track below has no hole).
    EXPECT_GT(final_status.value("short_counter_batches", 0), 0) << final_status.dump();
    ASSERT_TRUE(node.process->stop().clean()) << node.process->describe();

    const json tracks = get_json(gw.http, "/api/nodes/3/tracks");
    ASSERT_EQ(tracks.size(), 1u) << tracks.dump();
    const json fixes = get_json(gw.http, "/api/tracks/" + std::to_string(tracks[0].at("id").get<int>()) + "/fixes?limit=100000");
    ASSERT_GT(fixes.size(), 70u) << "at 1 fix/s, over a minute of outage and more";
    // No holes and no duplicates: every second of the node's time exactly once, in order. The
    // node stamps samples with its clock, so on a loaded machine a fix time may sit a few ticks
    // off the grid (a read 130 ms late has been seen in CI); a lost fix would leave a step of
    // about 2 s, a duplicate a step of 0.
    for (std::size_t i = 1; i < fixes.size(); ++i) {
        const auto step = fixes[i].at("seq").get<std::int64_t>() - fixes[i - 1].at("seq").get<std::int64_t>();
        ASSERT_TRUE(step >= 50 && step <= 150) << "fix " << i << " of " << fixes.size() << ": step " << step;
    }
    const Database dbf(tmp("gw.db"));
    const auto rows = dbf.query("SELECT count(*), count(DISTINCT seq) FROM fixes");
    EXPECT_EQ(rows[0][0], rows[0][1]);
    EXPECT_EQ(std::stoul(rows[0][0]), fixes.size());
}

// --- Command-line and config errors (no network needed) ---------------------------------------

class CliTest : public ::testing::Test {
protected:
    reckon::testing::RunResult run(std::vector<std::string> argv) {
        return run_to_completion(std::move(argv), tmp_.path() / ("run-" + std::to_string(++runs_)));
    }
    fs::path tmp(const std::string& name) const { return tmp_.path() / name; }

    TempDir tmp_;
    int runs_ = 0;
};

// A usage error: the process ended by itself, non-zero, and said why on stderr.
::testing::AssertionResult fails_naming(const reckon::testing::RunResult& r, const std::string& what) {
    if (!r.status.exited || r.status.code == 0 || !contains(r.err, what)) {
        return ::testing::AssertionFailure() << "expected a non-zero exit naming '" << what << "', got "
                                             << r.status.describe() << "\nstdout: " << r.out << "\nstderr: " << r.err;
    }
    return ::testing::AssertionSuccess();
}

TEST_F(CliTest, GatewayRejectsUnknownFlag) {
    EXPECT_TRUE(fails_naming(run({kGatewayBin, "serve", "--bogus"}), "--bogus"));
}

TEST_F(CliTest, NodeRejectsOutOfRangeRate) {
    EXPECT_TRUE(fails_naming(run({kNodeBin, "run", "--rate", "5", "--air", "127.0.0.1:1"}), "--rate"));
}

TEST_F(CliTest, NodeRefusesABadCalibrationFileNamingIt) {
    const fs::path cal = tmp("cal.json");
    write_file(cal, R"({"format": "reckon-calibration", "version": 1, "gyro": {"bias_rads": [0, 0]}})");
    const auto r = run({kNodeBin, "run", "--calibration", cal.string(), "--air", "127.0.0.1:1", "--http", "127.0.0.1:0"});
    EXPECT_TRUE(r.status.exited && r.status.code == 1) << r.status.describe() << ": " << r.err;
    EXPECT_TRUE(contains(r.err, cal.string())) << r.err;
    EXPECT_TRUE(contains(r.err, "--calibration")) << r.err;
}

TEST_F(CliTest, NodeConfigWithWrongTypeNamesKey) {
    const fs::path cfg = tmp("node.json");
    write_file(cfg, R"({"rate_hz": "fast"})");
    const auto r = run({kNodeBin, "run", "--config", cfg.string()});
    EXPECT_TRUE(fails_naming(r, "rate_hz"));
    EXPECT_TRUE(contains(r.err, cfg.string())) << "the message should name the file: " << r.err;
}

TEST_F(CliTest, NodeConfigWithUnknownKeyNamesKey) {
    const fs::path cfg = tmp("node.json");
    write_file(cfg, R"({"node_id": 3, "colour": "blue"})");
    EXPECT_TRUE(fails_naming(run({kNodeBin, "run", "--config", cfg.string()}), "colour"));
}

TEST_F(CliTest, GatewayRefusesNonDatabaseFileAndLeavesItAlone) {
    const fs::path notes = tmp("notes.txt");
    std::string content;
    for (int i = 0; i < 200; ++i) content += "line " + std::to_string(i) + ": these are notes, not a database\n";
    write_file(notes, content);
    const auto r = run({kGatewayBin, "serve", "--db", notes.string(), "--web", kWebDir, "--http", "127.0.0.1:0",
                        "--air", "127.0.0.1:0"});
    EXPECT_TRUE(fails_naming(r, notes.string()));
    // Compared as a whole but not printed: a diff of two large buffers helps nobody.
    EXPECT_TRUE(read_file(notes) == content) << "the file's bytes must be unchanged";
    EXPECT_FALSE(fs::exists(notes.string() + "-wal"));
    EXPECT_FALSE(fs::exists(notes.string() + "-shm"));
}

TEST_F(CliTest, HelpListsEveryFlag) {
    const auto node = run({kNodeBin, "run", "--help"});
    EXPECT_TRUE(node.status.clean()) << node.status.describe() << "\n" << node.err;
    for (const char* flag : {"--air", "--imu", "--node-id", "--http", "--token", "--config"}) {
        EXPECT_TRUE(contains(node.out, flag)) << "reckon-node run --help should list " << flag << ":\n" << node.out;
    }
    const auto gateway = run({kGatewayBin, "serve", "--help"});
    EXPECT_TRUE(gateway.status.clean()) << gateway.status.describe() << "\n" << gateway.err;
    for (const char* flag : {"--http", "--air", "--db", "--web", "--config"}) {
        EXPECT_TRUE(contains(gateway.out, flag)) << "reckon-gateway serve --help should list " << flag << ":\n"
                                                 << gateway.out;
    }
    // The top-level help must at least lead to the subcommand.
    const auto top = run({kNodeBin, "--help"});
    EXPECT_TRUE(top.status.clean()) << top.status.describe();
    EXPECT_TRUE(contains(top.out, "run")) << top.out;
}

}  // namespace

// --- Hardware: probe, calibrate and a missing radio, through the binaries --------------------

TEST_F(CliTest, NodeProbeFindsTheEmulatedChips) {
    const auto r = run({kNodeBin, "probe", "--emulated"});
    EXPECT_TRUE(r.status.clean()) << r.status.describe() << "\n" << r.err;
    EXPECT_TRUE(contains(r.out, "MPU-9250 (WHO_AM_I 0x71)")) << r.out;
    EXPECT_TRUE(contains(r.out, "RegVersion 0x12")) << r.out;
    EXPECT_TRUE(contains(r.out, "noise floor RSSI")) << r.out;
}

TEST_F(CliTest, NodeProbeWithoutHardwareFailsNamingEachDevice) {
    const auto r = run({kNodeBin, "probe", "--i2c", "/dev/i2c-reckon-none", "--spi", "/dev/spidev-reckon-none"});
    EXPECT_TRUE(fails_naming(r, "/dev/i2c-reckon-none"));
    EXPECT_TRUE(contains(r.err, "/dev/spidev-reckon-none")) << r.err;
}

TEST_F(CliTest, NodeCalibrateWritesOnePartPerRunAndKeepsTheOthers) {
    const fs::path cal = tmp("cal.json");
    const auto mag = run({kNodeBin, "calibrate", "--mag", "--output", cal.string()});
    ASSERT_TRUE(mag.status.clean()) << mag.status.describe() << "\n" << mag.err;
    EXPECT_TRUE(contains(mag.out, "coverage_percent")) << mag.out;
    const auto gyro = run({kNodeBin, "calibrate", "--gyro", "--output", cal.string()});
    ASSERT_TRUE(gyro.status.clean()) << gyro.status.describe() << "\n" << gyro.err;
    EXPECT_TRUE(contains(gyro.out, "(gyro, mag)")) << gyro.out;
    // Two parts at once is a usage error; nothing is written.
    const auto both = run({kNodeBin, "calibrate", "--gyro", "--mag", "--output", cal.string()});
    EXPECT_TRUE(both.status.exited && both.status.code == 2) << both.status.describe() << both.err;
}

TEST_F(CliTest, GatewayWithAMissingRadioFailsNamingTheDevice) {
    const auto r = run({kGatewayBin, "serve", "--radio", "sx127x", "--spi", "/dev/spidev-reckon-none", "--db",
                        tmp("gw.db").string(), "--web", kWebDir, "--http", "127.0.0.1:0"});
    EXPECT_TRUE(fails_naming(r, "/dev/spidev-reckon-none"));
    EXPECT_TRUE(contains(r.err, "--radio sx127x")) << r.err;
}
