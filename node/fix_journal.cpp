#include "node/fix_journal.hpp"

#include "node/durable_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <sys/file.h>
#include <system_error>
#include <unistd.h>

namespace reckon::node {
namespace {

constexpr char kMagic[8] = {'R', 'K', 'J', 'R', 'N', 'L', '0', '1'};
constexpr std::uint8_t kFixRecord = 1, kSettleRecord = 2;
constexpr std::size_t kFixRecordSize = 1 + 8 + 2 + 1 + 4 + 12 + 1 + 4;
constexpr std::size_t kSettleRecordSize = 1 + 8 + 4 + 4;
// Rewrite when settled records exceed the live ones by this much (so a small queue is not
// rewritten at every receipt).
constexpr std::uint64_t kCompactSlack = 1024;

// FNV-1a, 32 bit: detects a torn or corrupted record (not an adversary: the file is ours).
std::uint32_t checksum(const std::uint8_t* p, std::size_t n) {
    std::uint32_t h = 2166136261u;
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 16777619u;
    return h;
}

void put(std::vector<std::uint8_t>& out, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

std::uint64_t get(const std::uint8_t* p, int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= std::uint64_t{p[i]} << (8 * i);
    return v;
}

void seal(std::vector<std::uint8_t>& out, std::size_t record_start) {
    put(out, checksum(out.data() + record_start, out.size() - record_start), 4);
}

void encode_fix_record(std::vector<std::uint8_t>& out, const wire::v1::HeldFix& f) {
    const std::size_t start = out.size();
    out.push_back(kFixRecord);
    put(out, f.id, 8);
    put(out, f.track_id, 2);
    out.push_back(static_cast<std::uint8_t>((f.recording ? 1 : 0) | (f.fix.stationary ? 2 : 0)));
    put(out, f.fix.t_10ms, 4);
    for (std::int32_t v : {f.fix.x_cm, f.fix.y_cm, f.fix.z_cm}) put(out, static_cast<std::uint32_t>(v), 4);
    out.push_back(f.fix.heading);
    seal(out, start);
}

void encode_settle(std::vector<std::uint8_t>& out, std::uint64_t first, std::uint32_t count) {
    const std::size_t start = out.size();
    out.push_back(kSettleRecord);
    put(out, first, 8);
    put(out, count, 4);
    seal(out, start);
}

}  // namespace

FixJournal::FixJournal(std::filesystem::path file) : file_(std::move(file)) {
    const std::string where = "fix journal " + file_.string();
    std::error_code ec;
    std::filesystem::create_directories(file_.parent_path().empty() ? "." : file_.parent_path(), ec);
    std::vector<std::uint8_t> bytes;
    if (std::filesystem::exists(file_, ec)) {
        std::ifstream in(file_, std::ios::binary);
        if (!in) throw std::runtime_error(where + ": cannot be read");
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    std::size_t good = 0;
    if (!bytes.empty()) {
        if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
            throw std::runtime_error(where + " is not a reckon-node fix journal; move it away");
        }
        std::size_t at = sizeof kMagic;
        for (;;) {
            const std::uint8_t* p = bytes.data() + at;
            const std::size_t left = bytes.size() - at;
            if (left >= kFixRecordSize && p[0] == kFixRecord &&
                checksum(p, kFixRecordSize - 4) == get(p + kFixRecordSize - 4, 4)) {
                wire::v1::HeldFix f;
                f.id = get(p + 1, 8);
                f.track_id = static_cast<std::uint16_t>(get(p + 9, 2));
                f.recording = (p[11] & 1) != 0;
                f.fix.stationary = (p[11] & 2) != 0;
                f.fix.t_10ms = static_cast<std::uint32_t>(get(p + 12, 4));
                f.fix.x_cm = static_cast<std::int32_t>(static_cast<std::uint32_t>(get(p + 16, 4)));
                f.fix.y_cm = static_cast<std::int32_t>(static_cast<std::uint32_t>(get(p + 20, 4)));
                f.fix.z_cm = static_cast<std::int32_t>(static_cast<std::uint32_t>(get(p + 24, 4)));
                f.fix.heading = p[28];
                live_[f.id] = f;
                at += kFixRecordSize;
            } else if (left >= kSettleRecordSize && p[0] == kSettleRecord &&
                       checksum(p, kSettleRecordSize - 4) == get(p + kSettleRecordSize - 4, 4)) {
                const std::uint64_t first = get(p + 1, 8), count = get(p + 9, 4);
                live_.erase(live_.lower_bound(first), live_.lower_bound(first + count));
                at += kSettleRecordSize;
            } else {
                break;  // the end, or a record torn by a crash: everything after it is cut off
            }
            ++records_;
        }
        good = at;
        torn_bytes_ = bytes.size() - good;
    }
    try {
        open_for_append();
        if (bytes.empty()) {
            write_all(std::vector<std::uint8_t>(std::begin(kMagic), std::end(kMagic)));
            sync_directory(file_.parent_path());
        } else if (torn_bytes_ > 0) {
            if (::ftruncate(fd_, static_cast<off_t>(good)) != 0) throw std::system_error(errno, std::generic_category(), "cannot truncate");
        }
        file_bytes_ = bytes.empty() ? sizeof kMagic : good;
    } catch (const std::exception& e) {
        throw std::runtime_error(where + ": " + e.what());
    }
}

FixJournal::~FixJournal() {
    if (fd_ >= 0) {
        ::fdatasync(fd_);
        ::close(fd_);
    }
}

void FixJournal::open_for_append() {
    const int fd = ::open(file_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
    if (fd < 0) throw std::system_error(errno, std::generic_category(), "cannot open " + file_.string());
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int saved = errno;
        ::close(fd);
        if (saved == EWOULDBLOCK) {
            throw std::runtime_error("locked by another reckon-node process (one state dir per node process)");
        }
        throw std::system_error(saved, std::generic_category(), "cannot lock " + file_.string());
    }
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
}

void FixJournal::write_all(const std::vector<std::uint8_t>& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw std::system_error(errno, std::generic_category(), "cannot write " + file_.string());
        done += static_cast<std::size_t>(n);
    }
    file_bytes_ += bytes.size();
}

std::vector<wire::v1::HeldFix> FixJournal::held() const {
    std::vector<wire::v1::HeldFix> out;
    out.reserve(live_.size());
    for (const auto& [id, f] : live_) out.push_back(f);
    return out;
}

void FixJournal::append(const wire::v1::HeldFix& f) {
    std::vector<std::uint8_t> rec;
    encode_fix_record(rec, f);
    write_all(rec);
    live_[f.id] = f;
    ++records_;
}

void FixJournal::settle(std::span<const std::uint64_t> ids) {
    std::vector<std::uint64_t> sorted;
    for (std::uint64_t id : ids) {
        if (live_.erase(id)) sorted.push_back(id);
    }
    if (sorted.empty()) return;
    std::sort(sorted.begin(), sorted.end());
    // Runs of consecutive ids become one record: a receipt usually settles whole batches.
    std::vector<std::uint8_t> rec;
    for (std::size_t i = 0; i < sorted.size();) {
        std::size_t j = i + 1;
        while (j < sorted.size() && sorted[j] == sorted[j - 1] + 1 && j - i < 0xFFFFFFFFu) ++j;
        encode_settle(rec, sorted[i], static_cast<std::uint32_t>(j - i));
        ++records_;
        i = j;
    }
    write_all(rec);
    maybe_compact();
}

void FixJournal::sync() {
    if (fd_ >= 0 && ::fdatasync(fd_) != 0) throw std::system_error(errno, std::generic_category(), "cannot sync " + file_.string());
}

void FixJournal::maybe_compact() {
    if (records_ <= 2 * live_.size() + kCompactSlack) return;
    std::vector<std::uint8_t> bytes(std::begin(kMagic), std::end(kMagic));
    for (const auto& [id, f] : live_) encode_fix_record(bytes, f);
    replace_file_durably(file_, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    // The old descriptor (and its lock) points at the replaced file: reopen the new one.
    open_for_append();
    records_ = live_.size();
    file_bytes_ = bytes.size();
    ++compactions_;
}

}  // namespace reckon::node
