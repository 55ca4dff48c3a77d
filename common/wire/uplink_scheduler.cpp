#include "common/wire/uplink_scheduler.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace reckon::wire::v1 {
namespace {

// Statuses may take at most this share of the duty budget: at SF12 in EU868 a status every 30 s
// alone would need four times the 1 % allowance, and position batches must still get through.
constexpr double kStatusDutyShare = 0.25;
// The backlog may take at most this share too (over the same sliding hour): a backlog sent as
// fast as the budget allows would spend the whole hour's allowance in seconds and leave the
// live track nothing. With the statuses' share this leaves the live track at least half.
constexpr double kBacklogDutyShare = 0.25;

/// Raises the newest time recorded for `track` to `t_10ms` (records it if there is none).
void raise_newest(std::map<std::uint16_t, std::uint32_t>& newest, std::uint16_t track, std::uint32_t t_10ms) {
    std::uint32_t& n = newest.try_emplace(track, t_10ms).first->second;
    n = std::max(n, t_10ms);
}

RegionRules share_of(RadioRegion region, double share) {
    RegionRules r = region_rules(region);
    if (r.duty_fraction < 1.0) r.duty_fraction *= share;
    return r;
}

}  // namespace

UplinkScheduler::UplinkScheduler(UplinkSchedulerConfig config)
    : config_(config), budget_(config.region), status_budget_(share_of(config.region, kStatusDutyShare)),
      backlog_budget_(share_of(config.region, kBacklogDutyShare)), next_counter_(config.first_counter) {
    typical_status_airtime_s_ = frame_airtime(encode_status(StatusReport{}).size());
    if (config_.queue_limit == 0) throw std::invalid_argument("uplink scheduler: queue limit must be at least 1 fix");
    if (!(config_.fix_interval_s > 0.0)) throw std::invalid_argument("uplink scheduler: fix interval must be above 0");
    if (!(config_.status_interval_s > 0.0)) throw std::invalid_argument("uplink scheduler: status interval must be above 0");
    if (config_.statuses_until_down < 1) throw std::invalid_argument("uplink scheduler: statuses_until_down must be >= 1");
}

void UplinkScheduler::set_fix_interval(double fix_interval_s) {
    if (!(fix_interval_s > 0.0)) throw std::invalid_argument("uplink scheduler: fix interval must be above 0");
    config_.fix_interval_s = fix_interval_s;
}

std::vector<std::uint64_t> UplinkScheduler::add_fix(std::uint16_t track_id, bool recording, const WireFix& fix) {
    const std::uint64_t id = next_id_++;
    Entry e;
    e.held = {id, track_id, recording, fix};
    e.where = Where::live;
    fixes_.emplace(id, e);
    live_.push_back(id);
    ++fixes_added_;
    return enforce_limit();
}

std::vector<std::uint64_t> UplinkScheduler::restore_fix(const HeldFix& f) {
    if (fixes_.count(f.id)) throw std::invalid_argument("uplink scheduler: fix id " + std::to_string(f.id) + " restored twice");
    Entry e;
    e.held = f;
    e.where = Where::backlog;
    fixes_.emplace(f.id, e);
    backlog_.insert(f.id);
    airtime_cache_.clear();
    ++stats_.fixes_backlogged;
    next_id_ = std::max(next_id_, f.id + 1);
    return enforce_limit();
}

std::vector<std::uint64_t> UplinkScheduler::enforce_limit() {
    std::vector<std::uint64_t> dropped;
    while (fixes_.size() > config_.queue_limit) {
        const auto oldest = fixes_.begin();
        const std::uint64_t id = oldest->first;
        switch (oldest->second.where) {
            case Where::live: live_.erase(std::find(live_.begin(), live_.end(), id)); break;
            case Where::backlog: backlog_.erase(id); break;
            case Where::in_flight: {
                auto& ids = in_flight_.at(oldest->second.counter);
                ids.erase(std::find(ids.begin(), ids.end(), id));
                break;
            }
        }
        fixes_.erase(oldest);
        dropped.push_back(id);
        ++stats_.fixes_dropped;
    }
    if (!dropped.empty()) airtime_cache_.clear();
    return dropped;
}

void UplinkScheduler::queue_ack(const CommandAck& ack) { acks_.push_back(ack); }

std::size_t UplinkScheduler::fixes_unconfirmed() const noexcept {
    std::size_t n = 0;
    for (const auto& [counter, ids] : in_flight_) n += ids.size();
    return n;
}

