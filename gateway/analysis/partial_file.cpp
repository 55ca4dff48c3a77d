#include "gateway/analysis/partial_file.hpp"

#include <stdexcept>
#include <system_error>

namespace reckon::gateway {

PartialFile::PartialFile(std::filesystem::path path, std::string flag)
    : path_(std::move(path)), tmp_(path_.string() + ".partial"), flag_(std::move(flag)) {
    file_ = std::fopen(tmp_.c_str(), "wb");
    if (!file_) throw std::runtime_error(flag_ + " " + path_.string() + ": cannot create " + tmp_.string());
}

PartialFile::~PartialFile() {
    if (file_) std::fclose(file_);
    if (!committed_) {
        std::error_code ec;
        std::filesystem::remove(tmp_, ec);
    }
}

void PartialFile::close() {
    if (!file_) return;
    const bool flushed = std::fflush(file_) == 0 && !std::ferror(file_);
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!flushed || !closed) {
        throw std::runtime_error(flag_ + " " + path_.string() + ": could not write " + tmp_.string() + " (disk full?)");
    }
}

void PartialFile::commit() {
    close();
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw std::runtime_error(flag_ + " " + path_.string() + ": cannot replace it: " + ec.message());
    committed_ = true;
}

void write_file_atomically(const std::filesystem::path& path, std::string_view text, const std::string& flag) {
    PartialFile out(path, flag);
    if (!text.empty() && std::fwrite(text.data(), 1, text.size(), out.file()) != text.size()) {
        throw std::runtime_error(flag + " " + path.string() + ": could not write (disk full?)");
    }
    out.commit();
}

}  // namespace reckon::gateway
