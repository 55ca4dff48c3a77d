#include "tests/integration/air_relay.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

namespace reckon::testing {

namespace {

sockaddr_in loopback(std::uint16_t port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return a;
}

}  // namespace

AirRelay::AirRelay(std::uint16_t gateway_port) : gateway_port_(gateway_port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "air relay: socket");
    sockaddr_in a = loopback(0);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        const int e = errno;
        ::close(fd_);
        throw std::system_error(e, std::generic_category(), "air relay: bind 127.0.0.1:0");
    }
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { run(); });
}

AirRelay::~AirRelay() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    ::close(fd_);
}

void AirRelay::run() {
    std::array<std::uint8_t, 2048> buf{};
    while (!stop_) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 50) <= 0) continue;
        sockaddr_in from{};
        socklen_t len = sizeof from;
        const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
        if (n < 0) continue;
        const std::uint16_t from_port = ntohs(from.sin_port);
        const bool from_gateway = from_port == gateway_port_;
        if (!from_gateway) node_port_ = from_port;
        if (outage_) {
            ++dropped_;
            continue;
        }
        const std::uint16_t to = from_gateway ? node_port_ : gateway_port_;
        if (to == 0) continue;  // the gateway spoke before the node: nobody to tell
        const sockaddr_in dest = loopback(to);
        ::sendto(fd_, buf.data(), static_cast<std::size_t>(n), 0, reinterpret_cast<const sockaddr*>(&dest), sizeof dest);
        ++relayed_;
    }
}

}  // namespace reckon::testing
