#include "gateway/key_directory.hpp"

#include "common/wire/key_file.hpp"

#include <openssl/crypto.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <map>
#include <string>
#include <system_error>
#include <vector>

namespace reckon::gateway {
namespace {

namespace fs = std::filesystem;

/// A key file is one short JSON line; anything much larger is not one.
constexpr std::size_t kMaxKeyFileBytes = 4096;

KeyDirectoryError file_error(const fs::path& file, const std::string& why) {
    return KeyDirectoryError("key file '" + file.string() + "': " + why);
}

/// The file's text, after checking (on the open descriptor, so on the very file read) that it is
/// a regular file only its owner can read or write.
std::string read_key_file(const fs::path& file) {
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) throw file_error(file, std::strerror(errno));
    struct FdCloser {
        int fd;
        ~FdCloser() { ::close(fd); }
    } closer{fd};
    struct stat st {};
    if (::fstat(fd, &st) != 0) throw file_error(file, std::strerror(errno));
    if (!S_ISREG(st.st_mode)) throw file_error(file, "not a regular file");
    if (const auto problem = wire::key_file_permission_problem(static_cast<fs::perms>(st.st_mode & 07777))) {
        throw file_error(file, *problem);
    }
    if (static_cast<std::uintmax_t>(st.st_size) > kMaxKeyFileBytes) {
        throw file_error(file, "larger than " + std::to_string(kMaxKeyFileBytes) + " bytes, not a key file");
    }
    std::string text(kMaxKeyFileBytes + 1, '\0');
    std::size_t done = 0;
    while (done < text.size()) {
        const ssize_t n = ::read(fd, text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            const int err = errno;
            OPENSSL_cleanse(text.data(), text.size());
            throw file_error(file, std::strerror(err));
        }
        if (n == 0) break;
        done += static_cast<std::size_t>(n);
    }
    if (done > kMaxKeyFileBytes) {
        OPENSSL_cleanse(text.data(), text.size());
        throw file_error(file, "larger than " + std::to_string(kMaxKeyFileBytes) + " bytes, not a key file");
    }
    text.resize(done);
    return text;
}

/// Why an entry whose name does not end in ".json" is not read.
std::string why_not_a_key_file(const fs::directory_entry& e) {
    std::error_code ec;
    if (e.is_directory(ec)) return "a directory, not a key file";
    std::string ext = e.path().extension().string();
    std::string lower = ext;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (lower == ".json") return "its name ends in '" + ext + "', and only names ending in '.json' (lower case) are read";
    return "its name does not end in '.json'";
}

}  // namespace

wire::v1::KeyTable load_key_directory(const fs::path& dir, std::vector<IgnoredKeyEntry>* ignored) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        throw KeyDirectoryError("'" + dir.string() + "' is not a directory" + (ec ? ": " + ec.message() : ""));
    }
    std::vector<fs::path> files;
    fs::directory_iterator it(dir, ec);
    if (ec) throw KeyDirectoryError("'" + dir.string() + "': " + ec.message());
    std::vector<IgnoredKeyEntry> skipped;
    for (const fs::directory_entry& e : it) {
        if (e.path().extension() == ".json") {
            files.push_back(e.path());
        } else {
            skipped.push_back({e.path(), why_not_a_key_file(e)});
        }
    }
    // Sorted, so that which of two clashing files is named first (and the order of the
    // warnings) does not depend on the file system's order.
    std::sort(files.begin(), files.end());
    std::sort(skipped.begin(), skipped.end(), [](const auto& a, const auto& b) { return a.path < b.path; });
    if (ignored != nullptr) *ignored = std::move(skipped);

    wire::v1::KeyTable table;
    std::map<std::uint16_t, fs::path> source;
    for (const fs::path& file : files) {
        std::string text = read_key_file(file);
        wire::NodeKey key;
        try {
            key = wire::parse_key_file(text);
        } catch (const wire::KeyFileError& e) {
            OPENSSL_cleanse(text.data(), text.size());
            throw file_error(file, e.what());
        }
        OPENSSL_cleanse(text.data(), text.size());
        if (const auto clash = source.find(key.node_id); clash != source.end()) {
            OPENSSL_cleanse(key.key.data(), key.key.size());
            throw KeyDirectoryError("key files '" + clash->second.string() + "' and '" + file.string() +
                                    "' are both for node " + std::to_string(key.node_id) + "; keep one");
        }
        source.emplace(key.node_id, file);
        table[key.node_id].key = key.key;
        OPENSSL_cleanse(key.key.data(), key.key.size());
    }
    return table;
}

}  // namespace reckon::gateway
