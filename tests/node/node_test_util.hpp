#pragma once
// A temporary directory and node key files for the node tests.
#include "common/wire/key_file.hpp"

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace reckon::node::testing {

/// A fresh directory under the system temp dir, removed with everything in it.
class TempDir {
public:
    explicit TempDir(const std::string& prefix) {
        std::random_device rd;
        path_ = std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(rd()) + std::to_string(rd()));
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

private:
    std::filesystem::path path_;
};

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
