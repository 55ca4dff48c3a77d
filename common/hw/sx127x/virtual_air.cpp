#include "common/hw/sx127x/virtual_air.hpp"

#include "common/hw/hw_error.hpp"
#include "common/hw/sx127x/sx127x_registers.hpp"
#include "common/wire/lora_airtime.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace reckon::hw {
namespace {

constexpr std::array<std::uint8_t, 4> kMagic = {'R', 'K', 'L', 'A'};
constexpr std::uint8_t kVersion = 1;
constexpr std::size_t kHeaderBytes = 4 + 1 + 1 + 4 + 1 + 4 + 1 + 1 + 1 + 8 + 1;

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint32_t get_u32(const std::uint8_t* p) {
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
    return v;
}
std::uint64_t get_u64(const std::uint8_t* p) {
    std::uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
    return v;
}

/// One of the SX127x bandwidth steps as the emulator sends it (rounded to whole Hz).
bool is_sx127x_bandwidth(std::uint32_t hz) {
    return std::any_of(std::begin(sx127x::kBandwidthsHz), std::end(sx127x::kBandwidthsHz),
                       [&](double bw) { return static_cast<std::uint32_t>(std::llround(bw)) == hz; });
}

DeviceError os_error(const std::string& what, const std::string& where) {
    const std::error_code ec(errno, std::system_category());
    return DeviceError(ec, describe_error(what, where, ec));
}

}  // namespace

std::vector<std::uint8_t> encode_air_frame(const AirFrame& f) {
    if (f.payload.size() > 255) throw std::invalid_argument("virtual air: payload longer than 255 bytes");
    std::vector<std::uint8_t> out(kMagic.begin(), kMagic.end());
    out.push_back(kVersion);
    out.push_back(static_cast<std::uint8_t>(f.kind));
    put_u32(out, f.frequency_hz);
    out.push_back(f.spreading_factor);
    put_u32(out, f.bandwidth_hz);
    out.push_back(f.coding_rate_denominator);
    out.push_back(f.sync_word);
    out.push_back(static_cast<std::uint8_t>((f.crc_on ? 1 : 0) | (f.implicit_header ? 2 : 0)));
    put_u64(out, f.airtime_ns);
    out.push_back(static_cast<std::uint8_t>(f.payload.size()));
    out.insert(out.end(), f.payload.begin(), f.payload.end());
    return out;
}

std::optional<AirFrame> decode_air_frame(std::span<const std::uint8_t> d) {
    if (d.size() < kHeaderBytes) return std::nullopt;
    if (!std::equal(kMagic.begin(), kMagic.end(), d.begin()) || d[4] != kVersion) return std::nullopt;
    AirFrame f;
    if (d[5] != static_cast<std::uint8_t>(AirFrame::Kind::carrier) &&
        d[5] != static_cast<std::uint8_t>(AirFrame::Kind::frame))
        return std::nullopt;
    f.kind = static_cast<AirFrame::Kind>(d[5]);
    const std::uint8_t* p = d.data() + 6;
    f.frequency_hz = get_u32(p);
    f.spreading_factor = p[4];
    f.bandwidth_hz = get_u32(p + 5);
    f.coding_rate_denominator = p[9];
    f.sync_word = p[10];
    if (p[11] & ~0x03u) return std::nullopt;
    f.crc_on = (p[11] & 1) != 0;
    f.implicit_header = (p[11] & 2) != 0;
    f.airtime_ns = get_u64(p + 12);
    const std::size_t n = p[20];
    if (d.size() != kHeaderBytes + n) return std::nullopt;
    if (f.spreading_factor < 6 || f.spreading_factor > 12 || !is_sx127x_bandwidth(f.bandwidth_hz) ||
        f.coding_rate_denominator < 5 || f.coding_rate_denominator > 8)
        return std::nullopt;
    f.payload.assign(d.begin() + kHeaderBytes, d.end());
    return f;
}

std::chrono::nanoseconds longest_air_time() {
    static const std::chrono::nanoseconds longest = [] {
        LoraModulation mod;
        mod.spreading_factor = 12;
        mod.bandwidth_hz = sx127x::kBandwidthsHz[0];
        mod.coding_rate_denominator = 8;
        mod.preamble_symbols = 8;
        mod.explicit_header = true;
        mod.crc_on = true;
        mod.low_data_rate_optimize = true;
        return std::chrono::nanoseconds(std::llround(time_on_air_s(mod, 255) * 1e9));
    }();
    return longest;
}

