#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <system_error>
#include <vector>

namespace reckon::hw {

/// One received LoRa packet with the radio's link figures.
struct LoraPacket {
    std::vector<std::uint8_t> bytes;
    double rssi_dbm = 0.0;   ///< packet RSSI [dBm]
    double snr_db = 0.0;     ///< packet SNR [dB]
    bool crc_error = false;  ///< the payload CRC failed (the bytes are what was received)
};

/// What the link layer needs from a LoRa radio, whatever the chip: send one packet and wait
/// for it to leave, listen, take what was heard. Blocking calls: a LoraLink runs them on its
/// own thread.
class LoraTransceiver {
public:
    virtual ~LoraTransceiver() = default;
    /// Sends `payload` (1..255 bytes) and returns when it is on air (TxDone) or failed.
    virtual std::error_code transmit(std::span<const std::uint8_t> payload) = 0;
    /// Enters continuous receive.
    virtual std::error_code start_receive() = 0;
    /// Waits up to `timeout` for a packet (in receive mode); `out` is empty on timeout.
    virtual std::error_code receive(std::chrono::nanoseconds timeout, std::optional<LoraPacket>& out) = 0;
    /// Leaves receive (standby), so the radio hears nothing until the next start_receive().
    virtual std::error_code standby() = 0;
    virtual std::string describe() const = 0;
};

}  // namespace reckon::hw
