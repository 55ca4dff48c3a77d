// A deterministic stand-in for libFuzzer's driver in builds without clang (gcc, CI): feeds the
// fuzz target valid v1 frames, their mutations (bit flips, truncations, splices, random bytes)
// from a fixed seed. It finds crashes only along these paths; the clang build explores.
#include "common/wire/v1_frame.hpp"
#include "common/wire/v1_messages.hpp"
#include "common/wire/v1_position.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
    using namespace reckon::wire::v1;
    const long runs = argc > 1 ? std::strtol(argv[1], nullptr, 10) : 20000;
    if (runs <= 0) {
        std::fprintf(stderr, "usage: %s [RUNS > 0]\n", argv[0]);
        return 2;
    }
    PositionBatch b;
    b.track_id = 5;
    for (std::uint32_t k = 0; k < 12; ++k) b.fixes.push_back({100 * k + 7, static_cast<std::int32_t>(140 * k), -3, static_cast<std::int32_t>(k % 3), static_cast<std::uint8_t>(k), k % 4 == 0});
    StatusReport s;
    s.battery_percent = 50;
    s.queue_depth = 300;
    StatusReport disturbed = s;
    disturbed.mag = MagStatus{true, 123456};
    const reckon::wire::AesKey key{1};
    std::vector<std::vector<std::uint8_t>> seeds = {
        encode_position_batch(b), encode_status(s), encode_status(disturbed), encode_command({3, CommandCode::set_fix_interval, 500}), encode_ack({3, AckResult::done}),
        seal_frame(FrameType::position_batch, 1, 70000, encode_position_batch(b), key),
        seal_frame(FrameType::command, 2, 1, encode_command({1, CommandCode::stop_recording, 0}), key),
    };
    std::mt19937 rng(1);
    for (long i = 0; i < runs; ++i) {
        std::vector<std::uint8_t> in = seeds[rng() % seeds.size()];
        switch (rng() % 4) {
            case 0: for (int f = 0, n = 1 + static_cast<int>(rng() % 3); f < n && !in.empty(); ++f) in[rng() % in.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8)); break;
            case 1: in.resize(rng() % (in.size() + 1)); break;
            case 2: { const auto& o = seeds[rng() % seeds.size()]; in.insert(in.end(), o.begin(), o.begin() + static_cast<long>(rng() % (o.size() + 1))); break; }
            default: in.resize(rng() % 64); for (auto& x : in) x = static_cast<std::uint8_t>(rng()); break;
        }
        LLVMFuzzerTestOneInput(in.data(), in.size());
    }
    std::printf("%ld inputs, no failure\n", runs);
    return 0;
}
