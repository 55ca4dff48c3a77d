#pragma once

#include "gateway/ingest.hpp"

#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <vector>

namespace reckon::gateway {

/// Frames heard on air, waiting for the database thread to ingest them. Bounded: when the radio
/// hears faster than ingest keeps up (a flood on our channel), the oldest waiting frame is
/// dropped and counted, so memory stays bounded and what ingest sees is never older than the
/// queue's length -- a real node's newest frames are not stuck behind a backlog of junk.
///
/// One producer (the radio's thread) and one consumer (the database thread). push() tells the
/// producer when the consumer must be woken: only when the queue was idle, so that a flood
/// posts one drain task, not one per frame.
class ReceiveQueue {
public:
    struct Item {
        std::vector<std::uint8_t> frame;
        RadioMeta meta;
    };

    explicit ReceiveQueue(std::size_t limit) : limit_(limit == 0 ? 1 : limit) {}

    /// Adds a frame, dropping the oldest when `limit` wait. True when no drain is under way:
    /// the caller then schedules one (which pops until pop() says the queue is idle again).
    bool push(Item item) {
        std::lock_guard lock(mutex_);
        if (items_.size() >= limit_) {
            items_.pop_front();
            ++dropped_;
        }
        items_.push_back(std::move(item));
        const bool wake = !draining_;
        draining_ = true;
        return wake;
    }

    /// The oldest waiting frame; empty when none, and the queue is idle again (the next push
    /// asks for a new drain).
    std::optional<Item> pop() {
        std::lock_guard lock(mutex_);
        if (items_.empty()) {
            draining_ = false;
            return std::nullopt;
        }
        Item item = std::move(items_.front());
        items_.pop_front();
        return item;
    }

    std::size_t size() const {
        std::lock_guard lock(mutex_);
        return items_.size();
    }
    std::uint64_t dropped() const {
        std::lock_guard lock(mutex_);
        return dropped_;
    }
    std::size_t limit() const { return limit_; }

private:
    const std::size_t limit_;
    mutable std::mutex mutex_;
    std::deque<Item> items_;
    bool draining_ = false;
    std::uint64_t dropped_ = 0;
};

}  // namespace reckon::gateway
