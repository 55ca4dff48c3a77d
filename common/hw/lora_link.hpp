#pragma once

#include "common/hw/lora_transceiver.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace reckon::hw {

/// Runs a LoraTransceiver on a thread of its own, so that the seconds a packet can spend on air
/// (1.3 s at SF12) never stall whoever produces the frames (the node's sampling loop, the
/// gateway's network thread).
///
/// - `class_a`: the node. The radio sleeps in standby and opens a receive window of
///   `rx_window` after each transmission (LoRaWAN class A): the gateway answers in it.
/// - `always_listening`: the gateway. The radio stays in receive and leaves it only to send.
///
/// Frames wait in a bounded queue; when it is full the oldest is dropped and counted (the link
/// is slower than the frames: the caller's scheduler should batch, see issue 6).
class LoraLink {
public:
    enum class Mode { class_a, always_listening };
    /// Called on the link's thread for every packet heard (CRC errors included, flagged).
    using OnPacket = std::function<void(LoraPacket)>;

    struct Stats {
        std::uint64_t sent = 0;
        std::uint64_t tx_errors = 0;
        std::uint64_t rx_errors = 0;
        std::uint64_t received = 0;
        std::uint64_t crc_errors = 0;
        std::uint64_t dropped = 0;  ///< frames pushed out of a full queue
        std::size_t queued = 0;
        std::string last_error;     ///< the latest failure, "" if none
    };

    LoraLink(LoraTransceiver& radio, Mode mode, std::chrono::milliseconds rx_window, std::size_t queue_limit,
             OnPacket on_packet);
    ~LoraLink();
    LoraLink(const LoraLink&) = delete;
    LoraLink& operator=(const LoraLink&) = delete;

    /// Starts the thread (puts an always-listening radio into receive).
    void start();
    /// Stops and joins the thread; frames still queued are not sent.
    void stop();

    /// Queues one frame; false when it pushed out an older frame.
    bool send(std::vector<std::uint8_t> frame);

    Stats stats() const;

private:
    void run();
    void listen_for(std::chrono::nanoseconds d);
    void note_error(const std::string& what, std::error_code ec, std::uint64_t Stats::*counter);

    LoraTransceiver& radio_;
    const Mode mode_;
    const std::chrono::milliseconds rx_window_;
    const std::size_t queue_limit_;
    OnPacket on_packet_;

    mutable std::mutex mutex_;  // guards queue_, stats_, stopping_
    std::condition_variable wake_;
    std::deque<std::vector<std::uint8_t>> queue_;
    Stats stats_;
    bool stopping_ = false;
    std::thread thread_;
};

}  // namespace reckon::hw
