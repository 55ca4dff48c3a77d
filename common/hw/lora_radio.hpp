#pragma once

#include "common/config/lora_settings.hpp"
#include "common/hw/clock.hpp"
#include "common/hw/gpio_line.hpp"
#include "common/hw/spi_device.hpp"
#include "common/hw/sx127x/sx1276_emulator.hpp"
#include "common/hw/sx127x/sx127x_driver.hpp"
#include "common/hw/sx127x/virtual_air.hpp"
#include "common/hw/sx127x_transceiver.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace reckon::hw {

/// Where a LoRa radio comes from: an SX127x on SPI with its RESET and DIO0 lines, or an
/// emulated SX1276 on the virtual air. Either way the same Sx127x driver runs it.
struct LoraRadioSetup {
    enum class Kind { emulated, sx127x };
    Kind kind = Kind::emulated;
    LoraSettings lora;
    // sx127x
    std::string spi = "/dev/spidev0.0";
    std::string gpiochip = "gpiochip0";
    int reset_line = 22;
    int dio0_line = 25;
    // emulated
    std::uint16_t air_port = 0;              ///< the virtual-air UDP port to bind (0: any free)
    std::string air_address = "127.0.0.1";   ///< ... on this IPv4 address
    struct Peer {
        std::string address;
        std::uint16_t port;
    };
    std::vector<Peer> air_peers;             ///< radios in range from the start (a node: its gateway)
    VirtualAirLimits air_limits;             ///< bounds of the peers learned from the air
    LinkModel link;                          ///< how the emulated receiver hears the others
};

/// The radio stack of one binary: the device (real or emulated), the driver, initialised and
/// configured, and the LoraTransceiver a LoraLink runs.
class LoraRadio {
public:
    /// Builds, resets, checks and configures the radio. Throws std::runtime_error with a message
    /// that names the device and what to check (a missing spidev, a wrong chip, a bad setting).
    explicit LoraRadio(const LoraRadioSetup& setup);
    ~LoraRadio();
    LoraRadio(const LoraRadio&) = delete;
    LoraRadio& operator=(const LoraRadio&) = delete;

    LoraTransceiver& transceiver() { return *transceiver_; }
    Sx127x& driver() { return *driver_; }
    /// The emulated radio's virtual air (nullptr for a real radio).
    VirtualAir* air() { return air_.get(); }
    const VirtualAir* air() const { return air_.get(); }
    /// The emulated chip (nullptr for a real radio), for its counters.
    const Sx1276Emulator* emulator() const { return emulator_.get(); }
    /// "SX1276 (version 0x12) on /dev/spidev0.0, 868.1 MHz SF7 125 kHz" or "emulated SX1276 on
    /// virtual air 127.0.0.1:1700, ...".
    std::string describe() const { return description_; }

private:
    SteadyClock clock_;
    std::unique_ptr<VirtualAir> air_;
    std::unique_ptr<Sx1276Emulator> emulator_;
    std::unique_ptr<SpiDevice> spi_;
    std::unique_ptr<GpioLine> reset_;
    std::unique_ptr<GpioLine> dio0_;
    std::unique_ptr<Sx127x> driver_;
    std::unique_ptr<Sx127xTransceiver> transceiver_;
    std::string description_;
};

/// The setup of a real SX127x on `spi`, its RESET and DIO0 lines at these offsets on `gpiochip`.
LoraRadioSetup sx127x_radio_setup(const LoraSettings& lora, const std::string& spi, const std::string& gpiochip,
                                  int reset_line, int dio0_line);

/// The driver's configuration for the agreed settings (PA_BOOST, explicit header, CRC on).
LoraConfig lora_config_from(const LoraSettings& s);

}  // namespace reckon::hw
