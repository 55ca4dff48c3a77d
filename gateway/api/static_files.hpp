#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace reckon::gateway {

/// Maps a request target to a regular file under `root` ("/" and "dir/" are index.html), as its
/// canonical path. The path is percent-decoded first; std::nullopt for a bad escape, an escaped
/// separator or NUL (%2f, %5c, %00), a backslash or NUL, an empty, "." or ".." segment (so
/// "//etc/passwd" is no absolute path), a file whose real path (symlinks resolved) is outside the
/// real root, and anything that is not a regular file.
std::optional<std::filesystem::path> resolve_static_path(const std::filesystem::path& root, std::string_view target);

/// Content-Type for a file name by extension.
std::string_view mime_type(const std::filesystem::path& file);

}  // namespace reckon::gateway