VirtualAir::VirtualAir(std::uint16_t port, const std::string& bind_address, VirtualAirLimits limits, const Clock* clock)
    : limits_(limits), clock_(clock ? *clock : steady_) {
    const std::string where = "virtual air " + bind_address + ":" + std::to_string(port);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    if (inet_pton(AF_INET, bind_address.c_str(), &addr.sin_addr) != 1)
        throw std::invalid_argument(where + ": not an IPv4 address");
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd_ < 0) throw os_error("socket", where);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
        const auto e = os_error("bind", where);
        ::close(fd_);
        throw e;
    }
    sockaddr_in bound{};
    socklen_t len = sizeof bound;
    if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len) != 0) {
        const auto e = os_error("getsockname", where);
        ::close(fd_);
        throw e;
    }
    port_ = ntohs(bound.sin_port);
}

VirtualAir::~VirtualAir() {
    if (fd_ >= 0) ::close(fd_);
}

void VirtualAir::add_peer(std::uint16_t port, const std::string& address) {
    in_addr a{};
    if (inet_pton(AF_INET, address.c_str(), &a) != 1)
        throw std::invalid_argument("virtual air peer " + address + ": not an IPv4 address");
    const Peer p{a.s_addr, htons(port)};
    if (is_added(p)) return;
    added_.push_back(p);
    // An added peer that had been learned is now permanent: one entry, never forgotten.
    if (const auto it = learned_index_.find(key_of(p)); it != learned_index_.end()) {
        learned_.erase(it->second);
        learned_index_.erase(it);
    }
    update_peer_count();
}

bool VirtualAir::is_added(const Peer& p) const { return std::find(added_.begin(), added_.end(), p) != added_.end(); }

void VirtualAir::update_peer_count() { peer_count_.store(added_.size() + learned_.size(), std::memory_order_relaxed); }

void VirtualAir::learn(const Peer& p) {
    if (is_added(p)) return;
    const std::chrono::nanoseconds now = clock_.now();
    if (const auto it = learned_index_.find(key_of(p)); it != learned_index_.end()) {
        it->second->heard_at = now;
        learned_.splice(learned_.begin(), learned_, it->second);  // most recently heard first
        return;
    }
    forget_expired();
    if (limits_.learned_peer_limit == 0) return;
    while (learned_.size() >= limits_.learned_peer_limit) {
        learned_index_.erase(key_of(learned_.back().peer));
        learned_.pop_back();
        peers_evicted_.fetch_add(1, std::memory_order_relaxed);
    }
    learned_.push_front({p, now});
    learned_index_.emplace(key_of(p), learned_.begin());
    update_peer_count();
}

void VirtualAir::forget_expired() {
    const std::chrono::nanoseconds now = clock_.now();
    while (!learned_.empty() && now - learned_.back().heard_at > limits_.learned_peer_expiry) {
        learned_index_.erase(key_of(learned_.back().peer));
        learned_.pop_back();
        peers_expired_.fetch_add(1, std::memory_order_relaxed);
    }
    update_peer_count();
}

void VirtualAir::send(const AirFrame& f) {
    const std::vector<std::uint8_t> bytes = encode_air_frame(f);
    forget_expired();
    const auto send_to = [&](const Peer& p) {
        sockaddr_in to{};
        to.sin_family = AF_INET;
        to.sin_addr.s_addr = p.address_be;
        to.sin_port = p.port_be;
        const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
        if (n == static_cast<ssize_t>(bytes.size()))
            sent_.fetch_add(1, std::memory_order_relaxed);
        else
            send_errors_.fetch_add(1, std::memory_order_relaxed);
    };
    for (const Peer& p : added_) send_to(p);
    for (const LearnedPeer& p : learned_) send_to(p.peer);
}

std::optional<AirFrame> VirtualAir::receive(std::chrono::nanoseconds wait) {
    const auto deadline = std::chrono::steady_clock::now() + wait;
    for (;;) {
        std::array<std::uint8_t, 512> buf{};
        sockaddr_in from{};
        socklen_t len = sizeof from;
        const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
        if (n >= 0) {
            auto f = decode_air_frame(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)));
            if (!f) {
                malformed_.fetch_add(1, std::memory_order_relaxed);
                continue;
            }
            const auto longest = static_cast<std::uint64_t>(longest_air_time().count());
            if (f->airtime_ns > longest) {
                f->airtime_ns = longest;
                airtime_clamped_.fetch_add(1, std::memory_order_relaxed);
            }
            // Learn the sender, so that a gateway answers nodes it was never told about.
            if (from.sin_family == AF_INET) learn(Peer{from.sin_addr.s_addr, from.sin_port});
            return f;
        }
        if (errno == EINTR) continue;
        // EAGAIN: nothing queued (other errors, e.g. ICMP-reported refusals, also mean no frame).
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != ECONNREFUSED) return std::nullopt;
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) return std::nullopt;
        pollfd pfd{fd_, POLLIN, 0};
        const int r = ::poll(&pfd, 1, static_cast<int>(std::min<std::int64_t>(left.count(), 1000)));
        if (r < 0 && errno != EINTR) return std::nullopt;
    }
}

}  // namespace reckon::hw
