#pragma once

#include "common/hw/clock.hpp"
#include "common/hw/gpio_line.hpp"
#include "common/hw/spi_device.hpp"
#include "common/hw/sx127x/virtual_air.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <deque>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace reckon::hw {

/// The radio link as the emulated receiver experiences it.
struct LinkModel {
    double rssi_dbm = -80.0;              ///< packet signal strength at this receiver
    double snr_db = 9.0;                  ///< packet SNR (negative: below the noise floor)
    double noise_floor_dbm = -120.0;      ///< what RegRssiValue reports while nothing is on air
    double loss_probability = 0.0;        ///< frames not heard at all
    double corruption_probability = 0.0;  ///< frames heard with a flipped byte (CRC error if CRC on)
    std::uint64_t seed = 1;               ///< for the loss and corruption draws (deterministic)
};

enum class Sx1276Fault {
    none,
    no_chip,             ///< nothing on the bus: every read returns 0x00
    tx_never_completes,  ///< TX mode is entered but TxDone never comes
};

/// A register-level model of an SX1276 in LoRa mode behind SpiDevice, with its DIO0 and RESET
/// pins as GpioLines, transmitting into and receiving from a VirtualAir.
///
/// Modelled: LoRa-page reset values after a reset pulse (RESET low >= 100 us), RegVersion 0x12,
/// RegOpMode modes (LongRangeMode changeable only in sleep; the FIFO is cleared in sleep), the
/// FIFO with RegFifoAddrPtr auto-increment and the TX/RX base addresses, RegFifoRxCurrentAddr and
/// RegRxNbBytes, write-1-to-clear RegIrqFlags with RegIrqFlagsMask, Dio0Mapping (RxDone, TxDone,
/// CadDone). TX lasts the time on air computed from the register configuration (DIO0 stays low,
/// then TxDone raises it and the chip returns to standby); the frame goes on the air at TxDone.
/// RX continuous hears frames with matching frequency (within a quarter of the bandwidth), SF,
/// bandwidth, sync word and header mode, and fills RegPktRssiValue/RegPktSnrValue from the link.
/// Frames heard while RxDone is still set wait until the host clears it (the host is assumed to
/// keep up with the air; at most kMaxRxBacklog wait, the oldest is dropped beyond). CAD reports
/// CadDetected when a matching transmission is on the air during the CAD (at most kMaxCarriers
/// transmissions are remembered, the oldest is forgotten beyond).
///
/// No threads: time passes only through the injected Clock, inside the driver's calls (SPI
/// transfers drain the air non-blockingly; waits on DIO0 sleep on the clock -- a ManualClock just
/// advances -- or wait on the air socket).
class Sx1276Emulator final : public SpiDevice {
public:
    explicit Sx1276Emulator(Clock& clock, VirtualAir* air = nullptr, LinkModel link = {});

    /// Transmissions in progress remembered for CAD. One per radio in range is the legitimate
    /// most; beyond it a flood of carriers pushes out the oldest (counted: carriers_dropped).
    static constexpr std::size_t kMaxCarriers = 64;
    /// Frames heard while the host has not yet cleared RxDone. A real chip holds one; the
    /// backlog only bridges datagrams that the socket hands over together. Beyond it the oldest
    /// is dropped (counted: rx_backlog_dropped), as a real chip loses what it cannot hand over.
    static constexpr std::size_t kMaxRxBacklog = 32;
    /// Datagrams taken from the air per step of the chip, so that a flood cannot keep the
    /// emulator draining the socket for ever instead of finishing its own TX and RX.
    static constexpr std::size_t kMaxDatagramsPerStep = 256;

