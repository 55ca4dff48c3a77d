#pragma once
// The node's uplink scheduler, pure (no I/O, no clock: the caller passes now_s on one monotonic
// clock): it holds every fix not yet confirmed by a receipt, decides when to send which frame
// (command ack, status, position batch) inside the duty-cycle budget, remembers which fixes went
// in which frame counter, and on a receipt confirms frames and puts the fixes of missing frames
// back to be sent again (store-and-forward, docs/wire-format.md "Receipt").
#include "common/wire/duty_cycle.hpp"
#include "common/wire/lora_airtime.hpp"
#include "common/wire/v1_frame.hpp"
#include "common/wire/v1_messages.hpp"
#include "common/wire/v1_position.hpp"

#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <vector>

namespace reckon::wire::v1 {

struct UplinkSchedulerConfig {
    std::uint16_t node_id = 1;  ///< sizes the frames (its varint) for their air time
    RadioRegion region = RadioRegion::eu868;
    LoraModulation modulation;
    double fix_interval_s = 1.0;      ///< the node's fix period (the planner's batch sizing)
    double status_interval_s = 30.0;  ///< a status this often, and a probe this often while down
    std::size_t queue_limit = 100000; ///< fixes held at most (waiting + sent unconfirmed)
    std::uint32_t first_counter = 0;  ///< the uplink counter of the first frame
    /// A status counts as unanswered this long after it was handed to the radio (its time on
    /// air plus the receive window, with a margin).
    double answer_timeout_s = 5.0;
    /// Unanswered statuses in a row after which the link is down.
    int statuses_until_down = 3;
    /// Unconfirmed sent frames that call for a status (and so a receipt) at once.
    std::size_t unconfirmed_frames_for_status = 16;
};

/// One frame to put on air now: the caller seals `payload` with `counter`, `form` and the node key.
struct ScheduledFrame {
    FrameType type = FrameType::position_batch;
    std::uint32_t counter = 0;
    FrameForm form;             ///< the compact forms the receipts so far allow (position batch)
    std::vector<std::uint8_t> payload;
    double airtime_s = 0.0;     ///< booked in the budget
    std::size_t fixes = 0;      ///< position batch: fixes carried
    bool backlog = false;       ///< position batch: re-sent or stored fixes (not live)
};

/// A fix as the scheduler holds it: `id` orders fixes oldest first (across restarts too, when
/// the caller restores them with their ids) and names them to the caller's journal.
struct HeldFix {
    std::uint64_t id = 0;
    std::uint16_t track_id = 0;
    bool recording = false;
    WireFix fix;
};

class UplinkScheduler {
public:
    struct Stats {
        std::uint64_t frames_sent = 0, batches_sent = 0, backlog_batches_sent = 0, statuses_sent = 0, acks_sent = 0;
        std::uint64_t fixes_sent = 0;       ///< fixes put on air, re-sends included
        std::uint64_t fixes_confirmed = 0;  ///< fixes a receipt showed at the gateway
        std::uint64_t fixes_resent = 0;     ///< fixes put back because their frame was missing
        /// Fixes that went into the store-and-forward queue: kept while the link was down,
        /// restored after a restart, or put back to be resent.
        std::uint64_t fixes_backlogged = 0;
        std::uint64_t fixes_dropped = 0;    ///< oldest fixes given up because the queue was full
        std::uint64_t receipts = 0;
        std::uint64_t short_counter_frames = 0;  ///< batches sent with the 1-byte counter
        std::uint64_t wrapped_time_frames = 0;   ///< batches sent with the 2-byte key time
    };

    /// Throws std::invalid_argument for a zero queue limit or a non-positive interval.
    explicit UplinkScheduler(UplinkSchedulerConfig config);

    /// A new live fix. Returns the ids of fixes dropped to stay within queue_limit (the oldest
    /// held; the caller's journal forgets them too).
    std::vector<std::uint64_t> add_fix(std::uint16_t track_id, bool recording, const WireFix& fix);
    /// A fix kept from before a restart (journal): waits as backlog; ids must be unique. Returns
    /// the ids dropped to stay within queue_limit.
    std::vector<std::uint64_t> restore_fix(const HeldFix& f);
    /// The id the next add_fix gets (ids continue after the largest restored one).
    std::uint64_t next_fix_id() const noexcept { return next_id_; }

    /// An ack to send as soon as the budget allows (ahead of everything else).
    void queue_ack(const CommandAck& ack);

    /// The frame to send now, if any: always inside the budget. `status` is the node's state;
    /// the scheduler fills in queue_depth. The frame is booked (budget, counter, fixes in flight)
    /// when returned: the caller must put it on air.
    std::optional<ScheduledFrame> poll(double now_s, const StatusReport& status);

