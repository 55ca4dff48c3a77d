#include "gateway/api/hub.hpp"

#include <algorithm>
#include <mutex>
#include <unordered_set>

namespace reckon::gateway {

struct Hub::State {
    explicit State(std::size_t max) : max_clients(max) {}
    const std::size_t max_clients;
    std::atomic<std::size_t> admitted{0};
    std::uint64_t next_id = 1;
    WebSocketCounters counters;
    mutable std::mutex mutex;
    std::unordered_set<Subscriber*> subscribers;
};

Hub::Ticket::~Ticket() {
    if (state_) state_->admitted.fetch_sub(1, std::memory_order_relaxed);
}

void Hub::Ticket::join(Subscriber* s) {
    const std::lock_guard lock(state_->mutex);
    state_->subscribers.insert(s);
}

void Hub::Ticket::leave(Subscriber* s) {
    const std::lock_guard lock(state_->mutex);
    state_->subscribers.erase(s);
}

WebSocketCounters& Hub::Ticket::counters() { return state_->counters; }

Hub::Hub(HubLimits limits) : limits_(limits), state_(std::make_shared<State>(limits.max_clients)) {}

Hub::~Hub() = default;

std::optional<Hub::Ticket> Hub::admit() {
    // Tickets are taken on the network thread only, so the check and the increment need no lock.
    if (state_->admitted.load(std::memory_order_relaxed) >= state_->max_clients) {
        state_->counters.refused.fetch_add(1, std::memory_order_relaxed);
        return std::nullopt;
    }
    state_->admitted.fetch_add(1, std::memory_order_relaxed);
    return Ticket(state_, state_->next_id++);
}

void Hub::broadcast(const std::string& message) {
    // One shared copy of the text for every client; each session's delivery only queues it.
    const auto shared = std::make_shared<const std::string>(message);
    const std::lock_guard lock(state_->mutex);
    for (Subscriber* s : state_->subscribers) s->deliver(shared);
}

std::size_t Hub::size() const {
    const std::lock_guard lock(state_->mutex);
    return state_->subscribers.size();
}

std::vector<ClientQueueState> Hub::client_queues() const {
    std::vector<ClientQueueState> out;
    {
        // A subscriber leaves (under this lock) before it is destroyed, so each one read here is alive.
        const std::lock_guard lock(state_->mutex);
        out.reserve(state_->subscribers.size());
        for (const Subscriber* s : state_->subscribers) out.push_back(s->queue_state());
    }
    std::sort(out.begin(), out.end(), [](const ClientQueueState& a, const ClientQueueState& b) { return a.id < b.id; });
    return out;
}

const WebSocketCounters& Hub::counters() const { return state_->counters; }

}  // namespace reckon::gateway
