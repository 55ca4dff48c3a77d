// libFuzzer target for the gateway's HTTP surface (issue 12). The input is a raw HTTP request,
// parsed by Beast's request_parser with the server's own body limit and then routed as
// HttpSession does: /api/* through ApiRouter::handle over a real Store (a SQLite file in a temp
// dir, one node with a track of fixes), anything else through resolve_static_path over a temp web
// root that holds a symlink pointing out of it. Aborts if anything throws out, if an answer's
// status is outside 200..599 or its body is not valid JSON (which includes valid UTF-8), or if a
// static path resolves outside the root or to anything but a regular file.
#include "tests/fuzz/fuzz_http_request.hpp"
#include "gateway/api/http_session.hpp"
#include "gateway/api/router.hpp"
#include "gateway/api/static_files.hpp"
#include "gateway/command_book.hpp"
#include "gateway/ingest_stats.hpp"
#include "gateway/node_status.hpp"
#include "gateway/store/store.hpp"

#include <boost/asio/buffer.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;
namespace http = boost::beast::http;
using namespace reckon::gateway;

void require(bool ok) {
    if (!ok) std::abort();
}

fs::path make_temp_dir() {
    std::string templ = (fs::temp_directory_path() / "reckon-fuzz-gw-XXXXXX").string();
    require(::mkdtemp(templ.data()) != nullptr);
    return templ;
}

// Everything the router and the static files need, made once per process.
struct World {
    fs::path dir = make_temp_dir();
    fs::path web = dir / "web";
    fs::path real_web;
    Store store{dir / "fuzz.db"};
    CommandBook commands{store};
    IngestStats stats;
    NodeStatusBook status;
    ApiRouter router{store, commands, stats, status, [] { return nlohmann::json{{"ws_clients", 0}}; }};

    World() {
        for (std::uint32_t seq = 0; seq < 5; ++seq) {
            reckon::Fix f;
            f.node_id = 1;
            f.track_id = 1;
            f.seq = seq;
            f.t_s = seq;
            f.pos_m = {0.5 * seq, 1.0, 0.0};
            store.append(f, 1000 + seq);
        }
        fs::create_directories(web / "js");
        fs::create_directories(dir / "keys");
        std::ofstream(web / "index.html") << "<html>";
        std::ofstream(web / "app.js") << "1";
        std::ofstream(web / "js" / "index.html") << "js";
        std::ofstream(dir / "keys" / "node-1.json") << R"({"key":"00"})";
        fs::create_symlink(dir / "keys" / "node-1.json", web / "leak.json");
        fs::create_directory_symlink(dir / "keys", web / "keys");
        real_web = fs::canonical(web);
    }
    ~World() {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
};

World& world() {
    static World w;
    return w;
}

void check_api_answer(const HttpResponse& res) {
    const unsigned status = res.result_int();
    require(status >= 200 && status <= 599);
    require(nlohmann::json::accept(res.body()));
}

void check_static(const HttpRequest& req) {
    World& w = world();
    const auto file = resolve_static_path(w.web, req.target());
    if (!file) return;
    const auto [root_end, file_end] = std::mismatch(w.real_web.begin(), w.real_web.end(), file->begin(), file->end());
    require(root_end == w.real_web.end());
    std::error_code ec;
    require(fs::is_regular_file(*file, ec));
    require(fs::canonical(*file, ec) == *file);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    World& w = world();
    const auto parsed = reckon::fuzz::parse_http_request(data, size, HttpSession::kBodyLimitBytes);
    if (!parsed) return 0;  // the server answers 4xx without routing it
    const HttpRequest& req = *parsed;
    const std::string_view target = req.target();
    try {
        if (target.substr(0, 5) == "/api/") {
            check_api_answer(w.router.handle(req, 5000));
            check_api_answer(api_error(req, http::status::internal_server_error, std::string(target)));
        } else {
            check_static(req);
        }
    } catch (...) {
        std::abort();  // nothing may escape a request's handling
    }
    return 0;
}
