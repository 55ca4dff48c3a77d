#include "common/hw/lora_link.hpp"

#include "common/hw/hw_error.hpp"

namespace reckon::hw {

// How long an always-listening radio waits for a packet before looking at its queue again:
// short enough that a downlink leaves within the node's receive window.
constexpr std::chrono::milliseconds kListenSlice{20};

LoraLink::LoraLink(LoraTransceiver& radio, Mode mode, std::chrono::milliseconds rx_window, std::size_t queue_limit,
                   OnPacket on_packet)
    : radio_(radio), mode_(mode), rx_window_(rx_window), queue_limit_(queue_limit == 0 ? 1 : queue_limit),
      on_packet_(std::move(on_packet)) {}

LoraLink::~LoraLink() { stop(); }

void LoraLink::start() {
    std::lock_guard lock(mutex_);
    if (thread_.joinable()) return;
    stopping_ = false;
    thread_ = std::thread([this] { run(); });
}

void LoraLink::stop() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
}

bool LoraLink::send(std::vector<std::uint8_t> frame) {
    bool kept_all = true;
    {
        std::lock_guard lock(mutex_);
        if (queue_.size() >= queue_limit_) {
            queue_.pop_front();
            ++stats_.dropped;
            kept_all = false;
        }
        queue_.push_back(std::move(frame));
        stats_.queued = queue_.size();
    }
    wake_.notify_all();
    return kept_all;
}

LoraLink::Stats LoraLink::stats() const {
    std::lock_guard lock(mutex_);
    return stats_;
}

void LoraLink::note_error(const std::string& what, std::error_code ec, std::uint64_t Stats::*counter) {
    std::lock_guard lock(mutex_);
    ++(stats_.*counter);
    stats_.last_error = describe_error(what, radio_.describe(), ec);
}

void LoraLink::listen_for(std::chrono::nanoseconds d) {
    const auto until = std::chrono::steady_clock::now() + d;
    for (;;) {
        const auto left = until - std::chrono::steady_clock::now();
        if (left <= std::chrono::nanoseconds::zero()) return;
        std::optional<LoraPacket> packet;
        if (const auto ec = radio_.receive(std::min<std::chrono::nanoseconds>(left, kListenSlice), packet)) {
            note_error("receiving", ec, &Stats::rx_errors);
            return;
        }
        if (packet) {
            {
                std::lock_guard lock(mutex_);
                ++stats_.received;
                if (packet->crc_error) ++stats_.crc_errors;
            }
            on_packet_(std::move(*packet));
        }
        std::lock_guard lock(mutex_);
        if (stopping_) return;
        // A gateway leaves receive as soon as it has something to say.
        if (mode_ == Mode::always_listening && !queue_.empty()) return;
    }
}

void LoraLink::run() {
    if (mode_ == Mode::always_listening) {
        if (const auto ec = radio_.start_receive()) note_error("starting receive", ec, &Stats::rx_errors);
    }
    for (;;) {
        std::vector<std::uint8_t> frame;
        {
            std::unique_lock lock(mutex_);
            if (mode_ == Mode::class_a) wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
            if (stopping_) break;
            if (!queue_.empty()) {
                frame = std::move(queue_.front());
                queue_.pop_front();
                stats_.queued = queue_.size();
            }
        }
        if (frame.empty()) {  // always listening, nothing to send
            listen_for(kListenSlice);
            continue;
        }
        if (const auto ec = radio_.transmit(frame)) {
            note_error("transmitting", ec, &Stats::tx_errors);
        } else {
            std::lock_guard lock(mutex_);
            ++stats_.sent;
        }
        if (const auto ec = radio_.start_receive()) {
            note_error("starting receive", ec, &Stats::rx_errors);
            continue;
        }
        if (mode_ == Mode::class_a) {
            listen_for(rx_window_);
            if (const auto ec = radio_.standby()) note_error("entering standby", ec, &Stats::rx_errors);
        }
    }
    (void)radio_.standby();
}

}  // namespace reckon::hw
