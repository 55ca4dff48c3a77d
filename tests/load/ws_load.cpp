// reckon-ws-load: the WebSocket feed under load (a benchmark, never a ctest test).
//
// Starts the real reckon-gateway (or uses a running one), provisions node keys, and plays emulated
// nodes on the virtual air: sealed v1 position batches, at a steady rate of fixes per second, sent
// as the emulated SX1276 puts them on the air at TxDone. Meanwhile it holds reading WebSocket
// clients (each reads every message as soon as it comes) and non-reading ones (handshake, then
// never a read: a stalled tab). For every fix a reading client receives it records
//   stored -> client: the client's clock minus the fix's `received_ms` (the gateway's clock when it
//                     took the frame for storage), ms resolution;
//   sent -> client:   the client's clock minus the moment this tool sent the frame, us resolution
//                     (includes the air, the radio thread and the SQLite commit).
// Fixes of the warm-up are not counted. At the end it prints p50/p99/max of both, the fixes each
// reading client missed, and the gateway's /api/stats WebSocket keys.
//
//   reckon-ws-load                               # 100 fixes/s, 100 reading + 50 non-reading, 20 s
//   reckon-ws-load --readers 100 --idle 0        # the same without the stalled clients
//   reckon-ws-load --http-port 8080 --air-port 1700 --keys-dir keys/   # a gateway already running
#include "common/wire/key_file.hpp"
#include "common/wire/v1_frame.hpp"
#include "common/wire/v1_position.hpp"
#include "common/hw/sx127x/virtual_air.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/process.hpp"

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/websocket/stream.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;
namespace v1 = reckon::wire::v1;
using tcp = asio::ip::tcp;
using namespace std::chrono_literals;

std::int64_t steady_us() {
    return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}
std::int64_t system_us() {
    return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
}

struct Options {
    int readers = 100;
    int idle = 50;
    double rate_per_s = 100.0;
    int nodes = 10;
    int fixes_per_frame = 1;
    double warmup_s = 3.0;
    double seconds = 20.0;
    std::string gateway_bin = RECKON_GATEWAY_BIN;
    std::string web_dir = RECKON_WEB_DIR;
    std::vector<std::string> gateway_args;  ///< extra flags for the gateway this tool starts
    int http_port = 0;                      ///< with air_port and keys_dir: a gateway already running
    int air_port = 0;
    std::string keys_dir;
    bool timeline = false;  ///< also print p50/p99/max per second of sending
};

/// One sample: what a reading client measured for one fix.
struct Sample {
    std::uint32_t fix_index;
    double stored_to_client_ms;
    double sent_to_client_ms;
};

/// The shared state of the clients; touched only by the client io thread, except `sent_us`
/// (written by the sender before the frame goes out, read when the fix comes back).
struct Run {
    explicit Run(std::size_t total_fixes) : sent_us(total_fixes) {}
    std::vector<std::atomic<std::int64_t>> sent_us;
    std::atomic<std::uint32_t> first_measured{0};
    std::atomic<std::uint32_t> end_measured{0};  ///< 0 until the measuring window is known
    std::vector<Sample> samples;
    std::size_t handshakes = 0;
    std::size_t failures = 0;
    std::size_t closed_by_gateway = 0;
    std::map<std::string, int> close_reasons;
};

double number_after(const std::string& text, const char* key) {
    const auto at = text.find(key);
    if (at == std::string::npos) return std::nan("");
    return std::strtod(text.c_str() + at + std::char_traits<char>::length(key), nullptr);
}

/// One WebSocket client of the feed; `reading` false: it completes the handshake and then never
/// reads, so its receive window fills and the gateway's writes to it stall.
class Client : public std::enable_shared_from_this<Client> {
public:
    Client(asio::io_context& io, Run& run, bool reading) : ws_(io), run_(run), reading_(reading) {}

