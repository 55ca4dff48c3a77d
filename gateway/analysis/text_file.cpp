#include "gateway/analysis/text_file.hpp"

#include <zlib.h>

#include <cerrno>
#include <algorithm>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace reckon::gateway {

namespace {

struct GzCloser {
    void operator()(gzFile f) const noexcept { gzclose(f); }
};

std::string describe_limit(std::size_t max_bytes) {
    if (max_bytes % (std::size_t{1} << 20) == 0) return std::to_string(max_bytes >> 20) + " MiB";
    return std::to_string(max_bytes) + " bytes";
}

}  // namespace

std::string read_text_file(const std::filesystem::path& file, std::size_t max_bytes) {
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec)) throw std::runtime_error(file.string() + ": is a directory");
    // zlib reads a file that is not gzip as it is ("transparent" mode), so one path serves both.
    errno = 0;
    std::unique_ptr<gzFile_s, GzCloser> in(gzopen(file.c_str(), "rb"));
    if (!in) throw std::runtime_error(file.string() + ": " + std::strerror(errno != 0 ? errno : ENOMEM));
    gzbuffer(in.get(), 256 * 1024);
    std::string text;
    constexpr std::size_t kChunk = 256 * 1024;
    // A regular file's size is the best first guess (a gzip file's text is larger still).
    const auto on_disk = std::filesystem::is_regular_file(file, ec) ? std::filesystem::file_size(file, ec) : 0;
    text.reserve(std::min<std::size_t>(ec ? 0 : on_disk, max_bytes) + kChunk);
    for (;;) {
        const std::size_t have = text.size();
        if (have > max_bytes) {
            throw std::runtime_error(file.string() + ": more than " + describe_limit(max_bytes) +
                                     " of text (the most a file may hold)");
        }
        // Grow by doubling, but never past the limit and one chunk: std::string's own growth
        // would take the buffer to twice the limit before the check above refuses the file.
        if (text.capacity() < have + kChunk) text.reserve(std::min(2 * text.capacity(), max_bytes + kChunk));
        text.resize(have + kChunk);
        const int n = gzread(in.get(), text.data() + have, static_cast<unsigned>(kChunk));
        if (n < 0) {
            int code = 0;
            const char* why = gzerror(in.get(), &code);
            throw std::runtime_error(file.string() + ": " +
                                     (code == Z_ERRNO ? std::string(std::strerror(errno)) : "corrupt gzip data (" + std::string(why) + ")"));
        }
        text.resize(have + static_cast<std::size_t>(n));
        if (n == 0) break;
    }
    if (text.size() > max_bytes) {
        throw std::runtime_error(file.string() + ": more than " + describe_limit(max_bytes) + " of text (the most a file may hold)");
    }
    return text;
}

}  // namespace reckon::gateway
