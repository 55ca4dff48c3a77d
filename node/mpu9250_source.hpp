#pragma once

#include "common/hw/clock.hpp"
#include "common/hw/gpio_line.hpp"
#include "common/hw/i2c_bus.hpp"
#include "common/hw/mpu9250/mpu9250_driver.hpp"
#include "common/hw/mpu9250/mpu9250_emulator.hpp"
#include "node/imu_source.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace reckon::node {

/// The prefix of ImuSetup::imu that names an emulated MPU-9250 fed by the simulator.
inline constexpr std::string_view kSimulatedImuPrefix = "sim:";

/// A magnet held beside an emulated sensor for a while: from `start_s` to `end_s` of the run
/// (seconds from its first sample), `field_uT` along the body x axis is added to every
/// magnetometer reading. For tests and demonstrations of the disturbance handling (issue 15).
struct SimMagDisturbance {
    double start_s = 0.0;
    double end_s = 0.0;
    double field_uT = 100.0;
    bool operator==(const SimMagDisturbance&) const = default;
};

/// "START_S,END_S[,FIELD_uT]" -> the window; std::nullopt unless 0 <= START_S < END_S (finite)
/// and |FIELD_uT| <= 4900 (the AK8963's range).
std::optional<SimMagDisturbance> parse_sim_mag_disturbance(std::string_view text);

/// Which IMU, on which bus, at which rate.
struct ImuSetup {
    /// "sim:<experiment>" (a ground experiment or calib-accel/calib-mag): an emulated MPU-9250
    /// fed by the simulator; "mpu9250": the chip on `i2c`.
    std::string imu = "sim:square-4";
    std::string i2c = "/dev/i2c-1";
    std::string gpiochip = "gpiochip0";
    int int_line = -1;          ///< INT line offset (data ready by interrupt); -1: poll
    double rate_hz = 20.0;      ///< must be 1 kHz / N
    std::uint64_t seed = 1;     ///< the simulated unit and its noise
    bool use_magnetometer = true;
    /// Emulated only: a disturbance window in the simulated field (none by default).
    std::optional<SimMagDisturbance> mag_disturbance;
    /// Emulated only: run on a manual clock, as fast as the CPU allows, instead of in real time
    /// (calibration and probe of the emulator).
    bool fast = false;
};

/// The MPU-9250 driver over the chip or its emulator, ready to read.
class Mpu9250Source final : public ImuSource {
public:
    /// Builds the stack and initialises the chip. Throws std::runtime_error naming the device
    /// and what to check (missing /dev/i2c-N, a wrong WHO_AM_I, a rate the divider cannot make).
    explicit Mpu9250Source(const ImuSetup& setup);
    ~Mpu9250Source() override;

    std::error_code read(ImuSample& out) override;
    std::string describe() const override { return driver_->describe(); }
    nlohmann::json status() const override;

    hw::Mpu9250& driver() { return *driver_; }
    /// The emulator behind the driver (nullptr on hardware): for tests and fault injection.
    hw::Mpu9250Emulator* emulator() { return emulator_.get(); }

private:
    std::unique_ptr<hw::Clock> clock_;
    std::unique_ptr<hw::I2cBus> bus_;
    std::unique_ptr<hw::Mpu9250Emulator> emulator_;
    std::unique_ptr<hw::GpioLine> int_line_;
    std::unique_ptr<hw::Mpu9250> driver_;
    std::chrono::nanoseconds t0_{-1};
};

/// Whether `rate_hz` is one the MPU-9250's divider makes exactly (1 kHz / N, N = 1..256).
bool mpu9250_rate_supported(double rate_hz);

}  // namespace reckon::node
