// libFuzzer target for node key files (tests/fuzz/README.md): wire::parse_key_file, and the two
// loaders that read it from disk, the gateway's load_key_directory and the node's load_node_key.
// Any text must give a valid key (node 1..65535, not all zero, that formats and parses back to
// itself) or the loader's documented error (KeyFileError, KeyDirectoryError, ConfigError) whose
// message never quotes the key; the three must agree on every input.
#include "common/config/config_error.hpp"
#include "common/wire/key_file.hpp"
#include "gateway/key_directory.hpp"
#include "node/node_key.hpp"

#include <nlohmann/json.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>

namespace {

namespace fs = std::filesystem;
using reckon::wire::NodeKey;

void require(bool ok) {
    if (!ok) std::abort();
}

/// The value of the "key" field when the text is a JSON object with a key-shaped one (32 hex
/// digits) that appears nowhere else in the text: what no error message may contain. (A text
/// that repeats it, say as a field name, may see that name quoted.)
std::optional<std::string> key_text(std::string_view text) {
    const auto j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("key") || !j["key"].is_string()) return std::nullopt;
    std::string key = j["key"].get<std::string>();
    if (!reckon::wire::key_from_hex(key)) return std::nullopt;
    const auto first = text.find(key);
    if (first == std::string_view::npos || text.find(key, first + 1) != std::string_view::npos) return std::nullopt;
    return key;
}

void check_message(std::string_view what, const std::optional<std::string>& key) {
    require(what.size() < 1024);
    if (key) require(what.find(*key) == std::string_view::npos);
}

/// A directory of our own holding one key file, removed at exit.
struct KeyDir {
    KeyDir() {
        char templ[] = "/tmp/reckon-key-fuzz-XXXXXX";
        require(::mkdtemp(templ) != nullptr);
        dir = templ;
        file = dir / "node.json";
    }
    ~KeyDir() {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
    fs::path dir, file;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static KeyDir disk;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const auto key = key_text(text);

    std::optional<NodeKey> parsed;
    try {
        parsed = reckon::wire::parse_key_file(text);
        require(parsed->node_id >= 1);
        require(std::any_of(parsed->key.begin(), parsed->key.end(), [](std::uint8_t b) { return b != 0; }));
        const NodeKey again = reckon::wire::parse_key_file(reckon::wire::format_key_file(*parsed));
        require(again.node_id == parsed->node_id && again.key == parsed->key);
    } catch (const reckon::wire::KeyFileError& e) {
        check_message(e.what(), key);
    } catch (...) {
        std::abort();
    }

    // The same text as a file, owner-only, through both loaders: for the first input and then
    // every 16th, since a file round trip costs a thousand parses (a crash found on one input
    // replays as a first input, so it reaches this part too).
    static std::size_t calls = 0;
    if (calls++ % 16 != 0) return 0;
    {
        std::ofstream out(disk.file, std::ios::binary | std::ios::trunc);
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
    }
    require(::chmod(disk.file.c_str(), 0600) == 0);
    const bool fits = size <= reckon::node::kMaxNodeKeyFileBytes;
    try {
        const auto table = reckon::gateway::load_key_directory(disk.dir);
        require(parsed && fits && table.size() == 1 && table.begin()->first == parsed->node_id &&
                table.begin()->second.key == parsed->key);
    } catch (const reckon::gateway::KeyDirectoryError& e) {
        require(!parsed || !fits);
        check_message(e.what(), key);
    } catch (...) {
        std::abort();
    }
    try {
        const NodeKey k = reckon::node::load_node_key(disk.file, std::nullopt);
        require(parsed && fits && k.node_id == parsed->node_id && k.key == parsed->key);
    } catch (const reckon::ConfigError& e) {
        require(!parsed || !fits);
        check_message(e.what(), key);
    } catch (...) {
        std::abort();
    }
    return 0;
}
