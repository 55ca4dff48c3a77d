#include "common/hw/sx127x/sx1276_emulator.hpp"

#include "common/hw/hw_error.hpp"
#include "common/hw/sx127x/sx127x_registers.hpp"
#include "common/wire/lora_airtime.hpp"

#include <algorithm>
#include <cmath>

namespace reckon::hw {

using namespace sx127x;
using std::chrono::nanoseconds;

namespace {

constexpr nanoseconds kMinResetPulse = std::chrono::microseconds(100);
// How long one real wait on the air socket lasts before the clock is consulted again: short, so
// that a ManualClock (which does not move while we wait) costs little real time.
constexpr nanoseconds kAirPollSlice = std::chrono::milliseconds(10);

/// `start` + `airtime_ns` without overflowing (the air time comes from a datagram).
nanoseconds end_of(nanoseconds start, std::uint64_t airtime_ns) {
    const auto room = static_cast<std::uint64_t>(nanoseconds::max().count() - std::max(start.count(), std::int64_t{0}));
    return airtime_ns >= room ? nanoseconds::max() : start + nanoseconds(static_cast<std::int64_t>(airtime_ns));
}

}  // namespace

Sx1276Emulator::Sx1276Emulator(Clock& clock, VirtualAir* air, LinkModel link)
    : clock_(clock), air_(air), link_(link), rng_(link.seed), dio0_(*this), reset_(*this) {
    reset_registers();
}

void Sx1276Emulator::set_link(const LinkModel& link) {
    link_ = link;
    rng_.seed(link.seed);
}

void Sx1276Emulator::reset_registers() {
    regs_.fill(0x00);
    fifo_.fill(0x00);
    // Reset values (datasheet table 41, LoRa column where it differs from FSK).
    regs_[RegOpMode] = 0x09;  // FSK, LowFrequencyModeOn, standby
    regs_[RegFrfMsb] = 0x6C;
    regs_[RegFrfMid] = 0x80;
    regs_[RegFrfLsb] = 0x00;
    regs_[RegPaConfig] = 0x4F;
    regs_[RegPaRamp] = 0x09;
    regs_[RegOcp] = 0x2B;
    regs_[RegLna] = 0x20;
    regs_[RegFifoTxBaseAddr] = 0x80;
    regs_[RegFifoRxBaseAddr] = 0x00;
    regs_[RegModemConfig1] = 0x72;
    regs_[RegModemConfig2] = 0x70;
    regs_[RegSymbTimeoutLsb] = 0x64;
    regs_[RegPreambleMsb] = 0x00;
    regs_[RegPreambleLsb] = 0x08;
    regs_[RegPayloadLength] = 0x01;
    regs_[RegMaxPayloadLength] = 0xFF;
    regs_[RegModemConfig3] = 0x04;
    regs_[RegDetectOptimize] = 0xC3;
    regs_[RegInvertIQ] = 0x27;
    regs_[RegDetectionThreshold] = 0x0A;
    regs_[RegSyncWord] = 0x12;
    regs_[RegVersion] = kVersionSx1276;
    regs_[RegPaDac] = PaDacDefault;
    rx_write_ptr_ = 0;
    tx_pending_ = false;
    cad_pending_ = false;
    carriers_.clear();
    rx_backlog_.clear();
    dio0_level_ = false;
    ++resets_;
}

std::uint8_t Sx1276Emulator::mode() const { return regs_[RegOpMode] & OpModeModeMask; }
bool Sx1276Emulator::lora_mode() const { return (regs_[RegOpMode] & OpModeLongRangeMode) != 0; }

double Sx1276Emulator::uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

std::error_code Sx1276Emulator::transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) {
    if (tx.size() != rx.size()) return std::make_error_code(std::errc::invalid_argument);
    if (tx.empty()) return {};
    if (fault_ == Sx1276Fault::no_chip) {
        std::fill(rx.begin(), rx.end(), std::uint8_t{0});
        return {};
    }
    progress();
    const bool write = (tx[0] & 0x80) != 0;
    std::uint8_t reg = tx[0] & 0x7F;
    rx[0] = 0x00;
    for (std::size_t i = 1; i < tx.size(); ++i) {
        if (write)
            write_register(reg, tx[i]);
        else
            rx[i] = read_register(reg);
        // Bursts auto-increment the address, except on RegFifo, which walks the FIFO instead.
        if (reg != RegFifo) reg = static_cast<std::uint8_t>((reg + 1) & 0x7F);
    }
    update_dio0();
    return {};
}

