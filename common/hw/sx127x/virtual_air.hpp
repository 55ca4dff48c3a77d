#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace reckon::hw {

/// What one emulated radio puts on the virtual air. A transmission is announced twice: a
/// `carrier` datagram when TX starts (so that a channel-activity detection elsewhere can hear the
/// preamble) and a `frame` datagram when it ends (TxDone), which receivers demodulate.
struct AirFrame {
    enum class Kind : std::uint8_t { carrier = 1, frame = 2 };
    Kind kind = Kind::frame;
    std::uint32_t frequency_hz = 0;
    std::uint8_t spreading_factor = 7;
    std::uint32_t bandwidth_hz = 125000;  ///< rounded to whole Hz
    std::uint8_t coding_rate_denominator = 5;
    std::uint8_t sync_word = 0x12;
    bool crc_on = true;
    bool implicit_header = false;
    std::uint64_t airtime_ns = 0;  ///< time on air of the whole packet
    std::vector<std::uint8_t> payload;
};

/// Datagram layout (little-endian): "RKLA", version 1, kind, frequency u32, SF u8,
/// bandwidth u32, CR denominator u8, sync word u8, flags u8 (bit 0 CRC on, bit 1 implicit
/// header), airtime ns u64, payload length u8, payload.
std::vector<std::uint8_t> encode_air_frame(const AirFrame& f);
/// Empty when the datagram is not a well-formed frame of this version (it is then ignored).
std::optional<AirFrame> decode_air_frame(std::span<const std::uint8_t> datagram);

/// The virtual air: a UDP socket on loopback. Every frame is sent to every peer, both those
/// added explicitly and those learned from the datagrams received (so a gateway need not know
/// its nodes in advance; a node that knows the gateway's port is heard and answered).
class VirtualAir {
public:
    /// Binds `bind_address`:`port` (0 = any free port). Throws std::system_error naming the
    /// address and errno when the socket cannot be created or bound.
    explicit VirtualAir(std::uint16_t port = 0, const std::string& bind_address = "127.0.0.1");
    ~VirtualAir();
    VirtualAir(const VirtualAir&) = delete;
    VirtualAir& operator=(const VirtualAir&) = delete;

    std::uint16_t port() const { return port_; }
    /// Adds a peer endpoint; throws std::invalid_argument for an address that is not IPv4.
    void add_peer(std::uint16_t port, const std::string& address = "127.0.0.1");
    std::size_t peer_count() const { return peers_.size(); }

    /// Sends to every peer. Errors of individual peers (an unreachable one) are counted, not fatal.
    void send(const AirFrame& f);
    /// Waits up to `wait` (0 = just look) for one datagram; malformed ones are counted and skipped.
    std::optional<AirFrame> receive(std::chrono::nanoseconds wait);

    std::uint64_t sent() const { return sent_; }
    std::uint64_t send_errors() const { return send_errors_; }
    std::uint64_t malformed() const { return malformed_; }

private:
    struct Peer {
        std::uint32_t address_be;
        std::uint16_t port_be;
        bool operator==(const Peer&) const = default;
    };
    int fd_ = -1;
    std::uint16_t port_ = 0;
    std::vector<Peer> peers_;
    std::uint64_t sent_ = 0;
    std::uint64_t send_errors_ = 0;
    std::uint64_t malformed_ = 0;
};

}  // namespace reckon::hw
