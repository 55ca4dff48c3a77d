#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace reckon::gateway {

/// An output file written beside its destination, as `<path>.partial`, and renamed over it only
/// by commit(): a failed run leaves the previous file (which may be the user's only copy) as it
/// was, never half a file. Destroyed without commit(), it removes the partial file. Every error
/// is a std::runtime_error that names the flag and the file ("--output t.csv: cannot create
/// t.csv.partial").
class PartialFile {
public:
    PartialFile(std::filesystem::path path, std::string flag);
    ~PartialFile();
    PartialFile(const PartialFile&) = delete;
    PartialFile& operator=(const PartialFile&) = delete;

    /// The open partial file, for fwrite/fprintf.
    std::FILE* file() const noexcept { return file_; }
    /// Flushes and closes the partial file (a refused write is "could not write … (disk full?)").
    /// Separate from commit() so that several outputs can all be complete before any replaces
    /// its destination.
    void close();
    /// Closes if still open, then renames over the destination.
    void commit();

private:
    std::filesystem::path path_, tmp_;
    std::string flag_;
    std::FILE* file_ = nullptr;
    bool committed_ = false;
};

/// `text` into `path` through a PartialFile.
void write_file_atomically(const std::filesystem::path& path, std::string_view text, const std::string& flag);

}  // namespace reckon::gateway
