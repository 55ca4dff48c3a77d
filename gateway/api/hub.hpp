#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace reckon::gateway {

/// One connected client's queue, as /api/stats shows it (`ws_client_queues`).
struct ClientQueueState {
    std::uint64_t id = 0;       ///< the client's number, in order of admission since start
    std::size_t queued = 0;     ///< messages waiting (the one being written included)
    std::uint64_t dropped = 0;  ///< messages dropped for this client because it fell behind
};

/// What the WebSocket side counts when a bound bites; written on the network thread, read by
/// /api/stats on the database thread.
struct WebSocketCounters {
    std::atomic<std::uint64_t> refused{0};          ///< upgrades refused: max clients reached (ws_refused)
    std::atomic<std::uint64_t> oversize_closed{0};  ///< closed for sending a message over the cap (ws_oversize_closed)
    std::atomic<std::uint64_t> dropped{0};          ///< messages dropped for slow clients, all clients ever (ws_dropped)
    /// Closed for answering no ping within the idle timeout: a client that stopped reading
    /// (ws_unresponsive_closed).
    std::atomic<std::uint64_t> unresponsive_closed{0};
};

/// Which clients a Hub keeps.
struct HubLimits {
    std::size_t max_clients = 64;  ///< WebSocket clients connected or connecting at once
    /// A client that sends nothing is pinged after half of this, and closed when it has not
    /// answered by the end: it stopped reading (the ping waits behind what it did not read).
    std::chrono::seconds idle_timeout{60};
};

/// Something that can take a broadcast message (a WebSocket session).
class Subscriber {
public:
    virtual ~Subscriber() = default;
    /// Queues the message; must not block (a slow client drops its oldest messages). Called on
    /// the network thread.
    virtual void deliver(std::shared_ptr<const std::string> message) = 0;
    /// Its queue; called from any thread while the subscriber is joined.
    virtual ClientQueueState queue_state() const = 0;
};

/// Fans live fixes out to every connected dashboard (after Beast's chat-multi example), admits
/// at most `max_clients` of them, and keeps the WebSocket counters. Admission, join, leave and
/// broadcast happen on the network thread; a mutex guards the set against the stats read from
/// the database thread. What the sessions share with the hub outlives it, so a session still
/// queued on the io_context when the gateway is destroyed leaves safely.
class Hub {
    struct State;

public:
    /// A client's place in the hub, from admission (before the WebSocket handshake) until its
    /// session ends; the place is given back on destruction.
    class Ticket {
    public:
        Ticket(Ticket&&) noexcept = default;
        Ticket& operator=(Ticket&&) = delete;
        Ticket(const Ticket&) = delete;
        Ticket& operator=(const Ticket&) = delete;
        ~Ticket();

        std::uint64_t id() const { return id_; }
        void join(Subscriber* s);
        void leave(Subscriber* s);
        WebSocketCounters& counters();

    private:
        friend class Hub;
        Ticket(std::shared_ptr<State> state, std::uint64_t id) : state_(std::move(state)), id_(id) {}
        std::shared_ptr<State> state_;
        std::uint64_t id_;
    };

    explicit Hub(HubLimits limits = {});
    ~Hub();
    Hub(const Hub&) = delete;
    Hub& operator=(const Hub&) = delete;

    /// A ticket, or std::nullopt (counted in `refused`) when `max_clients` hold one already.
    std::optional<Ticket> admit();
    /// One shared copy of `message` for every joined client.
    void broadcast(const std::string& message);
    /// Clients joined (handshake done).
    std::size_t size() const;
    /// Sorted by id.
    std::vector<ClientQueueState> client_queues() const;
    const HubLimits& limits() const { return limits_; }
    const WebSocketCounters& counters() const;

private:
    HubLimits limits_;
    std::shared_ptr<State> state_;
};

}  // namespace reckon::gateway