    /// Any authentic downlink (receipt or command): the link is up.
    void on_authentic_downlink();
    /// A receipt (after on_authentic_downlink): frames it shows are confirmed, frames older than
    /// its newest counter that it does not show are missing and their fixes are sent again.
    /// Returns the ids of the fixes confirmed (the caller's journal forgets them).
    std::vector<std::uint64_t> on_receipt(const Receipt& r);

    void set_fix_interval(double fix_interval_s);

    bool link_up(double now_s) const noexcept;
    /// The store-and-forward queue: fixes kept while the link was down, restored after a restart,
    /// or to be sent again because their frame was missing.
    std::size_t queue_depth() const noexcept { return backlog_.size(); }
    std::size_t fixes_pending() const noexcept { return live_.size(); }  ///< live fixes waiting for their batch
    std::size_t fixes_unconfirmed() const noexcept;  ///< sent, no receipt yet
    std::size_t fixes_held() const noexcept { return fixes_.size(); }
    std::size_t frames_unconfirmed() const noexcept { return in_flight_.size(); }
    /// The counter the next frame gets; the caller persists a value above it before sealing.
    std::uint32_t next_counter() const noexcept { return next_counter_; }
    bool counter_exhausted() const noexcept { return exhausted_; }
    double duty_used_s(double now_s) const { return budget_.used_s(now_s); }
    const DutyCycleBudget& budget() const noexcept { return budget_; }
    const Stats& stats() const noexcept { return stats_; }
    const UplinkSchedulerConfig& config() const noexcept { return config_; }

private:
    enum class Where { live, backlog, in_flight };
    struct Entry {
        HeldFix held;
        Where where = Where::live;
        std::uint32_t counter = 0;  ///< in_flight: the frame that carries it
    };
    struct Candidate {
        std::vector<std::uint64_t> ids;  ///< a run that can share a batch, oldest first (at most 64)
        bool closed = false;             ///< no later fix can join it
    };

    std::vector<std::uint64_t> enforce_limit();
    Candidate run_of(const std::vector<std::uint64_t>& order) const;
    std::optional<double> airtime_of_batch(const std::vector<std::uint64_t>& ids, std::size_t n) const;
    std::size_t batch_size(const Candidate& c, double now_s) const;
    double frame_airtime(std::size_t payload_bytes) const;
    std::optional<ScheduledFrame> book(double now_s, FrameType type, std::vector<std::uint8_t> payload,
                                       FrameForm form = {});
    FrameForm compact_form(const PositionBatch& b, bool backlog) const;
    void to_backlog(std::uint64_t id);

    UplinkSchedulerConfig config_;
    double typical_status_airtime_s_ = 0.0;  ///< a status's air time, for the planner's share of them
    DutyCycleBudget budget_;
    DutyCycleBudget status_budget_;   ///< the share of the budget statuses may take
    DutyCycleBudget backlog_budget_;  ///< the share of the budget backlog batches may take
    std::uint64_t fixes_added_ = 0, fixes_added_seen_ = 0;
    double last_fix_seen_s_ = 0.0;    ///< when poll last saw a new live fix
    BatchPlanner planner_;
    std::map<std::uint64_t, Entry> fixes_;   ///< every held fix, by id (oldest first)
    std::deque<std::uint64_t> live_;         ///< new fixes waiting, oldest first
    std::set<std::uint64_t> backlog_;        ///< re-sent or stored fixes waiting, oldest first
    std::map<std::uint32_t, std::vector<std::uint64_t>> in_flight_;  ///< sent frames not confirmed: counter -> fixes
    std::deque<CommandAck> acks_;
    std::deque<double> unanswered_statuses_;  ///< send times of statuses since the last downlink
    std::size_t unanswered_expired_ = 0;      ///< statuses since the last downlink dropped from the deque (all timed out)
    double last_status_s_ = -std::numeric_limits<double>::infinity();
    bool batch_since_status_ = false;
    bool last_batch_backlog_ = false;
    std::uint64_t next_id_ = 1;
    std::uint32_t next_counter_ = 0;
    std::optional<std::uint32_t> highest_sent_;
    // What the receipts prove the gateway holds, for the compact forms: the newest counter it
    // accepted, and per track the newest fix time it stored; and per track the newest fix time
    // ever sent (the gateway cannot hold a newer one).
    std::optional<std::uint32_t> confirmed_counter_;
    std::map<std::uint16_t, std::uint32_t> confirmed_time_;
    std::map<std::uint16_t, std::uint32_t> sent_time_;
    bool exhausted_ = false;
    Stats stats_;
    /// Air time of the first n fixes of a run, by (first id, n): a run only grows at its end
    /// between frames, so its prefixes keep their sizes; cleared when the fixes change otherwise.
    mutable std::map<std::pair<std::uint64_t, std::size_t>, std::optional<double>> airtime_cache_;
};

}  // namespace reckon::wire::v1