std::uint8_t Sx1276Emulator::read_register(std::uint8_t reg) {
    if (reg == RegFifo) {
        const std::uint8_t v = fifo_[regs_[RegFifoAddrPtr]];
        regs_[RegFifoAddrPtr] = static_cast<std::uint8_t>(regs_[RegFifoAddrPtr] + 1);
        return v;
    }
    if (reg == RegRssiValue) {
        const bool lf = own_parameters().frequency_hz < kLfBandLimitHz;
        const double v = link_.noise_floor_dbm - (lf ? kRssiOffsetLf : kRssiOffsetHf);
        return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
    return regs_[reg];
}

void Sx1276Emulator::write_register(std::uint8_t reg, std::uint8_t value) {
    write_log_.push_back({reg, value});
    switch (reg) {
        case RegFifo:
            fifo_[regs_[RegFifoAddrPtr]] = value;
            regs_[RegFifoAddrPtr] = static_cast<std::uint8_t>(regs_[RegFifoAddrPtr] + 1);
            return;
        case RegOpMode: set_op_mode(value); return;
        case RegIrqFlags: regs_[RegIrqFlags] = static_cast<std::uint8_t>(regs_[RegIrqFlags] & ~value); return;
        // Read-only registers.
        case RegFifoRxCurrentAddr:
        case RegRxNbBytes:
        case RegModemStat:
        case RegPktSnrValue:
        case RegPktRssiValue:
        case RegRssiValue:
        case RegHopChannel:
        case RegVersion: return;
        default: regs_[reg] = value; return;
    }
}

void Sx1276Emulator::set_op_mode(std::uint8_t value) {
    const std::uint8_t old = regs_[RegOpMode];
    std::uint8_t next = value;
    // LongRangeMode can only be changed while the chip sleeps.
    if ((old & OpModeModeMask) != ModeSleep)
        next = static_cast<std::uint8_t>((next & ~OpModeLongRangeMode) | (old & OpModeLongRangeMode));
    regs_[RegOpMode] = next;
    const std::uint8_t m = next & OpModeModeMask;
    if (m == (old & OpModeModeMask)) return;

    // Leaving TX or CAD early (the driver's timeout path) abandons the operation.
    tx_pending_ = false;
    cad_pending_ = false;
    if (m == ModeSleep) fifo_.fill(0x00);  // the FIFO is not retained in sleep
    if (!lora_mode()) return;

    const nanoseconds now = clock_.now();
    if (m == ModeTx) {
        tx_frame_ = own_parameters();
        tx_frame_.kind = AirFrame::Kind::frame;
        const std::uint8_t len = regs_[RegPayloadLength];
        tx_frame_.payload.resize(len);
        for (std::uint8_t i = 0; i < len; ++i)
            tx_frame_.payload[i] = fifo_[static_cast<std::uint8_t>(regs_[RegFifoTxBaseAddr] + i)];
        tx_pending_ = true;
        tx_end_ = now + nanoseconds(tx_frame_.airtime_ns);
        if (fault_ == Sx1276Fault::tx_never_completes) tx_end_ = nanoseconds::max();
        if (air_) {
            AirFrame carrier = tx_frame_;
            carrier.kind = AirFrame::Kind::carrier;
            carrier.payload.clear();
            air_->send(carrier);
        }
    } else if (m == ModeRxContinuous) {
        rx_write_ptr_ = regs_[RegFifoRxBaseAddr];
    } else if (m == ModeCad) {
        const AirFrame p = own_parameters();
        // A CAD listens for about one symbol and then correlates: (2^SF + 32) / BW.
        cad_pending_ = true;
        cad_start_ = now;
        cad_end_ = now + seconds_to_ns((std::ldexp(1.0, p.spreading_factor) + 32.0) / p.bandwidth_hz);
    }
}

AirFrame Sx1276Emulator::own_parameters() const {
    AirFrame f;
    const std::uint32_t frf = (std::uint32_t{regs_[RegFrfMsb]} << 16) | (std::uint32_t{regs_[RegFrfMid]} << 8) | regs_[RegFrfLsb];
    f.frequency_hz = static_cast<std::uint32_t>(std::llround(frf * kFxoscHz / 524288.0));
    const int bw_code = std::min(regs_[RegModemConfig1] >> ModemConfig1BwShift, 9);
    const int cr_code = std::clamp((regs_[RegModemConfig1] >> ModemConfig1CodingRateShift) & 0x07, 1, 4);
    const int sf = std::clamp(regs_[RegModemConfig2] >> ModemConfig2SpreadingFactorShift, 6, 12);
    f.spreading_factor = static_cast<std::uint8_t>(sf);
    f.bandwidth_hz = static_cast<std::uint32_t>(std::llround(kBandwidthsHz[bw_code]));
    f.coding_rate_denominator = static_cast<std::uint8_t>(cr_code + 4);
    f.sync_word = regs_[RegSyncWord];
    f.crc_on = (regs_[RegModemConfig2] & ModemConfig2RxPayloadCrcOn) != 0;
    // At SF6 the modem has no explicit header, whatever the bit says.
    f.implicit_header = (regs_[RegModemConfig1] & ModemConfig1ImplicitHeaderModeOn) != 0 || sf == 6;

    LoraModulation mod;
    mod.spreading_factor = sf;
    mod.bandwidth_hz = kBandwidthsHz[bw_code];
    mod.coding_rate_denominator = cr_code + 4;
    mod.preamble_symbols = std::max(6, (int{regs_[RegPreambleMsb]} << 8) | regs_[RegPreambleLsb]);
    mod.explicit_header = !f.implicit_header;
    mod.crc_on = f.crc_on;
    mod.low_data_rate_optimize = (regs_[RegModemConfig3] & ModemConfig3LowDataRateOptimize) != 0;
    f.airtime_ns = static_cast<std::uint64_t>(seconds_to_ns(time_on_air_s(mod, regs_[RegPayloadLength])).count());
    return f;
}

bool Sx1276Emulator::matches(const AirFrame& f) const {
    const AirFrame me = own_parameters();
    const double df = std::abs(static_cast<double>(f.frequency_hz) - static_cast<double>(me.frequency_hz));
    if (df > me.bandwidth_hz / 4.0) return false;
    if (f.spreading_factor != me.spreading_factor || f.bandwidth_hz != me.bandwidth_hz) return false;
    if (f.sync_word != me.sync_word || f.implicit_header != me.implicit_header) return false;
    // With an explicit header the receiver learns the coding rate from the header.
    if (me.implicit_header && f.coding_rate_denominator != me.coding_rate_denominator) return false;
    return true;
}

void Sx1276Emulator::progress() {
    const nanoseconds now = clock_.now();
    if (tx_pending_ && now >= tx_end_) {
        tx_pending_ = false;
        regs_[RegOpMode] = static_cast<std::uint8_t>((regs_[RegOpMode] & ~OpModeModeMask) | ModeStdby);
        raise_irq(IrqTxDone);
        ++frames_tx_;
        if (air_) air_->send(tx_frame_);
    }
    if (air_) {
        for (std::size_t i = 0; i < kMaxDatagramsPerStep; ++i) {
            auto f = air_->receive(nanoseconds(0));
            if (!f) break;
            handle(*f);
        }
    }
    if (cad_pending_ && now >= cad_end_) {
        cad_pending_ = false;
        regs_[RegOpMode] = static_cast<std::uint8_t>((regs_[RegOpMode] & ~OpModeModeMask) | ModeStdby);
        bool detected = false;
        for (const Carrier& c : carriers_) {
            if (c.heard_at <= cad_end_ && c.ends_at >= cad_start_ && matches(c.frame)) detected = true;
        }
        raise_irq(static_cast<std::uint8_t>(IrqCadDone | (detected ? IrqCadDetected : 0)));
    }
    deliver_backlog();
    // Forget transmissions that are over.
    std::erase_if(carriers_, [&](const Carrier& c) { return c.ends_at < now; });
    update_dio0();
}

void Sx1276Emulator::handle(const AirFrame& f) {
    if (f.kind == AirFrame::Kind::carrier) {
        if (carriers_.size() >= kMaxCarriers) {
            carriers_.erase(carriers_.begin());  // the oldest heard
            carriers_dropped_.fetch_add(1, std::memory_order_relaxed);
        }
        const nanoseconds now = clock_.now();
        carriers_.push_back({f, now, end_of(now, f.airtime_ns)});
        return;
    }
    // The frame ends its transmission.
    std::erase_if(carriers_, [&](const Carrier& c) {
        return c.frame.frequency_hz == f.frequency_hz && c.frame.spreading_factor == f.spreading_factor &&
               c.frame.airtime_ns == f.airtime_ns;
    });
    if (!lora_mode() || mode() != ModeRxContinuous || !matches(f)) return;
    if (uniform() < link_.loss_probability) {
        ++frames_lost_;
        return;
    }
    if (rx_backlog_.size() >= kMaxRxBacklog) {
        rx_backlog_.pop_front();
        rx_backlog_dropped_.fetch_add(1, std::memory_order_relaxed);
    }
    rx_backlog_.push_back(f);
    deliver_backlog();
}

void Sx1276Emulator::deliver_backlog() {
    // Datagrams that queued up while the host was busy elsewhere reach us together; on air they
    // were a time on air apart and the host serviced each RxDone in between. So hand them over
    // one at a time: the next once the host has cleared RxDone.
    if (rx_backlog_.empty() || !lora_mode() || mode() != ModeRxContinuous || (regs_[RegIrqFlags] & IrqRxDone)) return;
    const AirFrame f = std::move(rx_backlog_.front());
    rx_backlog_.pop_front();
    deliver(f);
}

void Sx1276Emulator::deliver(const AirFrame& f) {
    std::vector<std::uint8_t> bytes = f.payload;
    // In implicit header mode the receiver takes RegPayloadLength bytes, whatever was sent.
    if (f.implicit_header) bytes.resize(regs_[RegPayloadLength], 0x00);
    const bool crc_present = f.implicit_header ? (regs_[RegModemConfig2] & ModemConfig2RxPayloadCrcOn) != 0 : f.crc_on;
    bool corrupted = false;
    if (uniform() < link_.corruption_probability && !bytes.empty()) {
        bytes[static_cast<std::size_t>(rng_() % bytes.size())] ^= 0x5A;
        corrupted = true;
    }
    const std::uint8_t start = rx_write_ptr_;
    for (std::uint8_t b : bytes) fifo_[rx_write_ptr_++] = b;
    regs_[RegFifoRxCurrentAddr] = start;
    regs_[RegRxNbBytes] = static_cast<std::uint8_t>(bytes.size());
    regs_[RegHopChannel] = crc_present ? HopChannelCrcOnPayload : 0x00;

    const long snr_q = std::clamp(std::lround(link_.snr_db * 4.0), -128L, 127L);
    regs_[RegPktSnrValue] = static_cast<std::uint8_t>(static_cast<std::int8_t>(snr_q));
    const bool lf = own_parameters().frequency_hz < kLfBandLimitHz;
    // Inverse of section 5.5.5: strength = offset + PacketRssi (+ PacketSnr / 4 when SNR < 0).
    double pkt = link_.rssi_dbm - (lf ? kRssiOffsetLf : kRssiOffsetHf);
    if (snr_q < 0) pkt -= static_cast<double>(snr_q) * 0.25;
    regs_[RegPktRssiValue] = static_cast<std::uint8_t>(std::clamp(std::lround(pkt), 0L, 255L));

    std::uint8_t flags = IrqRxDone;
    if (!f.implicit_header) flags |= IrqValidHeader;
    if (corrupted && crc_present) flags |= IrqPayloadCrcError;
    raise_irq(flags);
    ++frames_rx_;
}

void Sx1276Emulator::raise_irq(std::uint8_t flags) {
    regs_[RegIrqFlags] = static_cast<std::uint8_t>(regs_[RegIrqFlags] | (flags & ~regs_[RegIrqFlagsMask]));
    update_dio0();
}

void Sx1276Emulator::update_dio0() {
    std::uint8_t source = 0;
    switch (regs_[RegDioMapping1] & DioMapping1Dio0Mask) {
        case Dio0RxDone: source = IrqRxDone; break;
        case Dio0TxDone: source = IrqTxDone; break;
        case Dio0CadDone: source = IrqCadDone; break;
        default: source = 0; break;
    }
    const bool level = (regs_[RegIrqFlags] & source) != 0;
    if (level && !dio0_level_) ++dio0_edges_;
    dio0_level_ = level;
}

bool Sx1276Emulator::wait_dio0(nanoseconds timeout) {
    const auto consume = [&] {
        if (dio0_edges_ == 0) return false;
        --dio0_edges_;
        return true;
    };
    if (fault_ == Sx1276Fault::no_chip) {
        clock_.sleep_for(timeout);
        return false;
    }
    progress();
    if (consume()) return true;
    const nanoseconds deadline = clock_.now() + timeout;
    for (;;) {
        const nanoseconds now = clock_.now();
        if (now >= deadline) return false;
        const nanoseconds left = deadline - now;
        if (tx_pending_ || cad_pending_) {
            const nanoseconds due = tx_pending_ ? tx_end_ : cad_end_;
            // Sleep to the end of the operation if it comes within the timeout, else to the timeout.
            clock_.sleep_for(due <= deadline ? due - now : left);
            progress();
            if (consume()) return true;
            if (due > deadline) return false;
            continue;
        }
        if (air_ && lora_mode() && mode() == ModeRxContinuous) {
            if (auto f = air_->receive(std::min(left, kAirPollSlice))) {
                handle(*f);
                progress();
                if (consume()) return true;
                continue;
            }
            progress();
            if (consume()) return true;
            // A clock that did not move while we waited in real time is a ManualClock: let the
            // rest of the timeout pass at once rather than spin.
            if (clock_.now() == now) clock_.sleep_for(left);
            continue;
        }
        // Nothing that could raise DIO0 is going on.
        clock_.sleep_for(left);
        progress();
        return consume();
    }
}

std::error_code Sx1276Emulator::Dio0Line::set(bool) { return make_error_code(Errc::wrong_direction); }

std::error_code Sx1276Emulator::Dio0Line::get(bool& high) {
    if (e_.fault_ != Sx1276Fault::no_chip) e_.progress();
    high = e_.dio0_level_;
    return {};
}

std::error_code Sx1276Emulator::Dio0Line::wait_edge(nanoseconds timeout, bool& fired) {
    fired = e_.wait_dio0(timeout);
    return {};
}

std::error_code Sx1276Emulator::ResetLine::set(bool high) {
    const nanoseconds now = e_.clock_.now();
    if (!high && e_.reset_level_) e_.reset_low_since_ = now;
    if (high && !e_.reset_level_ && now - e_.reset_low_since_ >= kMinResetPulse && e_.fault_ != Sx1276Fault::no_chip)
        e_.reset_registers();
    e_.reset_level_ = high;
    return {};
}

std::error_code Sx1276Emulator::ResetLine::get(bool& high) {
    high = e_.reset_level_;
    return {};
}

std::error_code Sx1276Emulator::ResetLine::wait_edge(nanoseconds, bool& fired) {
    fired = false;
    return make_error_code(Errc::wrong_direction);
}

}  // namespace reckon::hw
