#include "gateway/analysis/text_file.hpp"

#include <zlib.h>

#include <cerrno>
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
    for (;;) {
        const std::size_t have = text.size();
        if (have > max_bytes) {
            throw std::runtime_error(file.string() + ": more than " + describe_limit(max_bytes) +
                                     " of text (the most a file may hold)");
        }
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