bool UplinkScheduler::link_up(double now_s) const noexcept {
    std::size_t unanswered = unanswered_expired_;
    for (double t : unanswered_statuses_) {
        if (now_s >= t + config_.answer_timeout_s) ++unanswered;
    }
    return unanswered < static_cast<std::size_t>(config_.statuses_until_down);
}

void UplinkScheduler::on_authentic_downlink() {
    unanswered_statuses_.clear();
    unanswered_expired_ = 0;
}

void UplinkScheduler::to_backlog(std::uint64_t id) {
    Entry& e = fixes_.at(id);
    e.where = Where::backlog;
    backlog_.insert(id);
    airtime_cache_.clear();
    ++stats_.fixes_backlogged;
}

std::vector<std::uint64_t> UplinkScheduler::on_receipt(const Receipt& r) {
    std::vector<std::uint64_t> confirmed;
    if (!highest_sent_) return confirmed;
    const auto newest = receipt_newest_counter(*highest_sent_, r.newest_counter_low);
    if (!newest) return confirmed;
    ++stats_.receipts;
    confirmed_counter_ = std::max(confirmed_counter_.value_or(0), *newest);
    // Frames are heard in the order they were sent, so one the gateway has not accepted although
    // it accepted a later one (or that has fallen out of the 32-frame window) was lost.
    for (auto it = in_flight_.begin(); it != in_flight_.end() && it->first <= *newest;) {
        if (r.shows(*newest, it->first)) {
            for (std::uint64_t id : it->second) {
                const HeldFix& h = fixes_.at(id).held;
                raise_newest(confirmed_time_, h.track_id, h.fix.t_10ms);
                fixes_.erase(id);
                confirmed.push_back(id);
            }
            stats_.fixes_confirmed += it->second.size();
        } else {
            for (std::uint64_t id : it->second) to_backlog(id);
            stats_.fixes_resent += it->second.size();
        }
        it = in_flight_.erase(it);
    }
    return confirmed;
}

// Frames are planned (sized against the budget) in the long form; the compact forms only make
// the frame that goes out shorter, so the plan stays on the safe side.
double UplinkScheduler::frame_airtime(std::size_t payload_bytes) const {
    return time_on_air_s(config_.modulation, envelope_size(config_.node_id) + payload_bytes);
}

// The compact forms, each only when the gateway's reconstruction cannot go wrong:
// - short counter: the gateway places the 8 low bits above the last counter it accepted, which
//   is at least the newest a receipt showed (and below this one), so within 255 of it this is
//   exact;
// - wrapped key time: the gateway places the 16 low bits nearest the newest fix time it stored
//   of the track, which lies between the newest a receipt confirmed and the newest this node
//   sent; within kWrappedTimeReach10ms of both ends that is exact. Never for backlog fixes:
//   a batch that went missing goes again in the long form, whatever the gateway lost meanwhile.
FrameForm UplinkScheduler::compact_form(const PositionBatch& b, bool backlog) const {
    FrameForm form;
    form.short_counter = confirmed_counter_ && next_counter_ - *confirmed_counter_ <= 0xFF;
    const std::uint32_t t = b.fixes.front().t_10ms;
    const auto confirmed = confirmed_time_.find(b.track_id);
    const auto sent = sent_time_.find(b.track_id);
    // Below 2^14 ticks the varint takes 2 bytes too: nothing to gain.
    if (!backlog && t >= 0x4000 && confirmed != confirmed_time_.end() && sent != sent_time_.end()) {
        form.wrapped_time = std::int64_t{t} - confirmed->second <= kWrappedTimeReach10ms &&
                            std::int64_t{sent->second} - t <= kWrappedTimeReach10ms;
    }
    return form;
}

std::optional<double> UplinkScheduler::airtime_of_batch(const std::vector<std::uint64_t>& ids, std::size_t n) const {
    if (n == 0 || n > ids.size()) return std::nullopt;
    const auto key = std::make_pair(ids.front(), n);
    if (const auto it = airtime_cache_.find(key); it != airtime_cache_.end()) return it->second;
    PositionBatch b;
    const HeldFix& first = fixes_.at(ids.front()).held;
    b.track_id = first.track_id;
    b.recording = first.recording;
    for (std::size_t i = 0; i < n; ++i) b.fixes.push_back(fixes_.at(ids[i]).held.fix);
    const std::size_t payload = encode_position_batch(b).size();
    std::optional<double> a;
    if (envelope_size(config_.node_id) + payload <= kMaxFrameSize) a = frame_airtime(payload);
    if (airtime_cache_.size() > 4096) airtime_cache_.clear();
    airtime_cache_.emplace(key, a);
    return a;
}

