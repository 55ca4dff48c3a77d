#pragma once

#include "common/wire/v1_verifier.hpp"
#include "gateway/command_book.hpp"
#include "gateway/ingest_stats.hpp"
#include "gateway/node_status.hpp"
#include "gateway/receipt_window.hpp"
#include "gateway/store/store.hpp"

#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace reckon::gateway {

/// What the radio said about a received packet (NaN: not known).
struct RadioMeta {
    double rssi_dbm = std::numeric_limits<double>::quiet_NaN();
    double snr_db = std::numeric_limits<double>::quiet_NaN();
};

/// What became of one received frame.
struct IngestResult {
    bool accepted = false;
    std::uint16_t node_id = 0;  ///< the frame's node id; 0 when it did not parse
    wire::v1::FrameType type = wire::v1::FrameType::position_batch;
    std::vector<StoredFix> stored;  ///< the fixes that were new and are now in the database
    /// The sealed frame to send back in the node's receive window, and its type (command or
    /// receipt).
    std::optional<std::vector<std::uint8_t>> downlink;
    wire::v1::FrameType downlink_type = wire::v1::FrameType::receipt;
    std::optional<wire::v1::RejectReason> reason;  ///< set when rejected
    std::string rejected;        ///< why, for the log: the reason name and the decoder's error
    bool duplicate_frame = false;  ///< a replay of a frame accepted shortly before
    std::string downlink_error;    ///< why no downlink could be sealed (the database), if so
};

/// From air bytes to stored fixes: verify (wire v1), persist the node's counter, act on the
/// payload, count, and pick the downlink to answer with (contract: a waiting command, else a
/// receipt for a status or an ack, else nothing). Runs on the database thread (the Store is not
/// shared between threads).
class Ingest {
public:
    /// `keys`: the trusted node keys; their last accepted counters are read from `store` here.
    /// `first_contact`: how often per node a first frame may be searched beyond the counter's
    /// first round (wire::v1::FirstContactLimiter).
    Ingest(Store& store, CommandBook& commands, IngestStats& stats, NodeStatusBook& status,
           wire::v1::KeyTable keys, wire::v1::FirstContactLimiter::Params first_contact = {});

    /// Throws StoreError when the database cannot be written; the frame then counts as never
    /// received by the verifier (its counter is not taken), so a retransmission is accepted.
    /// `now_ms` also paces the first-contact searches.
    IngestResult on_frame(std::span<const std::uint8_t> frame, std::int64_t now_ms, const RadioMeta& meta = {});

    const wire::v1::KeyTable& keys() const { return keys_; }
    /// How many accepted frames per node are remembered to tell a duplicate from a replay.
    static constexpr std::size_t kRecentFrames = 32;

private:
    struct NodeMemory {
        ReceiptWindow window;
        std::deque<std::vector<std::uint8_t>> recent;  ///< newest last, at most kRecentFrames
    };

    /// Writes the accepted frame (counter first, in the same transaction as its fixes) and acts
    /// on its payload.
    void act(const wire::v1::Verdict& v, std::int64_t now_ms, IngestResult& r);
    std::optional<std::vector<std::uint8_t>> pick_downlink(const wire::v1::Verdict& v, wire::v1::FrameType& type);

    Store& store_;
    CommandBook& commands_;
    IngestStats& stats_;
    NodeStatusBook& status_;
    wire::v1::KeyTable keys_;
    wire::v1::FirstContactLimiter first_contact_;
    std::map<std::uint16_t, NodeMemory> memory_;
};

}  // namespace reckon::gateway
