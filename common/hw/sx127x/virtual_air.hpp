#pragma once

#include "common/hw/clock.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <list>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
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
/// Empty when the datagram is not a well-formed frame of this version (it is then ignored):
/// wrong magic, version, kind, flags or length, or a modulation no SX127x can use (SF outside
/// 6..12, a bandwidth that is not one of the ten SX127x steps rounded to whole Hz, CR
/// denominator outside 5..8). The air time is returned as sent (VirtualAir::receive clamps it).
std::optional<AirFrame> decode_air_frame(std::span<const std::uint8_t> datagram);

/// The longest time on air a LoRa packet can take on an SX127x with the preamble every radio of
/// this project programs (8 symbols): SF12, 7.8 kHz, CR 4/8, explicit header, CRC, low data
/// rate optimisation, 255 payload bytes -- about 224.5 s by Semtech's formula
/// (time_on_air_s). A datagram claiming more is clamped to it, so that a carrier cannot stay on
/// the air for ever (nor overflow the receiver's nanosecond arithmetic).
std::chrono::nanoseconds longest_air_time();

/// Bounds of the peer table (what a flood of spoofed senders can make the table hold).
struct VirtualAirLimits {
    /// Peers learned from received datagrams; beyond it the least recently heard is forgotten.
    /// Peers added with add_peer are not counted and never forgotten.
    std::size_t learned_peer_limit = 256;
    /// A learned peer not heard for this long is forgotten. Answers (downlinks) go out within a
    /// second of the uplink they answer, so a peer silent this long has nothing to receive.
    std::chrono::nanoseconds learned_peer_expiry = std::chrono::seconds(60);
};

/// The virtual air: a UDP socket on loopback. Every frame is sent to every peer, both those
/// added explicitly and those learned from the datagrams received (so a gateway need not know
/// its nodes in advance; a node that knows the gateway's port is heard and answered). The
/// learned peers are bounded and expire (VirtualAirLimits), so spoofed senders cannot grow the
/// table or make every transmission cost thousands of sends.
///
/// Used by one thread (the radio's); the counters may be read from any thread.
class VirtualAir {
public:
    /// Binds `bind_address`:`port` (0 = any free port). Throws std::system_error naming the
    /// address and errno when the socket cannot be created or bound. `clock` (nullptr: the
    /// steady clock) times when peers were heard; it must outlive the air.
    explicit VirtualAir(std::uint16_t port = 0, const std::string& bind_address = "127.0.0.1",
                        VirtualAirLimits limits = {}, const Clock* clock = nullptr);
    ~VirtualAir();
    VirtualAir(const VirtualAir&) = delete;
    VirtualAir& operator=(const VirtualAir&) = delete;

    std::uint16_t port() const { return port_; }
    /// Adds a peer endpoint; throws std::invalid_argument for an address that is not IPv4.
    void add_peer(std::uint16_t port, const std::string& address = "127.0.0.1");
    /// Peers added plus peers learned and not yet forgotten.
    std::size_t peer_count() const { return peer_count_.load(std::memory_order_relaxed); }

    /// Sends to every peer (forgetting expired learned ones first). Errors of individual peers
    /// (an unreachable one) are counted, not fatal.
    void send(const AirFrame& f);
    /// Waits up to `wait` (0 = just look) for one datagram; malformed ones are counted and
    /// skipped; an air time beyond longest_air_time() is clamped to it and counted.
    std::optional<AirFrame> receive(std::chrono::nanoseconds wait);

    std::uint64_t sent() const { return sent_.load(std::memory_order_relaxed); }
    std::uint64_t send_errors() const { return send_errors_.load(std::memory_order_relaxed); }
    /// Datagrams that were not frames (decode_air_frame refused them).
    std::uint64_t malformed() const { return malformed_.load(std::memory_order_relaxed); }
    /// Frames whose claimed air time was clamped to longest_air_time().
    std::uint64_t airtime_clamped() const { return airtime_clamped_.load(std::memory_order_relaxed); }
    /// Learned peers forgotten because the table was full (the least recently heard went).
    std::uint64_t peers_evicted() const { return peers_evicted_.load(std::memory_order_relaxed); }
    /// Learned peers forgotten because they were not heard for learned_peer_expiry.
    std::uint64_t peers_expired() const { return peers_expired_.load(std::memory_order_relaxed); }

private:
    struct Peer {
        std::uint32_t address_be;
        std::uint16_t port_be;
        bool operator==(const Peer&) const = default;
    };
    struct LearnedPeer {
        Peer peer;
        std::chrono::nanoseconds heard_at;
    };
    static std::uint64_t key_of(const Peer& p) { return (std::uint64_t{p.address_be} << 16) | p.port_be; }
    bool is_added(const Peer& p) const;
    void learn(const Peer& p);
    void forget_expired();
    void update_peer_count();

    int fd_ = -1;
    std::uint16_t port_ = 0;
    VirtualAirLimits limits_;
    SteadyClock steady_;
    const Clock& clock_;
    std::vector<Peer> added_;
    /// Most recently heard first; `learned_index_` finds a peer's entry in O(1).
    std::list<LearnedPeer> learned_;
    std::unordered_map<std::uint64_t, std::list<LearnedPeer>::iterator> learned_index_;
    std::atomic<std::size_t> peer_count_{0};
    std::atomic<std::uint64_t> sent_{0};
    std::atomic<std::uint64_t> send_errors_{0};
    std::atomic<std::uint64_t> malformed_{0};
    std::atomic<std::uint64_t> airtime_clamped_{0};
    std::atomic<std::uint64_t> peers_evicted_{0};
    std::atomic<std::uint64_t> peers_expired_{0};
};

}  // namespace reckon::hw
