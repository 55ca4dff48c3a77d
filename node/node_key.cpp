#include "node/node_key.hpp"

#include "common/config/config_error.hpp"

#include <openssl/crypto.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>

namespace reckon::node {

wire::NodeKey load_node_key(const std::filesystem::path& file, std::optional<std::uint16_t> required_node_id) {
    if (file.empty()) {
        throw ConfigError("reckon-node run needs the node's key: --key FILE (config: key); make one with "
                          "`reckon-gateway keygen --node-id N --output FILE` and give the gateway its directory (--keys)");
    }
    const std::string where = "--key " + file.string() + " (key)";
    std::error_code ec;
    const auto st = std::filesystem::status(file, ec);
    if (ec || !std::filesystem::exists(st)) {
        throw ConfigError(where + ": cannot be read: " + (ec ? ec.message() : std::string("no such file")));
    }
    if (!std::filesystem::is_regular_file(st)) throw ConfigError(where + ": not a regular file");
    if (const auto problem = wire::key_file_permission_problem(st.permissions())) throw ConfigError(where + ": " + *problem);
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ConfigError(where + ": cannot be read: " + std::strerror(errno));
    // A key file is one short JSON line; reading one byte more than allowed tells a larger one.
    std::string text(kMaxNodeKeyFileBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    if (in.bad()) {
        OPENSSL_cleanse(text.data(), text.size());
        throw ConfigError(where + ": cannot be read");
    }
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got > kMaxNodeKeyFileBytes) {
        OPENSSL_cleanse(text.data(), text.size());
        throw ConfigError(where + ": larger than " + std::to_string(kMaxNodeKeyFileBytes) + " bytes, not a key file");
    }
    wire::NodeKey k;
    try {
        k = wire::parse_key_file(std::string_view(text.data(), got));
    } catch (const wire::KeyFileError& e) {
        OPENSSL_cleanse(text.data(), text.size());
        throw ConfigError(where + ": " + e.what());  // the parser's messages never quote the key
    }
    OPENSSL_cleanse(text.data(), text.size());
    if (required_node_id && *required_node_id != k.node_id) {
        throw ConfigError("--node-id " + std::to_string(*required_node_id) + " (node_id) does not match " + where +
                          ", which is the key of node " + std::to_string(k.node_id) + ": leave --node-id out or use that node's key");
    }
    return k;
}

}  // namespace reckon::node
