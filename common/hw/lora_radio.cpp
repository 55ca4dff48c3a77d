#include "common/hw/lora_radio.hpp"

#include "common/hw/hw_error.hpp"
#include "common/hw/linux/linux_gpio_line.hpp"
#include "common/hw/linux/linux_spi_device.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace reckon::hw {

LoraConfig lora_config_from(const LoraSettings& s) {
    LoraConfig c;
    c.frequency_hz = static_cast<std::uint32_t>(std::llround(s.frequency_hz));
    c.bandwidth_hz = static_cast<std::uint32_t>(std::llround(s.bandwidth_hz));
    c.spreading_factor = s.spreading_factor;
    c.coding_rate_denominator = s.coding_rate_denominator;
    c.explicit_header = true;
    c.crc_on = true;
    c.sync_word = static_cast<std::uint8_t>(s.sync_word);
    c.tx_power_dbm = s.tx_power_dbm;
    c.pa_boost = true;  // the RFM95W and the common HATs wire only PA_BOOST
    return c;
}

LoraRadioSetup sx127x_radio_setup(const LoraSettings& lora, const std::string& spi, const std::string& gpiochip,
                                  int reset_line, int dio0_line) {
    LoraRadioSetup r;
    r.kind = LoraRadioSetup::Kind::sx127x;
    r.lora = lora;
    r.spi = spi;
    r.gpiochip = gpiochip;
    r.reset_line = reset_line;
    r.dio0_line = dio0_line;
    return r;
}

namespace {

std::string channel_text(const LoraSettings& s) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.1f MHz SF%d %.0f kHz CR4/%d sync 0x%02X %d dBm", s.frequency_hz / 1e6,
                  s.spreading_factor, s.bandwidth_hz / 1e3, s.coding_rate_denominator, s.sync_word, s.tx_power_dbm);
    return buf;
}

}  // namespace

LoraRadio::LoraRadio(const LoraRadioSetup& setup) {
    std::string where;
    if (setup.kind == LoraRadioSetup::Kind::emulated) {
        try {
            air_ = std::make_unique<VirtualAir>(setup.air_port, setup.air_address, setup.air_limits);
            for (const auto& p : setup.air_peers) air_->add_peer(p.port, p.address);
        } catch (const std::exception& e) {
            throw std::runtime_error(std::string("virtual air: ") + e.what());
        }
        emulator_ = std::make_unique<Sx1276Emulator>(clock_, air_.get(), setup.link);
        driver_ = std::make_unique<Sx127x>(*emulator_, emulator_->reset(), emulator_->dio0(), clock_);
        where = "emulated SX1276 on virtual air " + setup.air_address + ":" + std::to_string(air_->port());
    } else {
        try {
            spi_ = std::make_unique<LinuxSpiDevice>(setup.spi);
            reset_ = std::make_unique<LinuxGpioLine>(
                LinuxGpioLine::output({setup.gpiochip, std::to_string(setup.reset_line), "reckon-lora-reset"}, true));
            dio0_ = std::make_unique<LinuxGpioLine>(
                LinuxGpioLine::input({setup.gpiochip, std::to_string(setup.dio0_line), "reckon-lora-dio0"}, Edge::rising));
        } catch (const std::exception& e) {
            throw std::runtime_error(std::string("LoRa radio: ") + e.what());
        }
        driver_ = std::make_unique<Sx127x>(*spi_, *reset_, *dio0_, clock_);
        where = setup.spi;
    }
    if (const auto ec = driver_->init()) {
        throw std::runtime_error("LoRa radio on " + where + ": " +
                                 (driver_->last_error().empty() ? ec.message() : driver_->last_error()) +
                                 (ec == Errc::wrong_chip ? " (is an SX1276/77/78 module wired to this SPI bus?)" : ""));
    }
    if (const auto ec = driver_->configure(lora_config_from(setup.lora))) {
        throw std::runtime_error("LoRa radio on " + where + ": " +
                                 (driver_->last_error().empty() ? ec.message() : driver_->last_error()));
    }
    description_ = (setup.kind == LoraRadioSetup::Kind::emulated ? where : "SX127x on " + where) + ", " +
                   channel_text(setup.lora);
    transceiver_ = std::make_unique<Sx127xTransceiver>(*driver_, description_);
}

LoraRadio::~LoraRadio() = default;

}  // namespace reckon::hw