    void start(std::uint16_t port) {
        beast::get_lowest_layer(ws_).expires_after(10s);
        beast::get_lowest_layer(ws_).async_connect(
            tcp::endpoint(asio::ip::make_address("127.0.0.1"), port), [self = shared_from_this(), port](beast::error_code ec) {
                if (ec) return self->fail("connect", ec);
                self->ws_.async_handshake("127.0.0.1:" + std::to_string(port), "/ws",
                                          [self](beast::error_code hec) { self->on_handshake(hec); });
            });
    }
    void close() {
        closing_ = true;
        beast::error_code ec;
        beast::get_lowest_layer(ws_).socket().close(ec);
    }
    std::size_t received() const { return received_; }
    bool reading() const { return reading_; }
    bool open() const { return open_; }

private:
    void on_handshake(beast::error_code ec) {
        if (ec) return fail("handshake", ec);
        beast::get_lowest_layer(ws_).expires_never();
        ++run_.handshakes;
        open_ = true;
        if (reading_) read_next();
    }
    void read_next() {
        ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
            if (ec) {
                self->open_ = false;
                if (self->closing_) return;  // closed by us at the end
                ++self->run_.closed_by_gateway;
                ++self->run_.close_reasons[ec.message()];
                return;
            }
            self->on_message();
            self->read_next();
        });
    }
    void on_message() {
        const std::int64_t now_steady = steady_us();
        const std::int64_t now_system = system_us();
        const std::string text = beast::buffers_to_string(buffer_.data());
        buffer_.consume(buffer_.size());
        const double x_m = number_after(text, "\"x\":");
        const double received_ms = number_after(text, "\"received_ms\":");
        if (!std::isfinite(x_m) || !std::isfinite(received_ms)) return;
        const auto index = static_cast<std::uint32_t>(std::lround(x_m * 100.0));
        if (index >= run_.sent_us.size()) return;
        ++received_;
        const std::uint32_t end = run_.end_measured.load();
        if (index < run_.first_measured.load() || (end != 0 && index >= end)) return;
        const std::int64_t sent = run_.sent_us[index].load(std::memory_order_acquire);
        run_.samples.push_back({index, static_cast<double>(now_system) / 1000.0 - received_ms,
                                static_cast<double>(now_steady - sent) / 1000.0});
    }
    void fail(const char* stage, beast::error_code ec) {
        ++run_.failures;
        ++run_.close_reasons[std::string(stage) + ": " + ec.message()];
    }

    websocket::stream<beast::tcp_stream> ws_;
    beast::flat_buffer buffer_;
    Run& run_;
    bool reading_;
    bool open_ = false;
    bool closing_ = false;
    std::size_t received_ = 0;
};

/// The nodes this tool plays: ids and keys.
std::map<std::uint16_t, reckon::wire::AesKey> make_keys(const fs::path& dir, int nodes) {
    fs::create_directories(dir);
    std::random_device rd;
    std::map<std::uint16_t, reckon::wire::AesKey> keys;
    for (int n = 1; n <= nodes; ++n) {
        reckon::wire::NodeKey k;
        k.node_id = static_cast<std::uint16_t>(n);
        for (auto& b : k.key) b = static_cast<std::uint8_t>(rd());
        const fs::path file = dir / ("node-" + std::to_string(n) + ".json");
        std::ofstream(file) << reckon::wire::format_key_file(k);
        fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
        keys[k.node_id] = k.key;
    }
    return keys;
}

std::map<std::uint16_t, reckon::wire::AesKey> read_keys(const fs::path& dir) {
    std::map<std::uint16_t, reckon::wire::AesKey> keys;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() != ".json") continue;
        std::ifstream in(e.path());
        std::stringstream text;
        text << in.rdbuf();
        const auto k = reckon::wire::parse_key_file(text.str());
        keys[k.node_id] = k.key;
    }
    return keys;
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    const auto i = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size()))) - 1;
    return v[std::min(i, v.size() - 1)];
}

std::string vm_rss(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("VmRSS:", 0) == 0) return line.substr(6);
    }
    return "?";
}

