#pragma once

// MPU-9250 (and MPU-9255 / MPU-6500) accelerometer and gyroscope registers, from the register
// map RM-MPU-9250A-00 (rev. 1.4/1.6) and the product specification PS-MPU-9250A-01. Names are the
// datasheet's, so a register can be looked up there by grep. Only what the driver and the
// emulator use is listed.

#include <cstdint>

namespace reckon::hw::mpu9250 {

// --- I2C addresses (AD0 pin low / high) -------------------------------------------------------
inline constexpr std::uint8_t I2C_ADDRESS_AD0_LOW = 0x68;
inline constexpr std::uint8_t I2C_ADDRESS_AD0_HIGH = 0x69;

// --- Register addresses -----------------------------------------------------------------------
inline constexpr std::uint8_t SMPLRT_DIV = 0x19;    ///< 25: SAMPLE_RATE = INTERNAL_SAMPLE_RATE / (1 + SMPLRT_DIV)
inline constexpr std::uint8_t CONFIG = 0x1A;        ///< 26: FIFO_MODE, EXT_SYNC_SET, DLPF_CFG
inline constexpr std::uint8_t GYRO_CONFIG = 0x1B;   ///< 27: XGYRO_Cten.., GYRO_FS_SEL, Fchoice_b
inline constexpr std::uint8_t ACCEL_CONFIG = 0x1C;  ///< 28: ax_st_en.., ACCEL_FS_SEL
inline constexpr std::uint8_t ACCEL_CONFIG2 = 0x1D; ///< 29: accel_fchoice_b, A_DLPFCFG
inline constexpr std::uint8_t INT_PIN_CFG = 0x37;   ///< 55: INT pin / bypass enable configuration
inline constexpr std::uint8_t INT_ENABLE = 0x38;    ///< 56: interrupt enable
inline constexpr std::uint8_t INT_STATUS = 0x3A;    ///< 58: interrupt status (cleared on read)
inline constexpr std::uint8_t ACCEL_XOUT_H = 0x3B;  ///< 59: first of the 14 measurement bytes
inline constexpr std::uint8_t ACCEL_XOUT_L = 0x3C;
inline constexpr std::uint8_t ACCEL_YOUT_H = 0x3D;
inline constexpr std::uint8_t ACCEL_YOUT_L = 0x3E;
inline constexpr std::uint8_t ACCEL_ZOUT_H = 0x3F;
inline constexpr std::uint8_t ACCEL_ZOUT_L = 0x40;
inline constexpr std::uint8_t TEMP_OUT_H = 0x41;
inline constexpr std::uint8_t TEMP_OUT_L = 0x42;
inline constexpr std::uint8_t GYRO_XOUT_H = 0x43;
inline constexpr std::uint8_t GYRO_XOUT_L = 0x44;
inline constexpr std::uint8_t GYRO_YOUT_H = 0x45;
inline constexpr std::uint8_t GYRO_YOUT_L = 0x46;
inline constexpr std::uint8_t GYRO_ZOUT_H = 0x47;
inline constexpr std::uint8_t GYRO_ZOUT_L = 0x48;   ///< 72: last of the 14 measurement bytes
inline constexpr std::uint8_t USER_CTRL = 0x6A;     ///< 106: FIFO_EN, I2C_MST_EN, I2C_IF_DIS, resets
inline constexpr std::uint8_t PWR_MGMT_1 = 0x6B;    ///< 107: H_RESET, SLEEP, CYCLE, .., CLKSEL
inline constexpr std::uint8_t PWR_MGMT_2 = 0x6C;    ///< 108: DIS_XA .. DIS_ZG
inline constexpr std::uint8_t WHO_AM_I = 0x75;      ///< 117: device identity

/// ACCEL_XOUT_H .. GYRO_ZOUT_L: accel x,y,z, temperature, gyro x,y,z, each big-endian int16.
inline constexpr std::uint8_t MEASUREMENT_BYTES = GYRO_ZOUT_L - ACCEL_XOUT_H + 1;  // 14

// --- Reset values (RM section 3: 0x00 for all registers except these two) ----------------------
inline constexpr std::uint8_t PWR_MGMT_1_RESET_VALUE = 0x01;
inline constexpr std::uint8_t WHO_AM_I_MPU9250 = 0x71;
inline constexpr std::uint8_t WHO_AM_I_MPU9255 = 0x73;
inline constexpr std::uint8_t WHO_AM_I_MPU6500 = 0x70;  ///< same accel/gyro die, no AK8963 inside

// --- CONFIG -----------------------------------------------------------------------------------
inline constexpr std::uint8_t CONFIG_DLPF_CFG_MASK = 0x07;  ///< bits [2:0]
// DLPF_CFG 1..6 (with Fchoice_b = 00) run the gyro at the 1 kHz internal rate that SMPLRT_DIV
// divides; 0 and 7 run it at 8 kHz, where the divider does not apply.
inline constexpr std::uint8_t DLPF_CFG_184HZ = 1;
inline constexpr std::uint8_t DLPF_CFG_92HZ = 2;
inline constexpr std::uint8_t DLPF_CFG_41HZ = 3;
inline constexpr std::uint8_t DLPF_CFG_20HZ = 4;
inline constexpr std::uint8_t DLPF_CFG_10HZ = 5;
inline constexpr std::uint8_t DLPF_CFG_5HZ = 6;
inline constexpr double INTERNAL_SAMPLE_RATE_HZ = 1000.0;

// --- GYRO_CONFIG / ACCEL_CONFIG / ACCEL_CONFIG2 ----------------------------------------------
inline constexpr std::uint8_t GYRO_FS_SEL_SHIFT = 3;     ///< bits [4:3]: 0=250, 1=500, 2=1000, 3=2000 dps
inline constexpr std::uint8_t GYRO_FS_SEL_MASK = 0x18;
inline constexpr std::uint8_t FCHOICE_B_MASK = 0x03;     ///< bits [1:0]; 00 = use DLPF_CFG
inline constexpr std::uint8_t ACCEL_FS_SEL_SHIFT = 3;    ///< bits [4:3]: 0=2, 1=4, 2=8, 3=16 g
inline constexpr std::uint8_t ACCEL_FS_SEL_MASK = 0x18;
inline constexpr std::uint8_t ACCEL_FCHOICE_B = 0x08;    ///< bit 3; 0 = use A_DLPFCFG
inline constexpr std::uint8_t A_DLPFCFG_MASK = 0x07;     ///< bits [2:0]: 1=218, 2=99, 3=45, 4=21, 5=10, 6=5 Hz

// --- INT_PIN_CFG ------------------------------------------------------------------------------
inline constexpr std::uint8_t INT_PIN_CFG_ACTL = 0x80;              ///< 1: INT active low
inline constexpr std::uint8_t INT_PIN_CFG_OPEN = 0x40;              ///< 1: open drain
inline constexpr std::uint8_t INT_PIN_CFG_LATCH_INT_EN = 0x20;      ///< 1: held until cleared; 0: 50 us pulse
inline constexpr std::uint8_t INT_PIN_CFG_INT_ANYRD_2CLEAR = 0x10;  ///< 1: any read clears
inline constexpr std::uint8_t INT_PIN_CFG_BYPASS_EN = 0x02;         ///< AK8963 visible on the host bus

// --- INT_ENABLE / INT_STATUS ------------------------------------------------------------------
inline constexpr std::uint8_t INT_ENABLE_RAW_RDY_EN = 0x01;
inline constexpr std::uint8_t INT_STATUS_RAW_DATA_RDY_INT = 0x01;

// --- USER_CTRL --------------------------------------------------------------------------------
inline constexpr std::uint8_t USER_CTRL_I2C_MST_EN = 0x20;  ///< must be 0 for bypass to work

// --- PWR_MGMT_1 -------------------------------------------------------------------------------
inline constexpr std::uint8_t PWR_MGMT_1_H_RESET = 0x80;
inline constexpr std::uint8_t PWR_MGMT_1_SLEEP = 0x40;
inline constexpr std::uint8_t PWR_MGMT_1_CYCLE = 0x20;
inline constexpr std::uint8_t PWR_MGMT_1_CLKSEL_MASK = 0x07;
inline constexpr std::uint8_t CLKSEL_AUTO_PLL = 0x01;  ///< PLL when ready, else internal 20 MHz

// --- Sensitivity (PS-MPU-9250A-01, tables 1 and 2) ----------------------------------------------
/// The g the accelerometer's LSB/g sensitivity is stated in (standard gravity) [m/s^2].
inline constexpr double STANDARD_GRAVITY_MPS2 = 9.80665;
inline constexpr double ACCEL_LSB_PER_G_2G = 16384.0;
inline constexpr double GYRO_LSB_PER_DPS_250 = 131.0;
inline constexpr double GYRO_LSB_PER_DPS_500 = 65.5;
inline constexpr double GYRO_LSB_PER_DPS_1000 = 32.8;
inline constexpr double GYRO_LSB_PER_DPS_2000 = 16.4;
inline constexpr double TEMP_LSB_PER_DEGC = 333.87;  ///< TEMP_degC = TEMP_OUT / 333.87 + 21
inline constexpr double TEMP_ROOM_DEGC = 21.0;

/// Start-up time for register read/write after a reset (PS table 7; the brief's 100 ms).
inline constexpr int RESET_WAIT_MS = 100;

}  // namespace reckon::hw::mpu9250
