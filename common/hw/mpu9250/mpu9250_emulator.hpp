#pragma once

#include "common/fusion/imu_sample.hpp"
#include "common/hw/clock.hpp"
#include "common/hw/gpio_line.hpp"
#include "common/hw/i2c_bus.hpp"

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace reckon::hw {

struct Mpu9250EmulatorConfig {
    std::uint8_t who_am_i = 0x71;                     ///< 0x71 MPU-9250, 0x73 MPU-9255, 0x70 MPU-6500
    bool ad0_high = false;                            ///< answers at 0x69 instead of 0x68
    bool magnetometer = true;                         ///< an AK8963 behind the bypass (false: NACK at 0x0C)
    std::array<std::uint8_t, 3> asa{0xB0, 0xB4, 0xAA};///< fuse ROM ASAX, ASAY, ASAZ
    std::size_t log_limit = 4096;                     ///< transfers kept in log(); later ones only counted
    /// The source's mag_uT is already in the AK8963's axes (sim::MagAxes::chip) rather than the
    /// body frame, so no axis mapping is applied to it.
    bool source_mag_in_chip_axes = false;
};

/// A register-level model of an MPU-9250 with its AK8963, behind I2cBus: the driver cannot tell
/// it from the chip. Samples come from `source` (body frame, SI units, as ImuSample; its t_s is
/// ignored): one is taken at every sample time 1 kHz / (1 + SMPLRT_DIV) after the chip wakes, on
/// the injected clock, and served with the range, byte order, saturation and data-ready
/// behaviour of the datasheet. The AK8963 measures at 100 Hz in continuous mode 2 from the
/// latest source sample that had a field, in its own axes, divided by its ASA. Single-threaded.
class Mpu9250Emulator final : public I2cBus {
public:
    using Source = std::function<ImuSample()>;

    struct Transfer {
        std::uint8_t addr7 = 0;
        std::vector<std::uint8_t> tx;   ///< bytes written (register address first)
        std::size_t rx_size = 0;        ///< bytes read
        std::error_code result;
    };

    Mpu9250Emulator(Clock& clock, Source source, const Mpu9250EmulatorConfig& config = {});
    ~Mpu9250Emulator() override;
    Mpu9250Emulator(const Mpu9250Emulator&) = delete;
    Mpu9250Emulator& operator=(const Mpu9250Emulator&) = delete;

    std::error_code transfer(std::uint8_t addr7, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) override;
    std::string describe() const override;

    /// The INT pin: a rising edge per new sample while INT_ENABLE.RAW_RDY_EN is set. wait_edge()
    /// sleeps on the clock up to the next sample time when that is within the timeout (on a
    /// ManualClock this just advances it).
    GpioLine& int_line();

    // --- Faults, switchable at any time ---
    void set_nack_all(bool on) { nack_all_ = on; }
    void nack_next(int transfers) { nack_next_ = transfers; }
    /// Stuck: the output registers freeze and DATA_RDY (and INT) never come.
    void set_stuck(bool on);
    void set_who_am_i(std::uint8_t value) { config_.who_am_i = value; }
    void set_magnetometer_present(bool present) { config_.magnetometer = present; }

    // --- Inspection, for tests ---
    const std::vector<Transfer>& log() const noexcept { return log_; }
    void clear_log() { log_.clear(); }
    std::uint64_t transfers() const noexcept { return transfers_; }
    std::uint8_t mpu_register(std::uint8_t reg) const { return mpu_[reg]; }
    std::uint8_t ak_register(std::uint8_t reg) const { return ak_[reg & 0x1F]; }
    std::uint64_t samples_taken() const noexcept { return samples_taken_; }
    std::uint64_t mag_measurements() const noexcept { return mag_measurements_; }
    /// The output data rate now [Hz].
    double output_rate_hz() const;

private:
    class IntLine;
    using ns = std::chrono::nanoseconds;

    void reset_mpu();
    void reset_ak();
    /// Takes every sample and magnetometer measurement whose time has come, in time order.
    void advance();
    void restart_schedule(ns origin);
    std::optional<ns> next_sample_time() const;
    std::optional<ns> next_mag_time() const;
    void take_sample();
    void take_mag_measurement();
    bool awake() const;
    bool bypass() const;
    std::error_code mpu_transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx);
    std::error_code ak_transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx);
    void mpu_write(std::uint8_t reg, std::uint8_t value);
    void ak_write(std::uint8_t reg, std::uint8_t value);
    std::uint8_t mpu_read(std::uint8_t reg);
    std::uint8_t ak_read(std::uint8_t reg);

    Clock& clock_;
    Source source_;
    Mpu9250EmulatorConfig config_;
    std::array<std::uint8_t, 128> mpu_{};
    std::array<std::uint8_t, 32> ak_{};
    std::vector<Transfer> log_;
    std::uint64_t transfers_ = 0;
    bool nack_all_ = false;
    int nack_next_ = 0;
    bool stuck_ = false;
    ns reset_until_{0};            ///< no answers until the reset has finished
    ns schedule_origin_{0};        ///< time of sample 0 of the current schedule, minus one period
    std::uint64_t schedule_taken_ = 0;
    std::uint64_t samples_taken_ = 0;
    ImuSample latest_{};           ///< the last source sample, in SI, for rescaling on range changes
    std::optional<Eigen::Vector3d> latest_field_uT_;  ///< body frame
    ns mag_origin_{0};
    std::uint64_t mag_taken_ = 0;
    std::uint64_t mag_measurements_ = 0;
    std::uint8_t mpu_ptr_ = 0;     ///< register pointer (auto-incrementing) of each device
    std::uint8_t ak_ptr_ = 0;
    bool ak_reading_ = false;      ///< between a DRDY read of ST1 or data and the read of ST2
    int pending_edges_ = 0;
    std::unique_ptr<IntLine> int_line_;
};

}  // namespace reckon::hw
