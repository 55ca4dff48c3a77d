#pragma once
// The node's small persistent counters (state dir, reckon-node-<id>.state, JSON): the uplink
// frame counter reserved ahead, the last accepted downlink counter, the last executed command
// seq and the last track id. A counter used twice would make the gateway take a fresh frame for
// a replay, so the uplink counter is written kReserveAhead frames ahead: after a crash the node
// starts above every counter it may have used, skipping at most kReserveAhead.
#include <cstdint>
#include <filesystem>
#include <optional>

namespace reckon::node {

class NodeStateFile {
public:
    static constexpr std::uint32_t kReserveAhead = 64;

    /// Opens `file` for `node_id` (a missing file is a fresh node), reserves the first counters
    /// of this run and writes the file. Throws std::runtime_error naming the file when it is
    /// damaged, belongs to another node, or cannot be written.
    NodeStateFile(std::filesystem::path file, std::uint16_t node_id);

    const std::filesystem::path& file() const noexcept { return file_; }
    /// The counter this run's first uplink frame uses: above every counter of the runs before.
    std::uint32_t first_uplink_counter() const noexcept { return first_uplink_; }
    /// To be called before a frame with `counter` is sealed: when it reaches the reservation,
    /// persists a new one kReserveAhead further. Throws std::system_error when it cannot.
    void use_uplink_counter(std::uint32_t counter);
    std::uint64_t uplink_reserved() const noexcept { return uplink_reserved_; }

    std::optional<std::uint32_t> downlink_counter() const noexcept { return downlink_counter_; }
    void set_downlink_counter(std::uint32_t c);
    std::uint32_t command_seq() const noexcept { return command_seq_; }
    /// Whether the last executed command was refused (so a repeat is acked the same way).
    bool command_refused() const noexcept { return command_refused_; }
    void set_command(std::uint32_t seq, bool refused);
    /// The track of the run before (0 for a fresh node).
    std::uint16_t track_id() const noexcept { return track_id_; }
    /// The next track id (1..65535, wrapping), persisted before it is returned.
    std::uint16_t new_track_id();

private:
    void save();
    std::filesystem::path file_;
    std::uint16_t node_id_;
    std::uint32_t first_uplink_ = 0;
    std::uint64_t uplink_reserved_ = 0;  ///< no counter at or above this has been used
    std::optional<std::uint32_t> downlink_counter_;
    std::uint32_t command_seq_ = 0;
    bool command_refused_ = false;
    std::uint16_t track_id_ = 0;
};

}  // namespace reckon::node
