#pragma once
// A UDP relay between one node's emulated radio and the gateway's virtual air, with a switch
// that drops everything in both directions: the diver under water, the scooter behind a hill.
// The node is told the relay's port as its gateway; the gateway learns the relay as its peer
// from the datagrams it hears, and its answers come back through the relay to the node.
#include <atomic>
#include <cstdint>
#include <thread>

namespace reckon::testing {

class AirRelay {
public:
    /// Binds a free loopback port and starts relaying to the gateway's air port.
    explicit AirRelay(std::uint16_t gateway_port);
    ~AirRelay();
    AirRelay(const AirRelay&) = delete;
    AirRelay& operator=(const AirRelay&) = delete;

    std::uint16_t port() const { return port_; }
    /// While true every datagram is swallowed, carriers and frames alike.
    void set_outage(bool on) { outage_ = on; }
    std::uint64_t relayed() const { return relayed_; }
    std::uint64_t dropped() const { return dropped_; }

private:
    void run();

    int fd_ = -1;
    std::uint16_t port_ = 0;
    std::uint16_t gateway_port_ = 0;
    std::uint16_t node_port_ = 0;  ///< learned from the first datagram that is not the gateway's
    std::atomic<bool> outage_{false};
    std::atomic<bool> stop_{false};
    std::atomic<std::uint64_t> relayed_{0};
    std::atomic<std::uint64_t> dropped_{0};
    std::thread thread_;
};

}  // namespace reckon::testing
