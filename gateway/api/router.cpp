#include "gateway/api/router.hpp"

#include "gateway/api/json_views.hpp"

#include "common/fusion/estimator_registry.hpp"
#include "common/fusion/estimator_wire_id.hpp"

#include <boost/beast/http/field.hpp>
#include <boost/beast/http/verb.hpp>

#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace reckon::gateway {
namespace http = boost::beast::http;

namespace {

HttpResponse json_response(const HttpRequest& req, http::status status, const nlohmann::json& body) {
    HttpResponse res{status, req.version()};
    res.set(http::field::content_type, "application/json");
    res.set(http::field::cache_control, "no-store");
    res.keep_alive(req.keep_alive());
    // A request's path or a stored name may hold bytes that are not UTF-8: replace them (U+FFFD)
    // rather than throw, so no input can make an answer fail to build.
    res.body() = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    res.prepare_payload();
    return res;
}

HttpResponse error(const HttpRequest& req, http::status status, const std::string& message) {
    return json_response(req, status, {{"error", message}});
}

}  // namespace

HttpResponse api_error(const HttpRequest& req, http::status status, const std::string& message) {
    return error(req, status, message);
}

namespace {

std::vector<std::string_view> split_path(std::string_view path) {
    std::vector<std::string_view> parts;
    while (!path.empty()) {
        const auto slash = path.find('/');
        const std::string_view part = path.substr(0, slash);
        if (!part.empty()) parts.push_back(part);
        if (slash == std::string_view::npos) break;
        path.remove_prefix(slash + 1);
    }
    return parts;
}

std::optional<std::int64_t> parse_id(std::string_view s) {
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc{} || end != s.data() + s.size() || v < 0) return std::nullopt;
    return v;
}

// Value of `key` in a query string, or nullopt.
std::optional<std::string_view> query_param(std::string_view query, std::string_view key) {
    while (!query.empty()) {
        const auto amp = query.find('&');
        const std::string_view pair = query.substr(0, amp);
        const auto eq = pair.find('=');
        if (pair.substr(0, eq) == key) return eq == std::string_view::npos ? std::string_view{} : pair.substr(eq + 1);
        if (amp == std::string_view::npos) break;
        query.remove_prefix(amp + 1);
    }
    return std::nullopt;
}

}  // namespace

