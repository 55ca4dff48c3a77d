// libFuzzer target for the config parsers (tests/fuzz/README.md): the gateway's
// parse_gateway_config and the node's parse_node_config, which load_gateway_config and
// load_node_config run on a file's text. Whatever the text (deep nesting, 1e400, bytes that are
// not UTF-8, wrong types, repeated keys), each must return a config or throw ConfigError, with a
// short message naming the source; anything else, or an abort, is a failure.
#include "common/config/config_error.hpp"
#include "common/config/json_fields.hpp"
#include "gateway/gateway_config.hpp"
#include "node/node_config.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

void require(bool ok) {
    if (!ok) std::abort();
}

constexpr std::string_view kWhere = "config file fuzz.json";

/// A refusal names the source and stays short, whatever the input's size: no hostile key or
/// value is echoed whole.
void check_message(const reckon::ConfigError& e) {
    const std::string_view what = e.what();
    require(what.substr(0, kWhere.size()) == kWhere);
    require(what.size() < 512);
}

bool no_nul(const std::string& s) { return s.find('\0') == std::string::npos; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const std::string where(kWhere);
    try {
        const reckon::gateway::GatewayConfig c = reckon::gateway::parse_gateway_config(text, where, {});
        require(c.ws_queue_limit >= 1 && c.ws_queue_limit <= 100000);
        require(no_nul(c.db.string()) && no_nul(c.web.string()) && no_nul(c.keys.string()) && no_nul(c.radio));
    } catch (const reckon::ConfigError& e) {
        check_message(e);
    } catch (...) {
        std::abort();
    }
    try {
        const reckon::node::NodeConfig c = reckon::node::parse_node_config(text, where, {});
        require(c.node_id >= 1);
        require(c.queue_limit >= 1);
        require(no_nul(c.token) && no_nul(c.key.string()) && no_nul(c.imu));
    } catch (const reckon::ConfigError& e) {
        check_message(e);
    } catch (...) {
        std::abort();
    }
    return 0;
}
