#pragma once
// Loading the node's key file (docs/wire-format.md, "Key files") for `reckon-node run --key`.
#include "common/wire/key_file.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>

namespace reckon::node {

/// A key file is one short JSON line (as the gateway's key directory, 4096 bytes at most).
inline constexpr std::size_t kMaxNodeKeyFileBytes = 4096;

/// Reads and checks the key file: it must exist, be readable by its owner only (group and
/// others may neither read nor write it) and parse; `required_node_id` (an explicit --node-id /
/// node_id) must match the file's. Throws ConfigError naming the file and the flag, never
/// quoting the key. An empty path is refused with a message saying how to make a key.
wire::NodeKey load_node_key(const std::filesystem::path& file, std::optional<std::uint16_t> required_node_id);

}  // namespace reckon::node
