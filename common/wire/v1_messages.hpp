#pragma once
// The v1 payloads other than positions: the node's status, a downlink command and the node's
// acknowledgement of it (docs/wire-format.md).
#include "common/wire/wire_error.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <system_error>
#include <vector>

namespace reckon::wire::v1 {

/// The magnetometer's state in a status report (issue 15): present when the node's estimator uses
/// the magnetometer (common/fusion/mag_rejection.hpp defines both figures).
struct MagStatus {
    bool disturbed = false;                ///< the newest magnetometer reading was rejected
    std::uint32_t rejected_samples = 0;    ///< readings rejected since the node started (saturates)
    bool operator==(const MagStatus&) const = default;
};

struct StatusReport {
    std::optional<std::uint8_t> battery_percent;  ///< 0..100; empty when the node cannot measure it
    bool recording = false;
    std::uint16_t track_id = 0;          ///< current (or last) track
    std::uint32_t sample_rate_hz = 0;    ///< IMU output rate
    std::uint32_t fix_interval_10ms = 0; ///< time between fixes
    std::uint32_t estimator_id = 0;      ///< index into the estimator registry, as the command uses
    std::uint32_t queue_depth = 0;       ///< fixes waiting to be sent (store-and-forward)
    std::uint32_t imu_errors = 0;        ///< failed IMU reads since start
    std::uint32_t radio_errors = 0;      ///< failed transmissions since start
    std::uint32_t storage_errors = 0;    ///< failed log/queue writes since start
    /// Empty: the node reports no magnetometer state (no magnetometer in its estimator, or a node
    /// older than the field); the frame is then byte for byte the original layout.
    std::optional<MagStatus> mag;
    bool operator==(const StatusReport&) const = default;
};

enum class CommandCode : std::uint8_t {
    start_recording = 1,
    stop_recording = 2,
    set_fix_interval = 3,  ///< argument: interval in 10 ms ticks, >= 1
    set_estimator = 4,     ///< argument: estimator id
};

struct NodeCommand {
    std::uint32_t seq = 1;  ///< 1, 2, ... per node; the node carries out each number once
    CommandCode code = CommandCode::start_recording;
    std::uint32_t argument = 0;  ///< set_fix_interval / set_estimator only; 0 for the others
    bool operator==(const NodeCommand&) const = default;
};

enum class AckResult : std::uint8_t {
    done = 0,
    refused = 1,  ///< understood but not possible (unknown estimator, recording already on, ...)
};

struct CommandAck {
    std::uint32_t seq = 1;
    AckResult result = AckResult::done;
    bool operator==(const CommandAck&) const = default;
};

/// The gateway's answer to a status frame or a command ack (and the node's only evidence that its
/// position batches arrive): the newest uplink counter it accepted from the node and which of the
/// 32 counters before it it accepted too. The node re-sends the fixes of every frame a receipt
/// shows missing (store-and-forward), so a receipt is what makes delivery complete.
struct Receipt {
    std::uint16_t newest_counter_low = 0;  ///< low 16 bits of the newest accepted uplink counter
    std::uint32_t earlier = 0;             ///< bit i: counter newest - 1 - i was accepted (i = 0..31)
    bool operator==(const Receipt&) const = default;

    /// Whether the receipt shows `counter` accepted, given the full newest counter it names.
    bool shows(std::uint32_t newest_counter, std::uint32_t counter) const noexcept;
};

/// The full counter a receipt's `newest_counter_low` names: the largest value <= `highest_sent`
/// (the node's newest uplink counter) with those low bits; std::nullopt if there is none.
std::optional<std::uint32_t> receipt_newest_counter(std::uint32_t highest_sent, std::uint16_t low) noexcept;

std::vector<std::uint8_t> encode_status(const StatusReport& s);
std::error_code decode_status(std::span<const std::uint8_t> payload, StatusReport& out);

/// Throws std::invalid_argument for seq 0, an argument on a command without one, or interval 0.
std::vector<std::uint8_t> encode_command(const NodeCommand& c);
std::error_code decode_command(std::span<const std::uint8_t> payload, NodeCommand& out);

std::vector<std::uint8_t> encode_ack(const CommandAck& a);
std::error_code decode_ack(std::span<const std::uint8_t> payload, CommandAck& out);

/// 6 bytes: the counter's low bits, u16 LE, then the bitmap, u32 LE.
std::vector<std::uint8_t> encode_receipt(const Receipt& r);
std::error_code decode_receipt(std::span<const std::uint8_t> payload, Receipt& out);

}  // namespace reckon::wire::v1