HttpResponse ApiRouter::handle(const HttpRequest& req, std::int64_t now_ms) {
    const std::string_view target = req.target();
    const auto qmark = target.find('?');
    const std::string_view path = target.substr(0, qmark);
    const std::string_view query = qmark == std::string_view::npos ? std::string_view{} : target.substr(qmark + 1);
    const auto parts = split_path(path);  // parts[0] == "api"
    const bool get = req.method() == http::verb::get;

    try {
        if (parts.size() == 2 && parts[1] == "stats") {
            if (!get) return error(req, http::status::method_not_allowed, "use GET");
            using wire::v1::RejectReason;
            const std::int64_t fixes = store_.fix_count();
            const std::uint64_t bytes = stats_.payload_bytes.load();
            nlohmann::json j = {
                {"frames_received", stats_.frames_received.load()},
                {"frames_rejected", stats_.frames_rejected.load()},
                {"rejected_by_reason",
                 {{"mic", stats_.rejected(RejectReason::mic)},
                  {"replay", stats_.rejected(RejectReason::replay)},
                  {"unknown_node", stats_.rejected(RejectReason::unknown_node)},
                  {"malformed", stats_.rejected(RejectReason::malformed)}}},
                {"duplicate_frames", stats_.duplicate_frames.load()},
                {"fixes_stored", fixes},
                {"duplicates", stats_.duplicates.load()},
                {"payload_bytes", bytes},
                // Every byte received (rejected frames, statuses and acks too) per fix kept:
                // what one stored position costs on air.
                {"bytes_per_fix", fixes > 0 ? nlohmann::json(static_cast<double>(bytes) / static_cast<double>(fixes))
                                            : nlohmann::json(nullptr)},
                {"downlinks_sent", stats_.downlinks_sent.load()}};
            if (extra_stats_) j.update(extra_stats_());
            return json_response(req, http::status::ok, j);
        }
        if (parts.size() == 2 && parts[1] == "nodes") {
            if (!get) return error(req, http::status::method_not_allowed, "use GET");
            nlohmann::json list = nlohmann::json::array();
            for (const NodeRow& n : store_.nodes()) {
                const auto id = static_cast<std::uint16_t>(n.id);
                list.push_back(to_json(n, commands_.entry(id), status_.find(id)));
            }
            return json_response(req, http::status::ok, list);
        }
        if (parts.size() >= 3 && parts[1] == "nodes") {
            const auto id = parse_id(parts[2]);
            if (!id || *id < 1 || *id > 65535) return error(req, http::status::bad_request, "node id must be 1..65535");
            const auto node = store_.node(*id);
            if (!node) return error(req, http::status::not_found, "no node " + std::to_string(*id));
            const auto node_id = static_cast<std::uint16_t>(*id);
            if (parts.size() == 3) {
                if (!get) return error(req, http::status::method_not_allowed, "use GET");
                return json_response(req, http::status::ok,
                                     to_json(*node, commands_.entry(node_id), status_.find(node_id)));
            }
            if (parts.size() == 4 && parts[3] == "tracks") {
                if (!get) return error(req, http::status::method_not_allowed, "use GET");
                nlohmann::json list = nlohmann::json::array();
                for (const TrackRow& t : store_.tracks_of_node(*id)) list.push_back(to_json(t));
                return json_response(req, http::status::ok, list);
            }
            if (parts.size() == 4 && parts[3] == "record") {
                if (req.method() != http::verb::post) return error(req, http::status::method_not_allowed, "use POST");
                nlohmann::json body;
                try {
                    body = nlohmann::json::parse(req.body());
                } catch (const nlohmann::json::exception&) {  // a syntax error, or a number out of range
                    return error(req, http::status::bad_request, "body must be JSON: {\"action\":\"start\"|\"stop\"}");
                }
                const auto action = body.is_object() && body.contains("action") && body["action"].is_string()
                                        ? body["action"].get<std::string>()
                                        : std::string();
                if (action != "start" && action != "stop") {
                    return error(req, http::status::bad_request, "\"action\" must be \"start\" or \"stop\"");
                }
                const auto& e = commands_.issue(
                    node_id,
                    action == "start" ? wire::v1::CommandCode::start_recording : wire::v1::CommandCode::stop_recording,
                    0, now_ms);
                nlohmann::json j = to_json(e);
                j["node_id"] = node_id;
                return json_response(req, http::status::accepted, j);
            }
            if (parts.size() == 4 && parts[3] == "command") {
                if (req.method() != http::verb::post) return error(req, http::status::method_not_allowed, "use POST");
                return command(req, node_id, now_ms);
            }
        }
        if (parts.size() == 4 && parts[1] == "tracks" && parts[3] == "fixes") {
            if (!get) return error(req, http::status::method_not_allowed, "use GET");
            const auto id = parse_id(parts[2]);
            if (!id) return error(req, http::status::bad_request, "track id must be a number");
            if (!store_.track(*id)) return error(req, http::status::not_found, "no track " + std::to_string(*id));
            std::int64_t after = -1, limit = 100000;
            if (const auto a = query_param(query, "after_seq")) {
                const auto v = parse_id(*a);
                if (!v) return error(req, http::status::bad_request, "after_seq must be a number");
                after = *v;
            }
            if (const auto l = query_param(query, "limit")) {
                const auto v = parse_id(*l);
                if (!v || *v < 1) return error(req, http::status::bad_request, "limit must be a positive number");
                limit = std::min<std::int64_t>(*v, 100000);
            }
            nlohmann::json list = nlohmann::json::array();
            for (const StoredFix& f : store_.fixes_of_track(*id, after, limit)) list.push_back(to_json(f));
            return json_response(req, http::status::ok, list);
        }
    } catch (const StoreError& e) {
        return error(req, http::status::service_unavailable, std::string("database: ") + e.what());
    } catch (const std::exception& e) {
        // A request must never end the database thread: whatever a handler did not foresee is
        // that request's failure alone.
        return error(req, http::status::internal_server_error, std::string("internal error: ") + e.what());
    }
    return error(req, http::status::not_found, "no such endpoint: " + std::string(path));
}