/// CPU time (user + system) the process has used so far, in seconds; NaN when unknown.
double cpu_seconds(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto close = text.rfind(')');  // the command name may hold spaces
    if (close == std::string::npos) return std::nan("");
    std::istringstream fields(text.substr(close + 2));
    std::string f;
    double utime = 0, stime = 0;
    for (int i = 3; i <= 15 && fields >> f; ++i) {
        if (i == 14) utime = std::stod(f);
        if (i == 15) stime = std::stod(f);
    }
    return (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

int run(const Options& o) {
    std::optional<fs::path> tmp;
    std::unique_ptr<reckon::testing::Process> gateway;
    std::map<std::uint16_t, reckon::wire::AesKey> keys;
    std::uint16_t http_port = static_cast<std::uint16_t>(o.http_port);
    std::uint16_t air_port = static_cast<std::uint16_t>(o.air_port);
    if (o.http_port == 0) {
        std::string templ = (fs::temp_directory_path() / "reckon-ws-load-XXXXXX").string();
        if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + templ);
        tmp = templ;
        keys = make_keys(*tmp / "keys", o.nodes);
        std::vector<std::string> argv = {o.gateway_bin, "serve", "--http", "127.0.0.1:0", "--air", "127.0.0.1:0",
                                         "--db", (*tmp / "gw.db").string(), "--web", o.web_dir,
                                         "--keys", (*tmp / "keys").string()};
        // Room for every client of the run, on a gateway that bounds them (issue 12 on).
        const auto help = reckon::testing::run_to_completion({o.gateway_bin, "serve", "--help"}, *tmp / "help");
        if (help.out.find("--max-ws-clients") != std::string::npos) {
            argv.insert(argv.end(), {"--max-ws-clients", std::to_string(o.readers + o.idle)});
        }
        argv.insert(argv.end(), o.gateway_args.begin(), o.gateway_args.end());
        gateway = std::make_unique<reckon::testing::Process>(argv, *tmp / "gateway");
        const auto line = gateway->wait_for_line("reckon-gateway listening", 10s);
        if (!line) throw std::runtime_error("the gateway did not start:\n" + gateway->describe());
        std::smatch m;
        if (!std::regex_search(*line, m, std::regex("http=[^ ]*:([0-9]+) air=[^ ]*:([0-9]+)"))) {
            throw std::runtime_error("cannot read the ports from: " + *line);
        }
        http_port = static_cast<std::uint16_t>(std::stoi(m[1]));
        air_port = static_cast<std::uint16_t>(std::stoi(m[2]));
    } else {
        keys = read_keys(o.keys_dir);
        if (keys.empty()) throw std::runtime_error("--keys-dir " + o.keys_dir + " holds no key file");
    }
    std::vector<std::pair<std::uint16_t, reckon::wire::AesKey>> nodes(keys.begin(), keys.end());
    if (static_cast<int>(nodes.size()) > o.nodes) nodes.resize(static_cast<std::size_t>(o.nodes));

    const double total_s = o.warmup_s + o.seconds;
    const auto total_fixes = static_cast<std::size_t>(std::ceil(total_s * o.rate_per_s));
    Run state(total_fixes);
    state.first_measured = static_cast<std::uint32_t>(std::lround(o.warmup_s * o.rate_per_s));

    asio::io_context io;
    auto work = asio::make_work_guard(io);
    std::thread io_thread([&] { io.run(); });
    std::vector<std::shared_ptr<Client>> clients;
    asio::post(io, [&] {
        for (int i = 0; i < o.readers + o.idle; ++i) {
            clients.push_back(std::make_shared<Client>(io, state, i < o.readers));
            clients.back()->start(http_port);
        }
    });
    // Every client connected before the first fix goes out.
    const auto connect_deadline = std::chrono::steady_clock::now() + 20s;
    for (;;) {
        std::promise<std::size_t> p;
        auto f = p.get_future();
        asio::post(io, [&] { p.set_value(state.handshakes + state.failures); });
        const std::size_t done = f.get();
        if (done >= static_cast<std::size_t>(o.readers + o.idle)) break;
        if (std::chrono::steady_clock::now() > connect_deadline) break;
        std::this_thread::sleep_for(20ms);
    }
    std::cout << "clients: " << o.readers << " reading, " << o.idle << " non-reading; gateway http 127.0.0.1:"
              << http_port << " air " << air_port << "\n";

    // The emulated nodes: frames as an SX1276 puts them on the virtual air when TX is done.
    reckon::hw::VirtualAir air(0);
    air.add_peer(air_port);
    std::map<std::uint16_t, std::uint32_t> counters;
    const int per_frame = std::max(1, o.fixes_per_frame);
    const auto frame_period = std::chrono::duration<double>(per_frame / o.rate_per_s);
    const auto start = std::chrono::steady_clock::now();
    std::size_t frames = 0;
    double cpu_at_measure = std::nan("");
    double self_cpu_at_measure = std::nan("");
    std::optional<std::chrono::steady_clock::time_point> measure_start;
    for (std::size_t first = 0; first < total_fixes; first += static_cast<std::size_t>(per_frame), ++frames) {
        std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                  frame_period * static_cast<double>(frames)));
        if (!measure_start && first >= state.first_measured) {
            measure_start = std::chrono::steady_clock::now();
            if (gateway) cpu_at_measure = cpu_seconds(gateway->pid());
            self_cpu_at_measure = cpu_seconds(::getpid());
        }
        const auto& [node_id, key] = nodes[frames % nodes.size()];
        v1::PositionBatch b;
        b.track_id = 1;
        for (std::size_t i = first; i < std::min(total_fixes, first + static_cast<std::size_t>(per_frame)); ++i) {
            // The fix's index rides in x (1 cm = 1 index), its time is its index in 10 ms ticks.
            b.fixes.push_back({static_cast<std::uint32_t>(i + 1), static_cast<std::int32_t>(i), 0, 0, 0, false});
        }
        reckon::hw::AirFrame f;
        f.frequency_hz = 868100000;
        f.spreading_factor = 7;
        f.bandwidth_hz = 125000;
        f.coding_rate_denominator = 5;
        f.sync_word = 0x12;
        f.crc_on = true;
        f.airtime_ns = 40'000'000;
        f.payload = v1::seal_frame(v1::FrameType::position_batch, node_id, ++counters[node_id],
                                   v1::encode_position_batch(b), key);
        const std::int64_t now = steady_us();
        for (std::size_t i = first; i < std::min(total_fixes, first + static_cast<std::size_t>(per_frame)); ++i) {
            state.sent_us[i].store(now, std::memory_order_release);
        }
        air.send(f);
        while (air.receive(0ns)) {
        }
    }
    state.end_measured = static_cast<std::uint32_t>(total_fixes);
    const double measured_s =
        measure_start ? std::chrono::duration<double>(std::chrono::steady_clock::now() - *measure_start).count() : 0.0;
    const double gateway_cpu = gateway ? (cpu_seconds(gateway->pid()) - cpu_at_measure) / measured_s : std::nan("");
    const double self_cpu = (cpu_seconds(::getpid()) - self_cpu_at_measure) / measured_s;
    const double sent_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::this_thread::sleep_for(2s);  // the last fixes reach the clients

    nlohmann::json stats;
    try {
        stats = reckon::testing::get_json(http_port, "/api/stats");
    } catch (const std::exception& e) {
        std::cerr << "reckon-ws-load: /api/stats: " << e.what() << "\n";
    }
    std::promise<void> closed;
    std::vector<Sample> samples;
    std::vector<std::size_t> per_reader;  // messages each reading client received, warm-up included
    std::size_t readers_open = 0;
    std::size_t idle_open = 0;
    asio::post(io, [&] {
        for (const auto& c : clients) {
            if (c->reading()) per_reader.push_back(c->received());
            if (c->open()) ++(c->reading() ? readers_open : idle_open);
            c->close();
        }
        samples = state.samples;
        closed.set_value();
    });
    closed.get_future().get();
    work.reset();
    io.stop();
    io_thread.join();

    const std::size_t measured = total_fixes - state.first_measured;
    std::vector<double> stored_ms, sent_ms;
    for (const Sample& s : samples) {
        stored_ms.push_back(s.stored_to_client_ms);
        sent_ms.push_back(s.sent_to_client_ms);
    }
    const std::size_t expected = measured * static_cast<std::size_t>(o.readers);
    std::printf("sent %zu fixes in %zu frames from %zu nodes in %.1f s (%.1f fixes/s); measured the last %zu\n",
                total_fixes, frames, nodes.size(), sent_s, static_cast<double>(total_fixes) / sent_s, measured);
    std::printf("received %zu of %zu (%.2f %%) by the reading clients; still open at the end: %zu/%d reading, %zu/%d non-reading\n",
                samples.size(), expected, expected ? 100.0 * static_cast<double>(samples.size()) / static_cast<double>(expected) : 0.0,
                readers_open, o.readers, idle_open, o.idle);
    std::printf("stored -> client ms: p50 %.1f  p99 %.1f  max %.1f\n", percentile(stored_ms, 50), percentile(stored_ms, 99),
                percentile(stored_ms, 100));
    std::printf("sent   -> client ms: p50 %.1f  p99 %.1f  max %.1f\n", percentile(sent_ms, 50), percentile(sent_ms, 99),
                percentile(sent_ms, 100));
    if (o.timeline) {
        std::map<std::size_t, std::vector<double>> by_second;
        for (const Sample& s : samples) {
            by_second[static_cast<std::size_t>(static_cast<double>(s.fix_index) / o.rate_per_s)].push_back(s.stored_to_client_ms);
        }
        for (const auto& [second, v] : by_second) {
            std::printf("  second %3zu: stored -> client p50 %6.1f  p99 %6.1f  max %6.1f ms\n", second, percentile(v, 50),
                        percentile(v, 99), percentile(v, 100));
        }
    }
    if (!per_reader.empty()) {
        std::sort(per_reader.begin(), per_reader.end());
        std::printf("messages per reading client (of %zu sent): min %zu, max %zu\n", total_fixes, per_reader.front(),
                    per_reader.back());
    }
    if (!state.close_reasons.empty()) {
        std::printf("client failures/closes:");
        for (const auto& [why, n] : state.close_reasons) std::printf(" [%s] x%d", why.c_str(), n);
        std::printf("\n");
    }
    if (stats.is_object()) {
        nlohmann::json ws = nlohmann::json::object();
        for (const auto& [k, v] : stats.items()) {
            if (k.rfind("ws_", 0) == 0 && k != "ws_client_queues") ws[k] = v;
        }
        ws["fixes_stored"] = stats.value("fixes_stored", nlohmann::json(nullptr));
        std::printf("gateway /api/stats: %s\n", ws.dump().c_str());
    }
    std::printf("CPU while measured (share of one core): gateway %.1f %%, this tool %.1f %%\n", 100.0 * gateway_cpu,
                100.0 * self_cpu);
    if (gateway) {
        std::printf("gateway RSS:%s\n", vm_rss(gateway->pid()).c_str());
        const auto status = gateway->stop();
        if (!status.clean()) std::cerr << "reckon-ws-load: the gateway did not stop cleanly: " << gateway->describe() << "\n";
        std::error_code ec;
        fs::remove_all(*tmp, ec);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app("reckon-ws-load: latency of the gateway's WebSocket feed under load (a benchmark)");
    app.add_option("--readers", o.readers, "WebSocket clients that read every message (default 100)");
    app.add_option("--idle", o.idle, "WebSocket clients that never read (default 50)");
    app.add_option("--rate", o.rate_per_s, "fixes per second (default 100)");
    app.add_option("--nodes", o.nodes, "emulated nodes sending in turn (default 10)");
    app.add_option("--fixes-per-frame", o.fixes_per_frame, "fixes in each position batch (default 1)");
    app.add_option("--warmup", o.warmup_s, "seconds sent before measuring (default 3)");
    app.add_option("--seconds", o.seconds, "seconds measured (default 20)");
    app.add_option("--gateway", o.gateway_bin, "the reckon-gateway binary to start");
    app.add_option("--web", o.web_dir, "the dashboard directory for the gateway started");
    app.add_option("--gateway-arg", o.gateway_args, "an extra flag for the gateway started (repeat)")->allow_extra_args(false);
    app.add_option("--http-port", o.http_port, "use the gateway running on 127.0.0.1:PORT (with --air-port, --keys-dir)");
    app.add_option("--air-port", o.air_port, "its virtual-air UDP port");
    app.add_option("--keys-dir", o.keys_dir, "the key files it trusts (the nodes played are theirs)");
    app.add_flag("--timeline", o.timeline, "also print the latency per second of sending");
    CLI11_PARSE(app, argc, argv);
    if (o.http_port != 0 && (o.air_port == 0 || o.keys_dir.empty())) {
        std::cerr << "reckon-ws-load: --http-port needs --air-port and --keys-dir\n";
        return 2;
    }
    if (o.readers < 1 || o.idle < 0 || o.rate_per_s <= 0 || o.nodes < 1 || o.seconds <= 0 || o.warmup_s < 0) {
        std::cerr << "reckon-ws-load: --readers >= 1, --idle >= 0, --rate > 0, --nodes >= 1, --seconds > 0\n";
        return 2;
    }
    try {
        return run(o);
    } catch (const std::exception& e) {
        std::cerr << "reckon-ws-load: " << e.what() << "\n";
        return 1;
    }
}
