// Issue 12, the HTTP surfaces: the real reckon-gateway and reckon-node binaries attacked over
// loopback as a neighbour on the LAN would: paths that try to leave the web root, bytes that are
// not UTF-8, numbers beyond a double, bodies over the limit, more connections than allowed and
// used-up descriptors. Each test checks the answer and that the process lives on and serves the
// next request. Requests go out as raw bytes, so that nothing normalises them on the way.

#include "tests/integration/http_client.hpp"
#include "tests/integration/process.hpp"
#include "tests/support/polling.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace std::chrono_literals;
using reckon::testing::get_json;
using reckon::testing::Process;
using reckon::testing::eventually;
using reckon::testing::read_file;
using reckon::testing::run_to_completion;

const std::string kGatewayBin = RECKON_GATEWAY_BIN;
const std::string kNodeBin = RECKON_NODE_BIN;
const std::string kWebDir = RECKON_WEB_DIR;
constexpr auto kStartTimeout = 10s;

bool contains(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

// A TCP connection to 127.0.0.1:port owned by the test, closed on destruction.
class Connection {
public:
    explicit Connection(std::uint16_t port) : fd_(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0)) {
        if (fd_ < 0) throw std::runtime_error("socket() failed");
        sockaddr_in addr{};
        addr.sin_family = AF_INET;
        addr.sin_port = htons(port);
        addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
            ::close(fd_);
            throw std::runtime_error("connect to port " + std::to_string(port) + " failed");
        }
    }
    ~Connection() { ::close(fd_); }
    Connection(const Connection&) = delete;
    Connection& operator=(const Connection&) = delete;

    void send_all(const std::string& bytes) {
        std::size_t sent = 0;
        while (sent < bytes.size()) {
            const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
            if (n <= 0) return;  // the server may close early (a refused body): read what it said
            sent += static_cast<std::size_t>(n);
        }
    }

    // Everything the peer sends until it closes or `timeout` passes; `closed` tells which.
    std::string read_until_close(std::chrono::milliseconds timeout, bool* closed = nullptr) {
        std::string out;
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        if (closed) *closed = false;
        for (;;) {
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
            if (left.count() <= 0) return out;
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return out;
            char buf[16384];
            const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
            if (n <= 0) {
                if (closed) *closed = true;
                return out;
            }
            out.append(buf, static_cast<std::size_t>(n));
        }
    }

private:
    int fd_;
};

struct RawReply {
    int status = 0;  ///< 0: the connection ended without an answer
    std::string head;
    std::string body;
};

// One raw request ("Connection: close" in it), read until the server closes.
RawReply raw_exchange(std::uint16_t port, const std::string& request) {
    Connection c(port);
    c.send_all(request);
    const std::string raw = c.read_until_close(5s);
    RawReply r;
    const auto end = raw.find("\r\n\r\n");
    if (raw.rfind("HTTP/1.", 0) != 0 || end == std::string::npos) return r;
    r.status = std::atoi(raw.substr(9, 3).c_str());
    r.head = raw.substr(0, end);
    r.body = raw.substr(end + 4);
    return r;
}

std::string get_request(const std::string& target) {
    return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
}

