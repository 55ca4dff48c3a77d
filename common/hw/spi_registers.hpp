#pragma once

#include "common/hw/spi_device.hpp"

#include <array>
#include <cstring>

namespace reckon::hw {

// A register burst is at most a LoRa FIFO (256 bytes) plus the address byte: a fixed buffer, so
// register access never allocates.
inline constexpr std::size_t kMaxSpiBurst = 256;

inline std::error_code spi_write_registers(SpiDevice& spi, std::uint8_t first_reg, std::span<const std::uint8_t> values) {
    if (values.size() > kMaxSpiBurst) return std::make_error_code(std::errc::message_size);
    std::array<std::uint8_t, kMaxSpiBurst + 1> tx{};
    std::array<std::uint8_t, kMaxSpiBurst + 1> rx{};
    tx[0] = static_cast<std::uint8_t>(first_reg | 0x80u);
    if (!values.empty()) std::memcpy(tx.data() + 1, values.data(), values.size());
    return spi.transfer(std::span<const std::uint8_t>(tx.data(), values.size() + 1),
                        std::span<std::uint8_t>(rx.data(), values.size() + 1));
}

inline std::error_code spi_read_registers(SpiDevice& spi, std::uint8_t first_reg, std::span<std::uint8_t> out) {
    if (out.size() > kMaxSpiBurst) return std::make_error_code(std::errc::message_size);
    std::array<std::uint8_t, kMaxSpiBurst + 1> tx{};
    std::array<std::uint8_t, kMaxSpiBurst + 1> rx{};
    tx[0] = static_cast<std::uint8_t>(first_reg & 0x7Fu);
    const std::error_code ec = spi.transfer(std::span<const std::uint8_t>(tx.data(), out.size() + 1),
                                            std::span<std::uint8_t>(rx.data(), out.size() + 1));
    if (!ec && !out.empty()) std::memcpy(out.data(), rx.data() + 1, out.size());
    return ec;
}

inline std::error_code spi_write_register(SpiDevice& spi, std::uint8_t reg, std::uint8_t value) {
    return spi_write_registers(spi, reg, std::span<const std::uint8_t>(&value, 1));
}

inline std::error_code spi_read_register(SpiDevice& spi, std::uint8_t reg, std::uint8_t& value) {
    return spi_read_registers(spi, reg, std::span<std::uint8_t>(&value, 1));
}

}  // namespace reckon::hw
