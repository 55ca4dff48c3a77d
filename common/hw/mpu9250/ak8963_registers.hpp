#pragma once

// AK8963 3-axis magnetometer inside the MPU-9250, from the AKM datasheet MS1356-E-02. Reachable
// from the host bus only with the MPU's INT_PIN_CFG.BYPASS_EN set (and I2C_MST_EN clear).

#include <cstdint>

namespace reckon::hw::ak8963 {

inline constexpr std::uint8_t I2C_ADDRESS = 0x0C;

// --- Register addresses -----------------------------------------------------------------------
inline constexpr std::uint8_t WIA = 0x00;    ///< device ID, 0x48
inline constexpr std::uint8_t INFO = 0x01;   ///< device information (AKM use)
inline constexpr std::uint8_t ST1 = 0x02;    ///< status 1: DRDY, DOR
inline constexpr std::uint8_t HXL = 0x03;    ///< measurement data, little-endian int16, x y z
inline constexpr std::uint8_t HXH = 0x04;
inline constexpr std::uint8_t HYL = 0x05;
inline constexpr std::uint8_t HYH = 0x06;
inline constexpr std::uint8_t HZL = 0x07;
inline constexpr std::uint8_t HZH = 0x08;
inline constexpr std::uint8_t ST2 = 0x09;    ///< status 2: HOFL, BITM; reading it ends a data read
inline constexpr std::uint8_t CNTL1 = 0x0A;  ///< BIT (output width) and MODE[3:0]
inline constexpr std::uint8_t CNTL2 = 0x0B;  ///< SRST
inline constexpr std::uint8_t ASTC = 0x0C;   ///< self-test control
inline constexpr std::uint8_t I2CDIS = 0x0F;
inline constexpr std::uint8_t ASAX = 0x10;   ///< fuse ROM sensitivity adjustment x (fuse ROM mode only)
inline constexpr std::uint8_t ASAY = 0x11;
inline constexpr std::uint8_t ASAZ = 0x12;

/// HXL .. ST2: the data read that releases the data protection.
inline constexpr std::uint8_t DATA_BYTES_WITH_ST2 = ST2 - HXL + 1;  // 7

inline constexpr std::uint8_t WIA_VALUE = 0x48;

// --- ST1 / ST2 --------------------------------------------------------------------------------
inline constexpr std::uint8_t ST1_DRDY = 0x01;
inline constexpr std::uint8_t ST1_DOR = 0x02;
inline constexpr std::uint8_t ST2_HOFL = 0x08;
inline constexpr std::uint8_t ST2_BITM = 0x10;

// --- CNTL1 ------------------------------------------------------------------------------------
inline constexpr std::uint8_t CNTL1_BIT_16 = 0x10;  ///< 1: 16-bit output, 0: 14-bit
inline constexpr std::uint8_t CNTL1_MODE_MASK = 0x0F;
inline constexpr std::uint8_t MODE_POWER_DOWN = 0x00;
inline constexpr std::uint8_t MODE_SINGLE = 0x01;
inline constexpr std::uint8_t MODE_CONTINUOUS_1 = 0x02;  ///< 8 Hz
inline constexpr std::uint8_t MODE_EXTERNAL_TRIGGER = 0x04;
inline constexpr std::uint8_t MODE_CONTINUOUS_2 = 0x06;  ///< 100 Hz
inline constexpr std::uint8_t MODE_SELF_TEST = 0x08;
inline constexpr std::uint8_t MODE_FUSE_ROM = 0x0F;
inline constexpr double CONTINUOUS_1_RATE_HZ = 8.0;
inline constexpr double CONTINUOUS_2_RATE_HZ = 100.0;

// --- CNTL2 ------------------------------------------------------------------------------------
inline constexpr std::uint8_t CNTL2_SRST = 0x01;

// --- Scale ------------------------------------------------------------------------------------
inline constexpr double UT_PER_LSB_16BIT = 0.15;
inline constexpr double UT_PER_LSB_14BIT = 0.6;
inline constexpr std::int16_t MAX_COUNT_16BIT = 32760;
inline constexpr std::int16_t MAX_COUNT_14BIT = 8190;
/// Overflow (ST2.HOFL): |X| + |Y| + |Z| >= 4912 uT (datasheet 6.4.3.6).
inline constexpr double OVERFLOW_SUM_UT = 4912.0;

/// Sensitivity adjustment from the fuse ROM value: Hadj = H * ((ASA - 128) * 0.5 / 128 + 1).
inline constexpr double asa_factor(std::uint8_t asa) { return (static_cast<double>(asa) - 128.0) / 256.0 + 1.0; }

/// Wait after leaving power-down before setting another mode (datasheet: at least 100 us).
inline constexpr int MODE_CHANGE_WAIT_US = 100;

}  // namespace reckon::hw::ak8963
