#pragma once

#include "common/hw/lora_radio.hpp"
#include "node/mpu9250_source.hpp"

#include <iosfwd>

namespace reckon::node {

struct ProbeOptions {
    ImuSetup imu;
    hw::LoraRadioSetup radio;
    int samples = 5;  ///< IMU samples to print
};

/// `reckon-node probe`: finds the MPU-9250 (chip, AK8963 and its ASA, a few samples) and the
/// SX127x (version, channel, noise floor RSSI) and prints what it found. Both are tried, so one
/// run reports every problem. Returns 0 when both answered as expected, 1 otherwise (each
/// failure on `err`, naming the device and what to check).
int run_probe(const ProbeOptions& options, std::ostream& out, std::ostream& err);

}  // namespace reckon::node
