#pragma once

#include "common/fusion/imu_sample.hpp"
#include "common/hw/clock.hpp"
#include "common/hw/gpio_line.hpp"
#include "common/hw/i2c_bus.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <system_error>

namespace reckon::hw {

/// How the driver learns that a new sample is in the output registers.
enum class DataReadyMode {
    poll,       ///< read INT_STATUS until RAW_DATA_RDY_INT is set
    interrupt,  ///< wait for a rising edge on the INT pin (Mpu9250Config::int_line)
};

struct Mpu9250Config {
    double sample_rate_hz = 100.0;   ///< 1 kHz / (1 + SMPLRT_DIV): 1000, 500, 333.3, 250, 200, 125, 100, .. 3.90625
    int dlpf_bandwidth_hz = 41;      ///< gyro DLPF 184, 92, 41, 20, 10 or 5 Hz (the accel DLPF gets the matching 218..5 Hz)
    int accel_range_g = 4;           ///< 2, 4, 8 or 16
    int gyro_range_dps = 500;        ///< 250, 500, 1000 or 2000
    bool use_magnetometer = true;    ///< false: leave the AK8963 alone (and no bypass needed)
    DataReadyMode data_ready = DataReadyMode::poll;
    GpioLine* int_line = nullptr;    ///< the MPU's INT pin, requested for rising edges (interrupt mode)
    int max_retries = 3;             ///< extra attempts per failed transfer, 0..10
    std::uint8_t i2c_address = 0x68; ///< 0x68 (AD0 low) or 0x69 (AD0 high)
    double data_ready_timeout_periods = 2.5;  ///< no data for this many sample periods -> Errc::no_data
};

enum class ImuChip { unknown, mpu9250, mpu9255, mpu6500 };

/// What init() found, for `reckon-node probe`.
struct Mpu9250Identity {
    ImuChip chip = ImuChip::unknown;
    std::uint8_t who_am_i = 0;
    bool magnetometer = false;                ///< an AK8963 answered and is in use
    std::uint8_t ak8963_wia = 0;
    std::array<std::uint8_t, 3> asa{0, 0, 0}; ///< fuse ROM ASAX, ASAY, ASAZ
    std::array<double, 3> asa_factor{1, 1, 1};///< (ASA - 128) / 256 + 1, chip axes
    std::string note;                         ///< e.g. why there is no magnetometer
};

struct Mpu9250Status {
    std::uint64_t samples = 0;              ///< read() calls that returned a sample
    std::uint64_t mag_samples = 0;          ///< of which with a magnetometer reading
    std::uint64_t read_errors = 0;          ///< failed transfers (every attempt counts)
    std::uint64_t retries = 0;              ///< transfers repeated after a failure
    std::uint64_t mag_overflows = 0;        ///< AK8963 readings dropped for ST2.HOFL
    std::uint64_t data_ready_timeouts = 0;  ///< read() calls that saw no new data in time
    std::uint64_t saturated_samples = 0;    ///< samples with an accel or gyro axis at full scale
    std::uint64_t stale_edges = 0;          ///< INT edges for data already read (the reader was late)
    std::uint32_t consecutive_failures = 0; ///< failed read() calls since the last good one
    std::string last_error;                 ///< the last failure, naming the device and what was done
};

const char* chip_name(ImuChip chip) noexcept;

/// MPU-9250 / MPU-9255 / MPU-6500 with the AK8963 in bypass mode, over any I2cBus. Samples come
/// out in SI units and in one body frame (the accel/gyro axes; the AK8963's axes are mapped onto
/// them). Not thread-safe; one reader.
class Mpu9250 {
public:
    Mpu9250(I2cBus& bus, Clock& clock, const Mpu9250Config& config = {});

    /// Checks the configuration and the chip, resets and configures it. On failure the returned
    /// code says what kind (Errc::wrong_chip, Errc::bad_argument, errno, ..) and
    /// status().last_error says what and where in words.
    std::error_code init();

    /// Waits for the next sample and reads it. Errc::no_data when none came within
    /// data_ready_timeout_periods; a transfer error after max_retries retries otherwise.
    std::error_code read(ImuSample& out);

    const Mpu9250Identity& identity() const noexcept { return identity_; }
    const Mpu9250Status& status() const noexcept { return status_; }
    const Mpu9250Config& config() const noexcept { return config_; }
    /// The output data rate set in SMPLRT_DIV [Hz].
    double sample_rate_hz() const noexcept { return rate_hz_; }
    /// "MPU-9250 (WHO_AM_I 0x71) at 0x68 on /dev/i2c-1; AK8963 (WIA 0x48) ASA 0xB0 0xB4 0xAA ..."
    std::string describe() const;

    /// The registers a configuration maps to (exposed for tests and for `probe`).
    struct RegisterValues {
        std::uint8_t smplrt_div = 0, config = 0, gyro_config = 0, accel_config = 0, accel_config2 = 0;
    };
    static std::error_code registers_for(const Mpu9250Config& config, RegisterValues& out, std::string& why);

private:
    std::error_code fail(std::error_code ec, const std::string& what);
    std::error_code transfer(std::uint8_t addr, std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx,
                             const char* what);
    std::error_code write(std::uint8_t addr, std::uint8_t reg, std::uint8_t value, const char* what);
    std::error_code read_regs(std::uint8_t addr, std::uint8_t reg, std::span<std::uint8_t> out, const char* what);
    std::error_code init_magnetometer();
    std::error_code wait_data_ready(std::chrono::nanoseconds& t_ready);
    std::error_code read_magnetometer(ImuSample& out);
    std::string where(std::uint8_t addr) const;

    I2cBus& bus_;
    Clock& clock_;
    Mpu9250Config config_;
    Mpu9250Identity identity_;
    Mpu9250Status status_;
    bool initialised_ = false;
    double rate_hz_ = 0.0;
    double acc_mps2_per_lsb_ = 0.0;
    double gyro_rads_per_lsb_ = 0.0;
    std::array<double, 3> mag_uT_per_lsb_{0, 0, 0};  ///< chip axes, ASA included
};

}  // namespace reckon::hw
