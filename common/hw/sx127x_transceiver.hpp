#pragma once

#include "common/hw/lora_transceiver.hpp"
#include "common/hw/sx127x/sx127x_driver.hpp"
#include "common/wire/lora_airtime.hpp"

namespace reckon::hw {

/// The time-on-air parameters of a radio configuration.
LoraModulation modulation_of(const LoraConfig& c) noexcept;

/// The SX127x driver as a LoraTransceiver, for LoraLink. A transmission may take its time on
/// air plus a margin before it counts as failed (Errc::timeout).
class Sx127xTransceiver final : public LoraTransceiver {
public:
    Sx127xTransceiver(Sx127x& radio, std::string name) : radio_(radio), name_(std::move(name)) {}

    std::error_code transmit(std::span<const std::uint8_t> payload) override;
    std::error_code start_receive() override { return radio_.start_receive(); }
    std::error_code receive(std::chrono::nanoseconds timeout, std::optional<LoraPacket>& out) override;
    std::error_code standby() override { return radio_.standby(); }
    std::string describe() const override { return name_; }

private:
    Sx127x& radio_;
    std::string name_;
};

}  // namespace reckon::hw
