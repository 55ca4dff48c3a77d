#include "gateway/api/router.hpp"

#include "gateway/api/json_views.hpp"
#include "common/fusion/estimator_wire_id.hpp"
#include "test_db.hpp"

#include <boost/beast/http/verb.hpp>
#include <gtest/gtest.h>

namespace reckon::gateway {
namespace {

namespace http = boost::beast::http;

class RouterTest : public ::testing::Test {
protected:
    void SetUp() override {
        for (std::uint32_t seq = 0; seq < 5; ++seq) {
            Fix f;
            f.node_id = 1;
            f.track_id = 1;
            f.seq = seq;
            f.t_s = seq;
            f.pos_m = {0.5 * seq, 1.0, 0.0};
            store.append(f, 1000 + seq);
        }
    }

    HttpResponse call(http::verb verb, const std::string& target, const std::string& body = "") {
        HttpRequest req{verb, target, 11};
        req.body() = body;
        req.prepare_payload();
        return router.handle(req, 5000);
    }

    nlohmann::json json_of(const HttpResponse& res) { return nlohmann::json::parse(res.body()); }

    testing::TempDir dir;
    Store store{dir.path() / "gw.db"};
    CommandBook commands{store};
    IngestStats stats;
    NodeStatusBook status;
    ApiRouter router{store, commands, stats, status, [] { return nlohmann::json{{"ws_clients", 0}}; }};
};

TEST_F(RouterTest, ListsNodesTracksAndFixes) {
    auto res = call(http::verb::get, "/api/nodes");
    ASSERT_EQ(res.result(), http::status::ok);
    EXPECT_EQ(res[http::field::content_type], "application/json");
    auto nodes = json_of(res);
    ASSERT_EQ(nodes.size(), 1u);
    EXPECT_EQ(nodes[0]["id"], 1);
    EXPECT_EQ(nodes[0]["fix_count"], 5);
    EXPECT_TRUE(nodes[0]["command"].is_null());
    EXPECT_TRUE(nodes[0]["status"].is_null());  // not heard over the air since start
    EXPECT_TRUE(nodes[0]["link"].is_null());
    const auto track_id = nodes[0]["current_track_id"].get<std::int64_t>();

    auto tracks = json_of(call(http::verb::get, "/api/nodes/1/tracks"));
    ASSERT_EQ(tracks.size(), 1u);
    EXPECT_EQ(tracks[0]["id"], track_id);

    auto fixes = json_of(call(http::verb::get, "/api/tracks/" + std::to_string(track_id) + "/fixes"));
    ASSERT_EQ(fixes.size(), 5u);
    EXPECT_EQ(fixes[4]["seq"], 4);
    EXPECT_DOUBLE_EQ(fixes[4]["x"].get<double>(), 2.0);
    for (const char* key : {"node_id", "track_id", "t_s", "y", "z", "vx", "vy", "vz", "qw", "qx", "qy", "qz",
                            "stationary", "recording", "received_ms"}) {
        EXPECT_TRUE(fixes[0].contains(key)) << key;
    }
    auto page = json_of(call(http::verb::get, "/api/tracks/" + std::to_string(track_id) + "/fixes?after_seq=1&limit=2"));
    ASSERT_EQ(page.size(), 2u);
    EXPECT_EQ(page[0]["seq"], 2);
}

TEST_F(RouterTest, StatsHaveTheContractKeys) {
    stats.frames_received = 7;
    stats.frames_rejected = 2;
    auto j = json_of(call(http::verb::get, "/api/stats"));
    EXPECT_EQ(j["frames_received"], 7);
    EXPECT_EQ(j["frames_rejected"], 2);
    EXPECT_EQ(j["fixes_stored"], 5);
    EXPECT_TRUE(j.contains("ws_clients"));
    for (const char* key : {"duplicates", "payload_bytes", "downlinks_sent", "duplicate_frames"}) {
        EXPECT_EQ(j[key], 0) << key;
    }
    EXPECT_TRUE(j["bytes_per_fix"].is_number());
    EXPECT_EQ(j["bytes_per_fix"], 0.0);
    ASSERT_TRUE(j["rejected_by_reason"].is_object());
    EXPECT_EQ(j["rejected_by_reason"].size(), 4u);
    for (const char* reason : {"mic", "replay", "unknown_node", "malformed"}) {
        EXPECT_EQ(j["rejected_by_reason"][reason], 0) << reason;
    }

    stats.rejected(wire::v1::RejectReason::mic) = 3;
    stats.rejected(wire::v1::RejectReason::replay) = 4;
    stats.rejected(wire::v1::RejectReason::unknown_node) = 5;
    stats.rejected(wire::v1::RejectReason::malformed) = 6;
    stats.duplicate_frames = 2;
    stats.payload_bytes = 80;
    j = json_of(call(http::verb::get, "/api/stats"));
    EXPECT_EQ(j["rejected_by_reason"]["mic"], 3);
    EXPECT_EQ(j["rejected_by_reason"]["replay"], 4);
    EXPECT_EQ(j["rejected_by_reason"]["unknown_node"], 5);
    EXPECT_EQ(j["rejected_by_reason"]["malformed"], 6);
    EXPECT_EQ(j["duplicate_frames"], 2);
    EXPECT_EQ(j["payload_bytes"], 80);
    EXPECT_DOUBLE_EQ(j["bytes_per_fix"].get<double>(), 16.0);  // 80 bytes for 5 fixes
}

TEST(RouterStats, BytesPerFixIsNullWithoutFixes) {
    testing::TempDir dir;
    Store store{dir.path() / "gw.db"};
    CommandBook commands{store};
    IngestStats stats;
    stats.payload_bytes = 40;
    NodeStatusBook status;
    ApiRouter router{store, commands, stats, status};
    HttpRequest req{http::verb::get, "/api/stats", 11};
    const auto j = nlohmann::json::parse(router.handle(req, 0).body());
    EXPECT_TRUE(j["bytes_per_fix"].is_null());
    EXPECT_EQ(j["payload_bytes"], 40);
}

TEST_F(RouterTest, RecordQueuesACommand) {
    auto res = call(http::verb::post, "/api/nodes/1/record", R"({"action":"start"})");
    ASSERT_EQ(res.result(), http::status::accepted);
    auto j = json_of(res);
    EXPECT_EQ(j["node_id"], 1);
    EXPECT_EQ(j["action"], "start");
    EXPECT_EQ(j["state"], "pending");
    EXPECT_EQ(j["seq"], 1);
    EXPECT_TRUE(j["acked_ms"].is_null());
    ASSERT_TRUE(commands.entry(1));
    EXPECT_EQ(commands.entry(1)->command.code, wire::v1::CommandCode::start_recording);
    EXPECT_EQ(json_of(call(http::verb::get, "/api/nodes"))[0]["command"]["state"], "pending");

    res = call(http::verb::post, "/api/nodes/1/record", R"({"action":"stop"})");
    ASSERT_EQ(res.result(), http::status::accepted);
    EXPECT_EQ(json_of(res)["action"], "stop");
    EXPECT_EQ(json_of(res)["seq"], 2);
    commands.on_ack(1, {2, wire::v1::AckResult::done}, 6000);
    j = json_of(call(http::verb::get, "/api/nodes/1"))["command"];
    EXPECT_EQ(j["action"], "stop");
    EXPECT_EQ(j["state"], "acked");
    EXPECT_EQ(j["acked_ms"], 6000);
}

TEST_F(RouterTest, CommandEndpointQueuesV1Commands) {
    auto res = call(http::verb::post, "/api/nodes/1/command", R"({"command":"set_fix_interval","fix_interval_s":0.5})");
    ASSERT_EQ(res.result(), http::status::accepted) << res.body();
    auto j = json_of(res);
    EXPECT_EQ(j["node_id"], 1);
    EXPECT_EQ(j["action"], "set_fix_interval");
    EXPECT_EQ(j["fix_interval_s"], 0.5);
    EXPECT_EQ(j["state"], "pending");
    ASSERT_TRUE(commands.pending(1));
    EXPECT_EQ(*commands.pending(1), (wire::v1::NodeCommand{j["seq"].get<std::uint32_t>(),
                                                           wire::v1::CommandCode::set_fix_interval, 50}));

    res = call(http::verb::post, "/api/nodes/1/command", R"({"command":"set_estimator","estimator":"madgwick"})");
    ASSERT_EQ(res.result(), http::status::accepted) << res.body();
    j = json_of(res);
    EXPECT_EQ(j["action"], "set_estimator");
    EXPECT_EQ(j["estimator"], "madgwick");
    // madgwick's fixed wire id (tests/common/estimator_wire_id_test.cpp pins the table).
    EXPECT_EQ(commands.pending(1)->argument, 8u);
    EXPECT_EQ(j["estimator_id"], 8);

    // The node refuses it: the node list says so.
    commands.on_ack(1, {j["seq"].get<std::uint32_t>(), wire::v1::AckResult::refused}, 7000);
    j = json_of(call(http::verb::get, "/api/nodes"))[0]["command"];
    EXPECT_EQ(j["state"], "refused");
    EXPECT_EQ(j["action"], "set_estimator");

    for (const char* body : {R"({"command":"start_recording"})", R"({"command":"stop_recording"})"}) {
        res = call(http::verb::post, "/api/nodes/1/command", body);
        EXPECT_EQ(res.result(), http::status::accepted) << body;
    }
    EXPECT_EQ(commands.pending(1)->code, wire::v1::CommandCode::stop_recording);
    EXPECT_EQ(json_of(res)["action"], "stop");
}

// Every estimator goes out under its fixed wire id, and a node's status or a command with an id
// this build has no estimator for shows the number and a null name, read from nowhere.
TEST_F(RouterTest, EstimatorsTravelUnderTheirFixedWireIds) {
    for (const EstimatorWireId& e : estimator_wire_ids()) {
        const auto res = call(http::verb::post, "/api/nodes/1/command",
                              R"({"command":"set_estimator","estimator":")" + std::string(e.name) + "\"}");
        ASSERT_EQ(res.result(), http::status::accepted) << e.name << ": " << res.body();
        EXPECT_EQ(commands.pending(1)->argument, e.id) << e.name;
        EXPECT_EQ(json_of(res)["estimator"], std::string(e.name));
        EXPECT_EQ(json_of(res)["estimator_id"], e.id);
    }
    wire::v1::StatusReport s;
    s.sample_rate_hz = 100;
    s.fix_interval_10ms = 100;
    for (const EstimatorWireId& e : estimator_wire_ids()) {
        s.estimator_id = e.id;
        status.on_status(1, s, 4000);
        EXPECT_EQ(json_of(call(http::verb::get, "/api/nodes/1"))["status"]["estimator"], std::string(e.name)) << e.id;
    }
    for (std::uint32_t unknown : {estimator_wire_ids().back().id + 1, 0xFFFFFFFFu}) {
        s.estimator_id = unknown;
        status.on_status(1, s, 5000);
        const auto st = json_of(call(http::verb::get, "/api/nodes/1"))["status"];
        EXPECT_TRUE(st["estimator"].is_null()) << st;
        EXPECT_EQ(st["estimator_id"], unknown);
        // A command entry with such an argument (e.g. issued by a newer gateway on the same
        // database) is shown the same way.
        const CommandBook::Entry entry{{9, wire::v1::CommandCode::set_estimator, unknown}, 1, CommandBook::State::pending, 0};
        const auto j = to_json(entry);
        EXPECT_TRUE(j["estimator"].is_null()) << j;
        EXPECT_EQ(j["estimator_id"], unknown);
    }
}

TEST_F(RouterTest, CommandEndpointErrorsSayWhatIsWrong) {
    struct Case {
        std::string target, body;
        http::status status;
        std::string says;
    };
    const Case cases[] = {
        {"/api/nodes/1/command", "not json", http::status::bad_request, "JSON object"},
        {"/api/nodes/1/command", R"([1])", http::status::bad_request, "JSON object"},
        {"/api/nodes/1/command", R"({"fix_interval_s":1})", http::status::bad_request, "\"command\""},
        {"/api/nodes/1/command", R"({"command":"dance"})", http::status::bad_request, "unknown command 'dance'"},
        {"/api/nodes/1/command", R"({"command":"set_fix_interval"})", http::status::bad_request, "fix_interval_s"},
        {"/api/nodes/1/command", R"({"command":"set_fix_interval","fix_interval_s":"1"})", http::status::bad_request,
         "fix_interval_s"},
        {"/api/nodes/1/command", R"({"command":"set_fix_interval","fix_interval_s":0})", http::status::bad_request,
         "0.01 to 3600"},
        {"/api/nodes/1/command", R"({"command":"set_fix_interval","fix_interval_s":4000})", http::status::bad_request,
         "0.01 to 3600"},
        {"/api/nodes/1/command", R"({"command":"set_fix_interval","interval":1})", http::status::bad_request,
         "unknown field 'interval'"},
        {"/api/nodes/1/command", R"({"command":"set_estimator","estimator":"kalman9"})", http::status::bad_request,
         "unknown estimator 'kalman9'; known: "},
        {"/api/nodes/1/command", R"({"command":"set_estimator","estimator":3})", http::status::bad_request,
         "\"estimator\""},
        {"/api/nodes/1/command", R"({"command":"start_recording","estimator":"madgwick"})", http::status::bad_request,
         "unknown field 'estimator'"},
        {"/api/nodes/9/command", R"({"command":"start_recording"})", http::status::not_found, "no node 9"},
        {"/api/nodes/0/command", R"({"command":"start_recording"})", http::status::bad_request, "1..65535"},
    };
    for (const Case& c : cases) {
        const auto res = call(http::verb::post, c.target, c.body);
        EXPECT_EQ(res.result(), c.status) << c.target << " " << c.body;
        const auto j = json_of(res);
        ASSERT_TRUE(j.contains("error")) << c.body;
        EXPECT_NE(j["error"].get<std::string>().find(c.says), std::string::npos) << c.body << " -> " << j["error"];
    }
    EXPECT_EQ(call(http::verb::get, "/api/nodes/1/command").result(), http::status::method_not_allowed);
    EXPECT_FALSE(commands.entry(1));  // no bad request queued anything
    EXPECT_EQ(store.last_command_seq(1), 0u);  // nor spent a seq
}

TEST_F(RouterTest, NodesShowTheLatestStatusAndLink) {
    wire::v1::StatusReport s;
    s.battery_percent = 64;
    s.recording = true;
    s.track_id = 3;
    s.sample_rate_hz = 100;
    s.fix_interval_10ms = 50;
    s.estimator_id = 0;
    s.queue_depth = 17;
    s.imu_errors = 1;
    s.radio_errors = 2;
    s.storage_errors = 3;
    status.on_status(1, s, 4000);
    status.on_heard(1, 4100, -97.0, 5.5);
    for (const auto& node : {json_of(call(http::verb::get, "/api/nodes"))[0], json_of(call(http::verb::get, "/api/nodes/1"))}) {
        const auto& st = node["status"];
        ASSERT_TRUE(st.is_object()) << node;
        EXPECT_EQ(st["received_ms"], 4000);
        EXPECT_EQ(st["battery_percent"], 64);
        EXPECT_EQ(st["recording"], true);
        EXPECT_EQ(st["track_id"], 3);
        EXPECT_EQ(st["sample_rate_hz"], 100);
        EXPECT_DOUBLE_EQ(st["fix_interval_s"].get<double>(), 0.5);
        EXPECT_EQ(st["estimator_id"], 0);
        EXPECT_EQ(st["estimator"], "angular-rate");  // wire id 0
        EXPECT_EQ(st["queue_depth"], 17);
        EXPECT_EQ(st["imu_errors"], 1);
        EXPECT_EQ(st["radio_errors"], 2);
        EXPECT_EQ(st["storage_errors"], 3);
        EXPECT_EQ(node["link"]["heard_ms"], 4100);
        EXPECT_EQ(node["link"]["rssi_dbm"], -97.0);
        EXPECT_EQ(node["link"]["snr_db"], 5.5);
    }
    // Battery unknown and an estimator id this build does not know: null, not made up.
    s.battery_percent.reset();
    s.estimator_id = 1000;
    status.on_status(1, s, 5000);
    const auto st = json_of(call(http::verb::get, "/api/nodes/1"))["status"];
    EXPECT_TRUE(st["battery_percent"].is_null());
    EXPECT_TRUE(st["estimator"].is_null());
    EXPECT_EQ(st["estimator_id"], 1000);
    // No magnetometer block in the report (an older node): the magnetometer keys are null.
    EXPECT_TRUE(st.contains("mag_disturbed") && st["mag_disturbed"].is_null()) << st;
    EXPECT_TRUE(st.contains("mag_rejected_samples") && st["mag_rejected_samples"].is_null()) << st;
}

TEST_F(RouterTest, NodesShowTheMagnetometerStateOfTheLatestStatus) {
    wire::v1::StatusReport s;
    s.sample_rate_hz = 100;
    s.fix_interval_10ms = 100;
    s.mag = wire::v1::MagStatus{true, 4321};
    status.on_status(1, s, 4000);
    auto st = json_of(call(http::verb::get, "/api/nodes"))[0]["status"];
    EXPECT_EQ(st["mag_disturbed"], true) << st;
    EXPECT_EQ(st["mag_rejected_samples"], 4321);
    s.mag = wire::v1::MagStatus{false, 4400};
    status.on_status(1, s, 5000);
    st = json_of(call(http::verb::get, "/api/nodes/1"))["status"];
    EXPECT_EQ(st["mag_disturbed"], false) << st;
    EXPECT_EQ(st["mag_rejected_samples"], 4400);
}

TEST_F(RouterTest, BadRequestsGetClearErrors) {
    struct Case {
        http::verb verb;
        std::string target, body;
        http::status status;
    };
    const Case cases[] = {
        {http::verb::post, "/api/nodes/1/record", "not json", http::status::bad_request},
        {http::verb::post, "/api/nodes/1/record", R"({"action":"dance"})", http::status::bad_request},
        {http::verb::post, "/api/nodes/1/record", R"([1,2])", http::status::bad_request},
        {http::verb::post, "/api/nodes/9/record", R"({"action":"start"})", http::status::not_found},
        {http::verb::get, "/api/nodes/1/record", "", http::status::method_not_allowed},
        {http::verb::get, "/api/nodes/abc/tracks", "", http::status::bad_request},
        {http::verb::get, "/api/nodes/70000/tracks", "", http::status::bad_request},
        {http::verb::get, "/api/nodes/9/tracks", "", http::status::not_found},
        {http::verb::get, "/api/tracks/999/fixes", "", http::status::not_found},
        {http::verb::get, "/api/tracks/1/fixes?limit=0", "", http::status::bad_request},
        {http::verb::get, "/api/tracks/1/fixes?after_seq=x", "", http::status::bad_request},
        {http::verb::post, "/api/stats", "", http::status::method_not_allowed},
        {http::verb::get, "/api/nope", "", http::status::not_found},
    };
    for (const Case& c : cases) {
        const auto res = call(c.verb, c.target, c.body);
        EXPECT_EQ(res.result(), c.status) << c.target << " " << c.body;
        EXPECT_TRUE(json_of(res).contains("error")) << c.target;
    }
    EXPECT_FALSE(commands.entry(1));  // no bad request queued anything
    EXPECT_EQ(store.fix_count(), 5);  // nor touched what was stored
}

// Issue 12: a path byte that is not UTF-8 made the error JSON throw type_error.316 on the
// database thread, and a number beyond a double threw out_of_range.406 while parsing the body.
TEST_F(RouterTest, BytesThatAreNotUtf8AnswerWithValidJson) {
    for (const std::string& target : {std::string("/api/\xff"), std::string("/api/x\xc3"),
                                     std::string("/api/\xed\xa0\x80"), std::string("/api/\xf8\x88\x80\x80\x80")}) {
        HttpResponse res;
        ASSERT_NO_THROW(res = call(http::verb::get, target)) << target;
        EXPECT_EQ(res.result(), http::status::not_found);
        nlohmann::json j;
        ASSERT_NO_THROW(j = nlohmann::json::parse(res.body())) << res.body();  // parse validates UTF-8
        EXPECT_NE(j["error"].get<std::string>().find("\xEF\xBF\xBD"), std::string::npos) << "U+FFFD replaces the byte";
    }
    HttpResponse res;
    ASSERT_NO_THROW(res = call(http::verb::get, "/api/nodes/\xff/tracks"));
    EXPECT_EQ(res.result(), http::status::bad_request);
}

TEST_F(RouterTest, NumbersBeyondTheirRangeAre400) {
    for (const char* body : {R"({"command":"set_fix_interval","fix_interval_s":1e400})",
                             R"({"command":"set_fix_interval","fix_interval_s":-1e400})",
                             R"({"command":"set_fix_interval","fix_interval_s":1e308})",
                             R"({"command":"set_fix_interval","fix_interval_s":18446744073709551616})"}) {
        HttpResponse res;
        ASSERT_NO_THROW(res = call(http::verb::post, "/api/nodes/1/command", body)) << body;
        EXPECT_EQ(res.result(), http::status::bad_request) << body;
        EXPECT_TRUE(json_of(res).contains("error")) << res.body();
    }
    HttpResponse res;
    ASSERT_NO_THROW(res = call(http::verb::post, "/api/nodes/1/record", R"({"action":"start","n":1e999})"));
    EXPECT_EQ(res.result(), http::status::bad_request);
    // Invalid UTF-8 inside a JSON string is the parser's to refuse: 400, not a throw.
    ASSERT_NO_THROW(res = call(http::verb::post, "/api/nodes/1/command", "{\"command\":\"\xff\"}"));
    EXPECT_EQ(res.result(), http::status::bad_request);
    EXPECT_FALSE(commands.entry(1));
    // The router still answers what is right.
    EXPECT_EQ(call(http::verb::post, "/api/nodes/1/command", R"({"command":"set_fix_interval","fix_interval_s":2})").result(),
              http::status::accepted);
}

TEST_F(RouterTest, AnExceptionOfAHandlerIsA500) {
    ApiRouter throwing{store, commands, stats, status, []() -> nlohmann::json { throw std::runtime_error("extra stats broke"); }};
    HttpRequest req{http::verb::get, "/api/stats", 11};
    HttpResponse res;
    ASSERT_NO_THROW(res = throwing.handle(req, 0));
    EXPECT_EQ(res.result(), http::status::internal_server_error);
    EXPECT_NE(json_of(res)["error"].get<std::string>().find("extra stats broke"), std::string::npos);
    const HttpResponse e = api_error(req, http::status::internal_server_error, "bad \xff byte");
    EXPECT_EQ(e.result(), http::status::internal_server_error);
    EXPECT_NO_THROW(json_of(e));
}

}  // namespace
}  // namespace reckon::gateway
