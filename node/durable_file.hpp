#pragma once
// Small helpers for files that must survive a crash: a whole-file replace that is atomic (write a
// temporary beside it, fsync, rename over, fsync the directory), so a reader sees either the old
// or the new content, never a torn one.
#include <filesystem>
#include <string_view>

namespace reckon::node {

/// Replaces `file` by `content` atomically and durably. Throws std::system_error naming the file.
void replace_file_durably(const std::filesystem::path& file, std::string_view content);

/// fsync of a directory, so that a rename or a new file in it survives a power cut.
void sync_directory(const std::filesystem::path& dir);

}  // namespace reckon::node