UplinkScheduler::Candidate UplinkScheduler::run_of(const std::vector<std::uint64_t>& order) const {
    Candidate c;
    for (std::uint64_t id : order) {
        const HeldFix& h = fixes_.at(id).held;
        if (!c.ids.empty()) {
            const HeldFix& first = fixes_.at(c.ids.front()).held;
            const HeldFix& last = fixes_.at(c.ids.back()).held;
            // A batch holds one track with one recording flag, its times strictly increasing.
            if (h.track_id != first.track_id || h.recording != first.recording || h.fix.t_10ms <= last.fix.t_10ms ||
                c.ids.size() >= planner_.max_fixes_per_frame) {
                c.closed = true;
                break;
            }
        }
        c.ids.push_back(id);
    }
    return c;
}

std::size_t UplinkScheduler::batch_size(const Candidate& c, double now_s) const {
    if (c.ids.empty()) return 0;
    const auto airtime_for = [&](std::size_t n) { return airtime_of_batch(c.ids, n); };
    // The planner sizes batches to use 90 % of the duty share; the statuses take theirs first, so
    // it is told the fixes come that much faster (and batches them more).
    const double duty = budget_.rules().duty_fraction;
    double status_share = 0.0;
    if (duty < 1.0) {
        status_share = std::min(kStatusDutyShare, typical_status_airtime_s_ / (config_.status_interval_s * duty));
    }
    const double backlog_share = duty < 1.0 && !backlog_.empty() ? kBacklogDutyShare : 0.0;
    const double interval_s = config_.fix_interval_s * (1.0 - status_share - backlog_share);
    const std::size_t n = planner_.fixes_for_next_frame(c.ids.size(), now_s, interval_s, budget_, airtime_for);
    if (n > 0 || !c.closed) return n;
    // A run that can grow no more (the track or recording flag changes after it, or stored
    // fixes): waiting for the sustainable batch size would wait for ever, so it goes as it is
    // once the budget allows it.
    const double dwell = budget_.rules().max_dwell_s;
    for (std::size_t k = c.ids.size(); k >= 1; --k) {
        const auto a = airtime_for(k);
        if (a && (dwell <= 0.0 || *a <= dwell)) return budget_.can_send(now_s, *a) ? k : 0;
    }
    return 0;
}

std::optional<ScheduledFrame> UplinkScheduler::book(double now_s, FrameType type, std::vector<std::uint8_t> payload,
                                                    FrameForm form) {
    if (exhausted_) return std::nullopt;
    const std::size_t frame = envelope_size(config_.node_id, form.short_counter) + payload.size();
    if (frame > kMaxFrameSize) return std::nullopt;
    const double airtime = time_on_air_s(config_.modulation, frame);
    if (!budget_.can_send(now_s, airtime)) return std::nullopt;
    budget_.record(now_s, airtime);
    ScheduledFrame f;
    f.type = type;
    f.counter = next_counter_;
    f.form = form;
    f.payload = std::move(payload);
    f.airtime_s = airtime;
    highest_sent_ = next_counter_;
    if (next_counter_ == std::numeric_limits<std::uint32_t>::max()) {
        exhausted_ = true;  // the last counter of this key: the node needs a new key
    } else {
        ++next_counter_;
    }
    ++stats_.frames_sent;
    return f;
}

