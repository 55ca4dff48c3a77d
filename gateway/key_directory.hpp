#pragma once
// `reckon-gateway serve --keys DIR`: every *.json file in DIR is a node key file (keygen's
// output) the gateway trusts.

#include "common/wire/v1_verifier.hpp"

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace reckon::gateway {

/// A key directory the gateway must not start with; what() names the file, never a key.
struct KeyDirectoryError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// An entry of a key directory that was not read as a key file, and why (for a warning: a key
/// saved as node-3.json.bak or NODE-3.JSON would otherwise leave its node unknown_node, unsaid).
struct IgnoredKeyEntry {
    std::filesystem::path path;
    std::string why;  ///< "its name does not end in .json", "a directory", ...
};

/// Reads every *.json entry of `dir` as a key file: it must be a regular file (a symlink to one
/// is followed) that only its owner may read or write (wire::key_file_permission_problem) and
/// that wire::parse_key_file accepts; two files may not name the same node. Any failure throws
/// KeyDirectoryError naming the file. Entries with other names are not read; when `ignored` is
/// given they are listed there, in name order, each with the reason. An empty directory gives an
/// empty table (the caller warns). The keys' last_counter are left empty.
wire::v1::KeyTable load_key_directory(const std::filesystem::path& dir, std::vector<IgnoredKeyEntry>* ignored = nullptr);

}  // namespace reckon::gateway