// POST /api/nodes/{id}/command: {"command": NAME, ...}, NAME one of start_recording,
// stop_recording, set_fix_interval (with "fix_interval_s") and set_estimator (with "estimator",
// a registry name). Strict: an unknown field is an error, so a misspelt argument is never
// silently dropped.
HttpResponse ApiRouter::command(const HttpRequest& req, std::uint16_t node_id, std::int64_t now_ms) {
    constexpr const char* kUsage =
        "body must be a JSON object: {\"command\": \"start_recording\" | \"stop_recording\" | "
        "\"set_fix_interval\" (with \"fix_interval_s\": seconds) | \"set_estimator\" (with \"estimator\": name)}";
    constexpr double kMaxIntervalS = 3600.0;
    nlohmann::json body;
    try {
        body = nlohmann::json::parse(req.body());
    } catch (const nlohmann::json::exception&) {
        // Not only parse_error: a number beyond a double (1e400) throws out_of_range.
        return error(req, http::status::bad_request, kUsage);
    }
    if (!body.is_object() || !body.contains("command") || !body["command"].is_string()) {
        return error(req, http::status::bad_request, kUsage);
    }
    const std::string name = body["command"].get<std::string>();
    using wire::v1::CommandCode;
    CommandCode code = CommandCode::start_recording;
    const char* argument_key = nullptr;
    if (name == "start_recording") {
        code = CommandCode::start_recording;
    } else if (name == "stop_recording") {
        code = CommandCode::stop_recording;
    } else if (name == "set_fix_interval") {
        code = CommandCode::set_fix_interval;
        argument_key = "fix_interval_s";
    } else if (name == "set_estimator") {
        code = CommandCode::set_estimator;
        argument_key = "estimator";
    } else {
        return error(req, http::status::bad_request, "unknown command '" + name + "'; " + kUsage);
    }
    for (const auto& [key, value] : body.items()) {
        if (key != "command" && (argument_key == nullptr || key != argument_key)) {
            return error(req, http::status::bad_request, "unknown field '" + key + "' for command '" + name + "'");
        }
    }
    std::uint32_t argument = 0;
    if (code == CommandCode::set_fix_interval) {
        const auto it = body.find("fix_interval_s");
        const double s = it != body.end() && it->is_number() ? it->get<double>() : std::nan("");
        // The wire carries 10 ms ticks, at least one.
        if (!std::isfinite(s) || s < 0.01 || s > kMaxIntervalS) {
            return error(req, http::status::bad_request,
                         "set_fix_interval needs \"fix_interval_s\": a number of seconds from 0.01 to 3600");
        }
        argument = static_cast<std::uint32_t>(std::llround(s * 100.0));
    } else if (code == CommandCode::set_estimator) {
        const auto it = body.find("estimator");
        if (it == body.end() || !it->is_string()) {
            return error(req, http::status::bad_request, "set_estimator needs \"estimator\": a name");
        }
        const std::string wanted = it->get<std::string>();
        const auto id = estimator_wire_id(wanted);
        if (!id || !find_estimator(wanted)) {
            std::string known;
            for (const EstimatorInfo& e : estimator_registry()) known += (known.empty() ? "" : ", ") + std::string(e.name);
            return error(req, http::status::bad_request, "unknown estimator '" + wanted + "'; known: " + known);
        }
        argument = *id;
    }
    const auto& e = commands_.issue(node_id, code, argument, now_ms);
    nlohmann::json j = to_json(e);
    j["node_id"] = node_id;
    return json_response(req, http::status::accepted, j);
}

}  // namespace reckon::gateway