    std::error_code transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) override;
    std::string describe() const override { return "emulated SX1276"; }

    GpioLine& dio0() { return dio0_; }
    GpioLine& reset() { return reset_; }

    void set_fault(Sx1276Fault f) { fault_ = f; }
    void set_link(const LinkModel& link);

    struct RegisterWrite {
        std::uint8_t reg;
        std::uint8_t value;
        bool operator==(const RegisterWrite&) const = default;
    };
    /// Every register write since construction or clear_write_log(), FIFO bytes included.
    const std::vector<RegisterWrite>& write_log() const { return write_log_; }
    void clear_write_log() { write_log_.clear(); }
    /// A register as the chip holds it, without the side effects of an SPI read.
    std::uint8_t peek(std::uint8_t reg) const { return regs_[reg & 0x7F]; }
    std::size_t reset_count() const { return resets_; }

    std::uint64_t frames_transmitted() const { return frames_tx_; }
    std::uint64_t frames_received() const { return frames_rx_; }
    std::uint64_t frames_lost() const { return frames_lost_; }
    /// Carriers forgotten before their end because kMaxCarriers were on the air.
    std::uint64_t carriers_dropped() const { return carriers_dropped_.load(std::memory_order_relaxed); }
    /// Frames heard and dropped because kMaxRxBacklog were already waiting for the host.
    std::uint64_t rx_backlog_dropped() const { return rx_backlog_dropped_.load(std::memory_order_relaxed); }
    std::size_t carriers_on_air() const { return carriers_.size(); }

private:
    class Dio0Line final : public GpioLine {
    public:
        explicit Dio0Line(Sx1276Emulator& e) : e_(e) {}
        std::error_code set(bool high) override;
        std::error_code get(bool& high) override;
        std::error_code wait_edge(std::chrono::nanoseconds timeout, bool& fired) override;
        std::string describe() const override { return "emulated SX1276 DIO0"; }

    private:
        Sx1276Emulator& e_;
    };
    class ResetLine final : public GpioLine {
    public:
        explicit ResetLine(Sx1276Emulator& e) : e_(e) {}
        std::error_code set(bool high) override;
        std::error_code get(bool& high) override;
        std::error_code wait_edge(std::chrono::nanoseconds timeout, bool& fired) override;
        std::string describe() const override { return "emulated SX1276 RESET"; }

    private:
        Sx1276Emulator& e_;
    };

    struct Carrier {
        AirFrame frame;
        std::chrono::nanoseconds heard_at;
        std::chrono::nanoseconds ends_at;  ///< heard_at + air time, saturated
    };

    void reset_registers();
    std::uint8_t read_register(std::uint8_t reg);
    void write_register(std::uint8_t reg, std::uint8_t value);
    void set_op_mode(std::uint8_t value);
    void progress();  ///< completes due TX/CAD and drains the air
    void handle(const AirFrame& f);
    void deliver(const AirFrame& f);
    void deliver_backlog();
    void raise_irq(std::uint8_t flags);
    void update_dio0();
    bool wait_dio0(std::chrono::nanoseconds timeout);
    AirFrame own_parameters() const;  ///< frequency, SF, BW, ... from the registers
    bool matches(const AirFrame& f) const;
    double uniform();

    std::uint8_t mode() const;
    bool lora_mode() const;

    Clock& clock_;
    VirtualAir* air_;
    LinkModel link_;
    std::mt19937_64 rng_;
    Sx1276Fault fault_ = Sx1276Fault::none;
    Dio0Line dio0_;
    ResetLine reset_;

    std::array<std::uint8_t, 128> regs_{};
    std::array<std::uint8_t, 256> fifo_{};
    std::uint8_t rx_write_ptr_ = 0;

    bool tx_pending_ = false;
    std::chrono::nanoseconds tx_end_{0};
    AirFrame tx_frame_;
    bool cad_pending_ = false;
    std::chrono::nanoseconds cad_start_{0};
    std::chrono::nanoseconds cad_end_{0};
    std::vector<Carrier> carriers_;
    std::deque<AirFrame> rx_backlog_;  ///< heard in RX, waiting for the host to clear RxDone

    bool dio0_level_ = false;
    std::size_t dio0_edges_ = 0;  ///< rising edges not yet consumed by wait_edge (kernel queue)
    bool reset_level_ = true;
    std::chrono::nanoseconds reset_low_since_{0};
    std::size_t resets_ = 0;

    std::vector<RegisterWrite> write_log_;
    std::uint64_t frames_tx_ = 0;
    std::uint64_t frames_rx_ = 0;
    std::uint64_t frames_lost_ = 0;
    std::atomic<std::uint64_t> carriers_dropped_{0};
    std::atomic<std::uint64_t> rx_backlog_dropped_{0};
};

}  // namespace reckon::hw