std::optional<ScheduledFrame> UplinkScheduler::poll(double now_s, const StatusReport& status) {
    if (exhausted_) return std::nullopt;
    const bool up = link_up(now_s);
    if (!up && !live_.empty()) {
        // Kept while the link is down: when it returns these are backlog, sent oldest first
        // beside the fixes made from then on.
        for (std::uint64_t id : live_) to_backlog(id);
        live_.clear();
    }

    // 1. Acks first: the gateway repeats a command until it hears the ack.
    if (!acks_.empty()) {
        auto f = book(now_s, FrameType::command_ack, encode_ack(acks_.front()));
        if (!f) return std::nullopt;
        acks_.pop_front();
        ++stats_.acks_sent;
        return f;
    }

    // 2. Status: every status interval, as a probe while the link is down, and at once when many
    // frames wait for a receipt; but in at most kStatusDutyShare of the duty budget (a status
    // that does not fit its share waits, and position batches go meanwhile).
    const bool periodic = now_s - last_status_s_ >= config_.status_interval_s;
    const bool for_receipt = up && batch_since_status_ && in_flight_.size() >= config_.unconfirmed_frames_for_status;
    std::vector<std::uint8_t> status_payload;
    if (periodic || for_receipt) {
        // Encoded only when one is due: poll runs on every tick of the node.
        StatusReport s = status;
        s.queue_depth = static_cast<std::uint32_t>(std::min<std::size_t>(queue_depth(), std::numeric_limits<std::uint32_t>::max()));
        status_payload = encode_status(s);
    }
    if ((periodic || for_receipt) && status_budget_.can_send(now_s, frame_airtime(status_payload.size()))) {
        auto f = book(now_s, FrameType::status, std::move(status_payload));
        if (!f) return std::nullopt;
        status_budget_.record(now_s, f->airtime_s);
        last_status_s_ = now_s;
        batch_since_status_ = false;
        unanswered_statuses_.push_back(now_s);
        // Bounded while the link stays down: statuses past their timeout become a count.
        while (unanswered_statuses_.size() > static_cast<std::size_t>(config_.statuses_until_down) &&
               now_s >= unanswered_statuses_.front() + config_.answer_timeout_s) {
            unanswered_statuses_.pop_front();
            ++unanswered_expired_;
        }
        ++stats_.statuses_sent;
        return f;
    }
    if (!up) return std::nullopt;  // while down only probes go out

    // 3. A position batch, live or backlog; when both are ready they take turns, so a draining
    // backlog never starves the live track and the live track never stalls the backlog.
    const std::vector<std::uint64_t> live_order(live_.begin(), live_.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(live_.size(), planner_.max_fixes_per_frame + 1)));
    std::vector<std::uint64_t> backlog_order;
    for (auto it = backlog_.begin(); it != backlog_.end() && backlog_order.size() <= planner_.max_fixes_per_frame; ++it) backlog_order.push_back(*it);
    Candidate live = run_of(live_order);
    // When fixes stop coming (a dead IMU, a stopped node) the live run would wait for ever for
    // the batch size the planner wants: after two silent fix periods it goes as it is.
    if (fixes_added_ != fixes_added_seen_) {
        fixes_added_seen_ = fixes_added_;
        last_fix_seen_s_ = now_s;
    }
    if (now_s - last_fix_seen_s_ >= 2.0 * config_.fix_interval_s) live.closed = true;
    Candidate backlog = run_of(backlog_order);
    backlog.closed = true;  // nothing joins the backlog while the link is up
    const std::size_t n_live = batch_size(live, now_s);
    std::size_t n_backlog = batch_size(backlog, now_s);
    if (n_backlog > 0 && !backlog_budget_.can_send(now_s, *airtime_of_batch(backlog.ids, n_backlog))) n_backlog = 0;
    if (n_live == 0 && n_backlog == 0) return std::nullopt;
    const bool use_backlog = n_live == 0 || (n_backlog > 0 && !last_batch_backlog_);
    const Candidate& c = use_backlog ? backlog : live;
    const std::size_t n = use_backlog ? n_backlog : n_live;

    PositionBatch b;
    const HeldFix& first = fixes_.at(c.ids.front()).held;
    b.track_id = first.track_id;
    b.recording = first.recording;
    for (std::size_t i = 0; i < n; ++i) b.fixes.push_back(fixes_.at(c.ids[i]).held.fix);
    const FrameForm form = compact_form(b, use_backlog);
    b.key_time_wrapped = form.wrapped_time;
    auto f = book(now_s, FrameType::position_batch, encode_position_batch(b), form);
    if (!f) return std::nullopt;
    if (form.short_counter) ++stats_.short_counter_frames;
    if (form.wrapped_time) ++stats_.wrapped_time_frames;
    raise_newest(sent_time_, b.track_id, b.fixes.back().t_10ms);
    if (use_backlog) backlog_budget_.record(now_s, f->airtime_s);
    std::vector<std::uint64_t> ids(c.ids.begin(), c.ids.begin() + static_cast<std::ptrdiff_t>(n));
    for (std::uint64_t id : ids) {
        Entry& e = fixes_.at(id);
        e.where = Where::in_flight;
        e.counter = f->counter;
        if (use_backlog) backlog_.erase(id);
    }
    if (!use_backlog) live_.erase(live_.begin(), live_.begin() + static_cast<std::ptrdiff_t>(n));
    in_flight_.emplace(f->counter, std::move(ids));
    airtime_cache_.clear();
    f->fixes = n;
    f->backlog = use_backlog;
    last_batch_backlog_ = use_backlog;
    batch_since_status_ = true;
    ++stats_.batches_sent;
    if (use_backlog) ++stats_.backlog_batches_sent;
    stats_.fixes_sent += n;
    return f;
}

}  // namespace reckon::wire::v1