std::string post_request(const std::string& target, const std::string& body, const std::string& extra_headers = "") {
    return "POST " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Type: application/json\r\n" +
           extra_headers + "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

// The body parses as JSON (which validates its UTF-8) and says what went wrong.
::testing::AssertionResult is_json_error(const RawReply& r) {
    try {
        const json j = json::parse(r.body);
        if (!j.is_object() || !j.contains("error")) return ::testing::AssertionFailure() << "no \"error\": " << r.body;
    } catch (const json::exception& e) {
        return ::testing::AssertionFailure() << "not JSON (" << e.what() << "): " << r.body;
    }
    return ::testing::AssertionSuccess();
}

// CPU seconds (user + system) the process has used, from /proc/<pid>/stat.
double cpu_seconds(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto close_paren = text.rfind(')');
    if (close_paren == std::string::npos) throw std::runtime_error("cannot read /proc/" + std::to_string(pid) + "/stat");
    std::istringstream fields(text.substr(close_paren + 2));
    std::string field;
    std::vector<std::string> f;
    while (fields >> field) f.push_back(field);
    // After the name: state is field 3, utime 14 and stime 15 of stat(5); f[0] is field 3.
    const double ticks = std::stod(f.at(11)) + std::stod(f.at(12));
    return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

class HttpHardeningTest : public ::testing::Test {
protected:
    void SetUp() override {
        std::string templ = (fs::temp_directory_path() / "reckon-http-XXXXXX").string();
        if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
        dir_ = templ;
        fs::create_directories(keys_dir());
        const auto r = run_to_completion({kGatewayBin, "keygen", "--node-id", "1", "--output", key_file().string()},
                                         dir_ / "keygen");
        ASSERT_TRUE(r.status.clean()) << r.err;
        secret_ = json::parse(read_file(key_file())).at("key").get<std::string>();
        // A web root of our own with a symlink that points out of it, at the node's key.
        fs::create_directories(web_dir());
        fs::copy_file(fs::path(kWebDir) / "index.html", web_dir() / "index.html");
        fs::create_symlink(key_file(), web_dir() / "leak.json");
        fs::create_directory_symlink(keys_dir(), web_dir() / "keys");
    }

    void TearDown() override {
        for (auto it = processes_.rbegin(); it != processes_.rend(); ++it) {
            const auto status = (*it)->stop();
            EXPECT_TRUE(status.clean()) << "did not shut down cleanly on SIGTERM: " << (*it)->describe();
        }
        if (HasFailure()) {
            for (const auto& p : processes_) std::cerr << p->describe() << "\n";
        }
        processes_.clear();
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }

    fs::path keys_dir() const { return dir_ / "keys"; }
    fs::path key_file() const { return keys_dir() / "node-1.json"; }
    fs::path web_dir() const { return dir_ / "web"; }

    struct Started {
        Process* process;
        std::uint16_t http;
        std::uint16_t air;
    };

    Started start_gateway(std::vector<std::string> extra = {}, std::vector<std::string> prefix = {}) {
        std::vector<std::string> argv = std::move(prefix);
        for (const std::string& a : {kGatewayBin, std::string("serve"), std::string("--http"), std::string("127.0.0.1:0"),
                                     std::string("--air"), std::string("127.0.0.1:0"), std::string("--db"),
                                     (dir_ / "gw.db").string(), std::string("--web"), web_dir().string(),
                                     std::string("--keys"), keys_dir().string()}) {
            argv.push_back(a);
        }
        argv.insert(argv.end(), extra.begin(), extra.end());
        processes_.push_back(std::make_unique<Process>(std::move(argv), dir_ / ("gateway-" + std::to_string(++started_))));
        Process& p = *processes_.back();
        const auto line = p.wait_for_line("reckon-gateway listening", kStartTimeout);
        if (!line) throw std::runtime_error("gateway did not start: " + p.describe());
        static const std::regex re(R"(http=127\.0\.0\.1:(\d+) air=127\.0\.0\.1:(\d+))");
        std::smatch m;
        if (!std::regex_search(*line, m, re)) throw std::runtime_error("unexpected readiness line '" + *line + "'");
        return {&p, static_cast<std::uint16_t>(std::stoi(m[1])), static_cast<std::uint16_t>(std::stoi(m[2]))};
    }

    Started start_node(std::uint16_t air_port, std::vector<std::string> extra = {}) {
        std::vector<std::string> argv = {kNodeBin, "run", "--air", "127.0.0.1:" + std::to_string(air_port), "--imu",
                                         "sim:square-4", "--node-id", "1", "--http", "127.0.0.1:0", "--token", "secret",
                                         "--fix-rate", "2", "--region", "none", "--log-dir", (dir_ / "node-logs").string(),
                                         "--key", key_file().string(), "--status-interval", "2"};
        argv.insert(argv.end(), extra.begin(), extra.end());
        processes_.push_back(std::make_unique<Process>(std::move(argv), dir_ / ("node-" + std::to_string(++started_))));
        Process& p = *processes_.back();
        const auto line = p.wait_for_line("reckon-node 1 listening", kStartTimeout);
        if (!line) throw std::runtime_error("node did not start: " + p.describe());
        static const std::regex re(R"(http=127\.0\.0\.1:(\d+))");
        std::smatch m;
        if (!std::regex_search(*line, m, re)) throw std::runtime_error("unexpected readiness line '" + *line + "'");
        return {&p, static_cast<std::uint16_t>(std::stoi(m[1])), air_port};
    }

    // The forms of issue 12 and their cousins: each must be refused, never answered with a file.
    std::vector<std::string> attack_targets() const {
        return {"//etc/passwd",
                "/" + key_file().string(),
                "//" + key_file().string(),
                "/../keys/node-1.json",
                "/%2e%2e/keys/node-1.json",
                "/.%2E/keys/node-1.json",
                "/%2fetc%2fpasswd",
                "/%2Fetc/passwd",
                "/..%5ckeys%5cnode-1.json",
                "/..\\keys\\node-1.json",
                "/index.html%00.js",
                "/%zz",
                "/%",
                "/leak.json",
                "/keys/node-1.json",
                "/\xff",
                "/%ff%fe"};
    }

    ::testing::AssertionResult refused_without_a_file(const RawReply& r, const std::string& target) const {
        if (r.status < 400 || r.status > 499) {
            return ::testing::AssertionFailure() << target << ": status " << r.status << "\n" << r.head << "\n" << r.body;
        }
        if (contains(r.body, secret_) || contains(r.body, "root:")) {
            return ::testing::AssertionFailure() << target << ": served a file: " << r.body;
        }
        return ::testing::AssertionSuccess();
    }

    fs::path dir_;
    std::string secret_;
    std::vector<std::unique_ptr<Process>> processes_;
    int started_ = 0;
};

// --- Static files ----------------------------------------------------------------------------

TEST_F(HttpHardeningTest, GatewayServesNoFileOutsideItsWebRoot) {
    const auto gw = start_gateway();
    ASSERT_EQ(raw_exchange(gw.http, get_request("/")).status, 200) << "the dashboard itself is served";
    for (const std::string& target : attack_targets()) {
        const RawReply r = raw_exchange(gw.http, get_request(target));
        EXPECT_TRUE(refused_without_a_file(r, target));
        EXPECT_EQ(r.status, 404) << target;
        EXPECT_TRUE(is_json_error(r)) << target;
    }
    EXPECT_FALSE(gw.process->poll()) << "the gateway must still run";
    const RawReply page = raw_exchange(gw.http, get_request("/"));
    EXPECT_EQ(page.status, 200);
    EXPECT_EQ(page.body, read_file(web_dir() / "index.html"));
}

TEST_F(HttpHardeningTest, NodeServesNoFileAndSurvivesTheSameForms) {
    const auto gw = start_gateway();
    const auto node = start_node(gw.air);
    for (const std::string& target : attack_targets()) {
        const RawReply r = raw_exchange(node.http, get_request(target));
        EXPECT_TRUE(refused_without_a_file(r, target));
        EXPECT_TRUE(is_json_error(r)) << target;
    }
    EXPECT_FALSE(node.process->poll()) << "the node must still run";
    EXPECT_EQ(get_json(node.http, "/api/status").value("node_id", 0), 1);
}

// --- No request ends a process -------------------------------------------------------------

TEST_F(HttpHardeningTest, BytesThatAreNotUtf8AndHugeNumbersDoNotEndTheGateway) {
    const auto gw = start_gateway();
    start_node(gw.air);
    // Node 1 must be known for a command body to be parsed at all.
    ASSERT_TRUE(eventually(
        [&] {
            const json nodes = get_json(gw.http, "/api/nodes");
            return nodes.is_array() && !nodes.empty();
        },
        10s))
        << "node 1 should reach the gateway";

    RawReply r = raw_exchange(gw.http, get_request("/api/\xff"));
    EXPECT_EQ(r.status, 404) << r.head;
    EXPECT_TRUE(is_json_error(r));
    r = raw_exchange(gw.http, get_request("/api/nodes/1/\xc3\x28?q=\xff"));
    EXPECT_EQ(r.status, 404) << r.head;
    EXPECT_TRUE(is_json_error(r));
    r = raw_exchange(gw.http, post_request("/api/nodes/1/command", R"({"command":"set_fix_interval","fix_interval_s":1e400})"));
    EXPECT_EQ(r.status, 400) << r.head;
    EXPECT_TRUE(is_json_error(r));
    r = raw_exchange(gw.http, post_request("/api/nodes/1/record", R"({"action":"start","x":-1e400})"));
    EXPECT_EQ(r.status, 400) << r.head;
    EXPECT_TRUE(is_json_error(r));
    r = raw_exchange(gw.http, post_request("/api/nodes/1/command", "{\"command\":\"\xff\"}"));
    EXPECT_EQ(r.status, 400) << r.head;
    EXPECT_TRUE(is_json_error(r));

    ASSERT_FALSE(gw.process->poll()) << "the gateway must survive: " << gw.process->describe();
    const json stats = get_json(gw.http, "/api/stats");
    EXPECT_TRUE(stats.contains("frames_received")) << stats.dump();
    const json nodes = get_json(gw.http, "/api/nodes");
    EXPECT_TRUE(nodes.at(0).at("command").is_null()) << "no refused body queued a command: " << nodes.dump();
}

TEST_F(HttpHardeningTest, BytesThatAreNotUtf8DoNotEndTheNode) {
    const auto gw = start_gateway();
    const auto node = start_node(gw.air);
    for (const std::string& target : {std::string("/\xff"), std::string("/api/\xff"), std::string("/api/status\xff"),
                                     std::string("/api/record/\xc3")}) {
        const RawReply r = raw_exchange(node.http, get_request(target));
        EXPECT_EQ(r.status, 404) << target << "\n" << r.head;
        EXPECT_TRUE(is_json_error(r)) << target;
    }
    const RawReply r = raw_exchange(node.http, post_request("/api/record/start", "{\"x\":1e400}", "Authorization: Bearer \xff\r\n"));
    EXPECT_EQ(r.status, 401) << r.head;
    EXPECT_TRUE(is_json_error(r));
    ASSERT_FALSE(node.process->poll()) << "the node must survive: " << node.process->describe();
    EXPECT_EQ(get_json(node.http, "/api/status").value("node_id", 0), 1);
}

TEST_F(HttpHardeningTest, MalformedRequestsGetA400AndTheServersGoOn) {
    const auto gw = start_gateway();
    const auto node = start_node(gw.air);
    for (const std::uint16_t port : {gw.http, node.http}) {
        for (const std::string& bad : {std::string("GET / HTTP/x.1\r\n\r\n"), std::string("G\x01T / HTTP/1.1\r\n\r\n"),
                                      std::string("GET / HTTP/1.1\r\nBad Header\r\n\r\n"),
                                      std::string("POST /api/x HTTP/1.1\r\nContent-Length: -4\r\n\r\n")}) {
            const RawReply r = raw_exchange(port, bad);
            EXPECT_EQ(r.status, 400) << port << ": " << bad << "\n" << r.head;
            EXPECT_TRUE(is_json_error(r)) << bad;
        }
        const RawReply big_header = raw_exchange(port, "GET / HTTP/1.1\r\nX-Big: " + std::string(9000, 'a') + "\r\n\r\n");
        EXPECT_EQ(big_header.status, 431) << big_header.head;
        EXPECT_TRUE(is_json_error(big_header));
    }
    EXPECT_FALSE(gw.process->poll());
    EXPECT_FALSE(node.process->poll());
    EXPECT_NO_THROW(get_json(gw.http, "/api/stats"));
    EXPECT_NO_THROW(get_json(node.http, "/api/status"));
}

// --- Bearer ------------------------------------------------------------------------------------

TEST_F(HttpHardeningTest, TheNodeMatchesTheBearerSchemeInAnyCase) {
    const auto gw = start_gateway();
    const auto node = start_node(gw.air);
    RawReply r = raw_exchange(node.http, post_request("/api/record/start", "", "Authorization: bearer secret\r\n"));
    ASSERT_EQ(r.status, 200) << r.head << r.body;
    EXPECT_TRUE(json::parse(r.body).value("recording", false)) << r.body;
    r = raw_exchange(node.http, post_request("/api/record/stop", "", "Authorization: BEARER secret\r\n"));
    ASSERT_EQ(r.status, 200) << r.head << r.body;
    EXPECT_FALSE(json::parse(r.body).value("recording", true)) << r.body;
    r = raw_exchange(node.http, post_request("/api/record/start", "", "Authorization: bearer SECRET\r\n"));
    EXPECT_EQ(r.status, 401) << "the token itself stays exact";
}

// --- Body size ---------------------------------------------------------------------------------

TEST_F(HttpHardeningTest, BodiesOverTheLimitAre413OnBothServers) {
    const auto gw = start_gateway();
    const auto node = start_node(gw.air);

    // The node: 16 KiB; a 20 KB body was dropped without an answer.
    RawReply r = raw_exchange(node.http, post_request("/api/record/start", std::string(20000, 'x'),
                                                  "Authorization: Bearer secret\r\n"));
    EXPECT_EQ(r.status, 413) << r.head;
    EXPECT_TRUE(is_json_error(r)) << r.body;
    EXPECT_TRUE(contains(r.head, "Connection: close")) << r.head;
    EXPECT_FALSE(get_json(node.http, "/api/status").value("recording", true)) << "a refused request must not record";

    // The gateway: 64 KiB; its answer was built from an empty request.
    r = raw_exchange(gw.http, post_request("/api/nodes/1/command", std::string(70000, ' ')));
    EXPECT_EQ(r.status, 413) << r.head;
    EXPECT_TRUE(is_json_error(r)) << r.body;
    EXPECT_TRUE(contains(r.head, "HTTP/1.1 413")) << r.head;
    EXPECT_TRUE(contains(r.head, "Content-Type: application/json")) << r.head;
    EXPECT_TRUE(contains(r.head, "Connection: close")) << r.head;
    // Declared but not sent: the answer comes from the header alone.
    r = raw_exchange(gw.http, "POST /api/x HTTP/1.1\r\nHost: a\r\nContent-Length: 100000000\r\n\r\n");
    EXPECT_EQ(r.status, 413) << r.head;

    EXPECT_FALSE(gw.process->poll());
    EXPECT_FALSE(node.process->poll());
    EXPECT_NO_THROW(get_json(gw.http, "/api/stats"));
    EXPECT_NO_THROW(get_json(node.http, "/api/status"));
}

// --- Connections -------------------------------------------------------------------------------

// Opens limit + 20 idle connections; returns those the server kept (the others it closed at once).
std::vector<std::unique_ptr<Connection>> open_idle(std::uint16_t port, int count, int* closed_by_server) {
    std::vector<std::unique_ptr<Connection>> all;
    for (int i = 0; i < count; ++i) all.push_back(std::make_unique<Connection>(port));
    std::vector<std::unique_ptr<Connection>> kept;
    *closed_by_server = 0;
    for (auto& c : all) {
        bool closed = false;
        c->read_until_close(300ms, &closed);
        if (closed) {
            ++*closed_by_server;
        } else {
            kept.push_back(std::move(c));
        }
    }
    return kept;
}

// REST answers on a fresh connection, retried while a freed slot is still being released.
std::optional<json> get_json_soon(std::uint16_t port, const std::string& target) {
    std::optional<json> out;
    eventually(
        [&] {
            try {
                out = get_json(port, target);
                return true;
            } catch (const std::exception&) {
                return false;
            }
        },
        5s, 100ms);
    return out;
}

TEST_F(HttpHardeningTest, GatewayBoundsConnectionsAndStillAnswersWhenOneCloses) {
    constexpr int kLimit = 8;
    const auto gw = start_gateway({"--max-connections", std::to_string(kLimit)});
    int refused = 0;
    auto kept = open_idle(gw.http, kLimit + 20, &refused);
    EXPECT_EQ(static_cast<int>(kept.size()), kLimit) << "the limit holds";
    EXPECT_EQ(refused, 20) << "the rest are accepted and closed at once, not left in the backlog";

    // At the limit, a REST request is refused too; once one idle connection goes, it is served.
    kept.pop_back();
    const auto stats = get_json_soon(gw.http, "/api/stats");
    ASSERT_TRUE(stats) << gw.process->describe();
    EXPECT_EQ(stats->at("connections_open").get<int>(), kLimit) << stats->dump();  // 7 idle + this request
    EXPECT_GE(stats->at("connections_refused").get<int>(), 20) << stats->dump();
    EXPECT_EQ(stats->at("accept_errors").get<int>(), 0) << stats->dump();
    kept.clear();
    EXPECT_TRUE(get_json_soon(gw.http, "/api/nodes"));
    EXPECT_FALSE(gw.process->poll());
}

TEST_F(HttpHardeningTest, NodeBoundsConnectionsAndCountsThemInItsStatus) {
    constexpr int kLimit = 4;
    const auto gw = start_gateway();
    const auto node = start_node(gw.air, {"--max-connections", std::to_string(kLimit)});
    int refused = 0;
    auto kept = open_idle(node.http, kLimit + 20, &refused);
    EXPECT_EQ(static_cast<int>(kept.size()), kLimit);
    EXPECT_EQ(refused, 20);
    kept.pop_back();
    const auto status = get_json_soon(node.http, "/api/status");
    ASSERT_TRUE(status) << node.process->describe();
    EXPECT_EQ(status->at("connections_open").get<int>(), kLimit) << status->dump();
    EXPECT_GE(status->at("connections_refused").get<int>(), 20) << status->dump();
    EXPECT_EQ(status->at("accept_errors").get<int>(), 0) << status->dump();
    EXPECT_FALSE(node.process->poll());
}

// Descriptors used up (EMFILE): the accept loop backs off instead of spinning a core, counts the
// errors, and serves again once connections close. The limit is set on the child with prlimit.
TEST_F(HttpHardeningTest, UsedUpDescriptorsDoNotSpinTheGatewayAndItRecovers) {
    if (!fs::exists("/usr/bin/prlimit")) GTEST_SKIP() << "needs /usr/bin/prlimit (util-linux)";
    const auto gw = start_gateway({"--max-connections", "100000"}, {"/usr/bin/prlimit", "--nofile=64:64", "--"});
    std::vector<std::unique_ptr<Connection>> idle;
    for (int i = 0; i < 100; ++i) idle.push_back(std::make_unique<Connection>(gw.http));  // the backlog takes them
    std::this_thread::sleep_for(500ms);  // the gateway reaches its limit

    const double cpu_before = cpu_seconds(gw.process->pid());
    std::this_thread::sleep_for(2s);
    const double cpu_used = cpu_seconds(gw.process->pid()) - cpu_before;
    EXPECT_LT(cpu_used, 0.5) << "a spinning accept loop uses a whole core (2 s in 2 s)";

    idle.clear();
    const auto stats = get_json_soon(gw.http, "/api/stats");
    ASSERT_TRUE(stats) << "REST must answer again once descriptors are free: " << gw.process->describe();
    const auto errors = stats->at("accept_errors").get<std::int64_t>();
    EXPECT_GT(errors, 0) << stats->dump();
    EXPECT_LT(errors, 200) << "one try per backoff period, not a loop: " << stats->dump();
    EXPECT_FALSE(gw.process->poll());
}

}  // namespace
