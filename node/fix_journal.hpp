#pragma once
// The store-and-forward queue on disk (state dir, reckon-node-<id>.journal): every fix the
// uplink scheduler holds is appended as a record, every fix it lets go (confirmed by a receipt,
// or dropped as the oldest of a full queue) as a settle record; replaying the file gives the
// fixes still to be delivered, so they are sent after a restart. When settled records outnumber
// the live ones the file is rewritten with the live fixes only (atomically: written beside, then
// renamed over), so it stays within about twice the queue. A record torn by a crash fails its
// checksum and is cut off at the next open. The file is locked: one node process per journal.
#include "common/wire/uplink_scheduler.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <vector>

namespace reckon::node {

class FixJournal {
public:
    /// Opens (or creates) and replays the journal. Throws std::runtime_error naming the file
    /// when it is not a journal, is locked by another process, or cannot be read or written.
    explicit FixJournal(std::filesystem::path file);
    ~FixJournal();
    FixJournal(const FixJournal&) = delete;
    FixJournal& operator=(const FixJournal&) = delete;

    const std::filesystem::path& file() const noexcept { return file_; }
    /// The fixes not settled, oldest (smallest id) first.
    std::vector<wire::v1::HeldFix> held() const;
    std::size_t live() const noexcept { return live_.size(); }
    /// Records a fix. Throws std::system_error naming the file on a write error.
    void append(const wire::v1::HeldFix& f);
    /// Records that these fixes need no delivery any more (unknown ids are ignored).
    void settle(std::span<const std::uint64_t> ids);
    /// Puts what was written on the disk (fdatasync); the node calls it about once a second.
    void sync();

    std::uint64_t file_bytes() const noexcept { return file_bytes_; }
    std::uint64_t compactions() const noexcept { return compactions_; }
    std::uint64_t torn_bytes_dropped() const noexcept { return torn_bytes_; }

private:
    void open_for_append();
    void write_all(const std::vector<std::uint8_t>& bytes);
    void maybe_compact();

    std::filesystem::path file_;
    int fd_ = -1;
    std::map<std::uint64_t, wire::v1::HeldFix> live_;
    std::uint64_t records_ = 0;  ///< records in the file (fix and settle)
    std::uint64_t file_bytes_ = 0;
    std::uint64_t compactions_ = 0;
    std::uint64_t torn_bytes_ = 0;
};

}  // namespace reckon::node
