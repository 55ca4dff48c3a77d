#pragma once

// SX1276/77/78/79 register map in LoRa mode (Semtech datasheet rev. 7, section 6.4), with the
// datasheet's names. Only what the driver and the emulator use is listed.

#include <cstddef>
#include <cstdint>

namespace reckon::hw::sx127x {

// --- Registers -------------------------------------------------------------------------------
inline constexpr std::uint8_t RegFifo = 0x00;
inline constexpr std::uint8_t RegOpMode = 0x01;
inline constexpr std::uint8_t RegFrfMsb = 0x06;
inline constexpr std::uint8_t RegFrfMid = 0x07;
inline constexpr std::uint8_t RegFrfLsb = 0x08;
inline constexpr std::uint8_t RegPaConfig = 0x09;
inline constexpr std::uint8_t RegPaRamp = 0x0A;
inline constexpr std::uint8_t RegOcp = 0x0B;
inline constexpr std::uint8_t RegLna = 0x0C;
inline constexpr std::uint8_t RegFifoAddrPtr = 0x0D;
inline constexpr std::uint8_t RegFifoTxBaseAddr = 0x0E;
inline constexpr std::uint8_t RegFifoRxBaseAddr = 0x0F;
inline constexpr std::uint8_t RegFifoRxCurrentAddr = 0x10;
inline constexpr std::uint8_t RegIrqFlagsMask = 0x11;
inline constexpr std::uint8_t RegIrqFlags = 0x12;
inline constexpr std::uint8_t RegRxNbBytes = 0x13;
inline constexpr std::uint8_t RegModemStat = 0x18;
inline constexpr std::uint8_t RegPktSnrValue = 0x19;
inline constexpr std::uint8_t RegPktRssiValue = 0x1A;
inline constexpr std::uint8_t RegRssiValue = 0x1B;
inline constexpr std::uint8_t RegHopChannel = 0x1C;
inline constexpr std::uint8_t RegModemConfig1 = 0x1D;
inline constexpr std::uint8_t RegModemConfig2 = 0x1E;
inline constexpr std::uint8_t RegSymbTimeoutLsb = 0x1F;
inline constexpr std::uint8_t RegPreambleMsb = 0x20;
inline constexpr std::uint8_t RegPreambleLsb = 0x21;
inline constexpr std::uint8_t RegPayloadLength = 0x22;
inline constexpr std::uint8_t RegMaxPayloadLength = 0x23;
inline constexpr std::uint8_t RegModemConfig3 = 0x26;
inline constexpr std::uint8_t RegDetectOptimize = 0x31;
inline constexpr std::uint8_t RegInvertIQ = 0x33;
inline constexpr std::uint8_t RegDetectionThreshold = 0x37;
inline constexpr std::uint8_t RegSyncWord = 0x39;
inline constexpr std::uint8_t RegDioMapping1 = 0x40;
inline constexpr std::uint8_t RegDioMapping2 = 0x41;
inline constexpr std::uint8_t RegVersion = 0x42;
inline constexpr std::uint8_t RegPaDac = 0x4D;

/// RegVersion of every SX1276/77/78/79 silicon revision in the field.
inline constexpr std::uint8_t kVersionSx1276 = 0x12;

// --- RegOpMode -------------------------------------------------------------------------------
inline constexpr std::uint8_t OpModeLongRangeMode = 0x80;  ///< 1 = LoRa (changeable only in sleep)
inline constexpr std::uint8_t OpModeAccessSharedReg = 0x40;
inline constexpr std::uint8_t OpModeLowFrequencyModeOn = 0x08;  ///< access to the LF-band registers
inline constexpr std::uint8_t OpModeModeMask = 0x07;
inline constexpr std::uint8_t ModeSleep = 0x00;
inline constexpr std::uint8_t ModeStdby = 0x01;
inline constexpr std::uint8_t ModeFsTx = 0x02;
inline constexpr std::uint8_t ModeTx = 0x03;
inline constexpr std::uint8_t ModeFsRx = 0x04;
inline constexpr std::uint8_t ModeRxContinuous = 0x05;
inline constexpr std::uint8_t ModeRxSingle = 0x06;
inline constexpr std::uint8_t ModeCad = 0x07;

// --- RegPaConfig / RegPaDac / RegOcp ---------------------------------------------------------
inline constexpr std::uint8_t PaConfigPaSelect = 0x80;  ///< 1 = PA_BOOST pin, 0 = RFO pin
inline constexpr unsigned PaConfigMaxPowerShift = 4;    ///< Pmax = 10.8 + 0.6 MaxPower dBm (RFO)
inline constexpr std::uint8_t PaConfigOutputPowerMask = 0x0F;
inline constexpr std::uint8_t PaDacDefault = 0x84;
inline constexpr std::uint8_t PaDacHighPower = 0x87;  ///< +20 dBm on PA_BOOST
inline constexpr std::uint8_t OcpOn = 0x20;
inline constexpr std::uint8_t OcpTrimMask = 0x1F;

// --- RegLna ----------------------------------------------------------------------------------
inline constexpr std::uint8_t LnaGainG1 = 0x20;      ///< maximum gain (bits 7-5 = 001)
inline constexpr std::uint8_t LnaBoostHfOn = 0x03;   ///< 150 % LNA current on the HF port

// --- RegIrqFlags / RegIrqFlagsMask -----------------------------------------------------------
inline constexpr std::uint8_t IrqRxTimeout = 0x80;
inline constexpr std::uint8_t IrqRxDone = 0x40;
inline constexpr std::uint8_t IrqPayloadCrcError = 0x20;
inline constexpr std::uint8_t IrqValidHeader = 0x10;
inline constexpr std::uint8_t IrqTxDone = 0x08;
inline constexpr std::uint8_t IrqCadDone = 0x04;
inline constexpr std::uint8_t IrqFhssChangeChannel = 0x02;
inline constexpr std::uint8_t IrqCadDetected = 0x01;
inline constexpr std::uint8_t IrqAll = 0xFF;

// --- RegHopChannel ---------------------------------------------------------------------------
inline constexpr std::uint8_t HopChannelCrcOnPayload = 0x40;  ///< CRC flag of the received header

// --- RegModemConfig1 -------------------------------------------------------------------------
inline constexpr unsigned ModemConfig1BwShift = 4;          ///< bits 7-4: Bw code 0..9
inline constexpr unsigned ModemConfig1CodingRateShift = 1;  ///< bits 3-1: 1..4 = 4/5..4/8
inline constexpr std::uint8_t ModemConfig1ImplicitHeaderModeOn = 0x01;

// --- RegModemConfig2 -------------------------------------------------------------------------
inline constexpr unsigned ModemConfig2SpreadingFactorShift = 4;  ///< bits 7-4: SF 6..12
inline constexpr std::uint8_t ModemConfig2TxContinuousMode = 0x08;
inline constexpr std::uint8_t ModemConfig2RxPayloadCrcOn = 0x04;
inline constexpr std::uint8_t ModemConfig2SymbTimeoutMsbMask = 0x03;

// --- RegModemConfig3 -------------------------------------------------------------------------
inline constexpr std::uint8_t ModemConfig3LowDataRateOptimize = 0x08;
inline constexpr std::uint8_t ModemConfig3AgcAutoOn = 0x04;

// --- RegDetectOptimize / RegDetectionThreshold (SF6 needs its own values) ---------------------
inline constexpr std::uint8_t DetectOptimizeMask = 0x07;
inline constexpr std::uint8_t DetectOptimizeSf7To12 = 0x03;
inline constexpr std::uint8_t DetectOptimizeSf6 = 0x05;
inline constexpr std::uint8_t DetectionThresholdSf7To12 = 0x0A;
inline constexpr std::uint8_t DetectionThresholdSf6 = 0x0C;

// --- RegSyncWord -----------------------------------------------------------------------------
inline constexpr std::uint8_t SyncWordPrivate = 0x12;
inline constexpr std::uint8_t SyncWordLoRaWanPublic = 0x34;

// --- RegDioMapping1: Dio0Mapping in bits 7-6 (LoRa mode, table 18) ---------------------------
inline constexpr unsigned DioMapping1Dio0Shift = 6;
inline constexpr std::uint8_t DioMapping1Dio0Mask = 0xC0;
inline constexpr std::uint8_t Dio0RxDone = 0x00;
inline constexpr std::uint8_t Dio0TxDone = 0x40;
inline constexpr std::uint8_t Dio0CadDone = 0x80;

// --- Constants -------------------------------------------------------------------------------
inline constexpr double kFxoscHz = 32e6;             ///< crystal; Fstep = Fxosc / 2^19 = 61.035 Hz
inline constexpr double kLfBandLimitHz = 525e6;      ///< below this the LF port (bands 2 and 3) is used
inline constexpr int kRssiOffsetHf = -157;           ///< section 5.5.5, HF port
inline constexpr int kRssiOffsetLf = -164;           ///< section 5.5.5, LF port
inline constexpr std::size_t kFifoSize = 256;

/// Signal bandwidths by RegModemConfig1 Bw code (the exact values: 125 kHz divided down).
inline constexpr double kBandwidthsHz[10] = {125e3 / 16, 125e3 / 12, 125e3 / 8, 125e3 / 6, 125e3 / 4,
                                             125e3 / 3,  125e3 / 2,  125e3,     250e3,     500e3};
/// The nominal figures the datasheet prints (and users type) for the same codes.
inline constexpr unsigned kNominalBandwidthsHz[10] = {7800,  10400, 15600,  20800,  31250,
                                                      41700, 62500, 125000, 250000, 500000};

}  // namespace reckon::hw::sx127x
