#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace reckon::gateway {

/// The largest file read whole: a 1000 Hz recording of an hour is about 300 MB of CSV.
inline constexpr std::size_t kMaxTextFileBytes = std::size_t{512} << 20;

/// The whole file as text, gzip-compressed files (`.csv.gz`, recognised by their magic bytes,
/// whatever the name) decompressed. Throws std::runtime_error naming the file and the reason:
/// the OS's, a corrupt gzip stream, or more than `max_bytes` of text (a device such as /dev/zero
/// or a runaway file would otherwise grow memory until the process is killed).
std::string read_text_file(const std::filesystem::path& file, std::size_t max_bytes = kMaxTextFileBytes);

}  // namespace reckon::gateway
