#pragma once
// A temporary directory and node key files for the node tests.
#include "common/wire/key_file.hpp"
#include "tests/support/temp_dir.hpp"

#include <filesystem>
#include <fstream>
#include <string>

namespace reckon::node::testing {

using reckon::testing::TempDir;

inline wire::AesKey test_key(std::uint8_t seed = 1) {
    wire::AesKey k{};
    for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(seed * 17 + i);
    return k;
}

/// Writes a key file (as keygen does) with the given permission bits.
inline std::filesystem::path write_key_file(const std::filesystem::path& file, std::uint16_t node_id,
                                            std::filesystem::perms mode = std::filesystem::perms::owner_read |
                                                                          std::filesystem::perms::owner_write,
                                            std::uint8_t seed = 1) {
    std::ofstream(file) << wire::format_key_file({node_id, test_key(seed)});
    std::filesystem::permissions(file, mode, std::filesystem::perm_options::replace);
    return file;
}

}  // namespace reckon::node::testing
