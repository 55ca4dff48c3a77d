// A deterministic stand-in for libFuzzer's driver in builds without clang (gcc, CI), for the
// fuzz targets whose seeds are files (tests/fuzz/corpus/<target>/): it feeds each seed as it is,
// then RUNS mutations of them (bit flips, byte changes, truncations, splices, inserted bytes,
// random bytes) from a fixed seed. It finds crashes only along these paths; clang explores.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

std::vector<std::uint8_t> mutate(std::vector<std::uint8_t> in, const std::vector<std::vector<std::uint8_t>>& seeds,
                                 std::mt19937& rng) {
    const auto pick = [&rng](std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng() % n); };
    switch (rng() % 6) {
        case 0:
            for (int f = 0, n = 1 + static_cast<int>(rng() % 4); f < n && !in.empty(); ++f) {
                in[pick(in.size())] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
            }
            break;
        case 1:
            // Bytes that parsers treat specially: quotes, separators, NUL, high bytes, digits.
            for (int f = 0, n = 1 + static_cast<int>(rng() % 4); f < n && !in.empty(); ++f) {
                static constexpr char kSpecial[] = "\"\\/,.%?&=#\r\n\0\xff\xc3\x80-+e9{}[]:";
                in[pick(in.size())] = static_cast<std::uint8_t>(kSpecial[pick(sizeof kSpecial - 1)]);
            }
            break;
        case 2: in.resize(pick(in.size() + 1)); break;
        case 3: {
            const auto& other = seeds[pick(seeds.size())];
            const std::size_t from = pick(other.size() + 1), at = pick(in.size() + 1);
            in.insert(in.begin() + static_cast<long>(at), other.begin() + static_cast<long>(from), other.end());
            break;
        }
        case 4: {
            const std::size_t at = pick(in.size() + 1), n = 1 + pick(16);
            std::vector<std::uint8_t> bytes(n);
            for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
            in.insert(in.begin() + static_cast<long>(at), bytes.begin(), bytes.end());
            break;
        }
        default:
            in.resize(pick(256));
            for (auto& b : in) b = static_cast<std::uint8_t>(rng());
            break;
    }
    return in;
}

}  // namespace

int main(int argc, char** argv) {
    const long runs = argc > 1 ? std::strtol(argv[1], nullptr, 10) : 0;
    if (runs <= 0 || argc < 3) {
        std::fprintf(stderr, "usage: %s RUNS SEED_FILE...\n", argv[0]);
        return 2;
    }
    std::vector<std::vector<std::uint8_t>> seeds;
    for (int i = 2; i < argc; ++i) {
        std::ifstream in(argv[i], std::ios::binary);
        if (!in) {
            std::fprintf(stderr, "%s: cannot read seed %s\n", argv[0], argv[i]);
            return 2;
        }
        seeds.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    for (const auto& s : seeds) LLVMFuzzerTestOneInput(s.data(), s.size());
    std::mt19937 rng(1);
    for (long i = 0; i < runs; ++i) {
        const std::vector<std::uint8_t> in = mutate(seeds[rng() % seeds.size()], seeds, rng);
        LLVMFuzzerTestOneInput(in.data(), in.size());
    }
    std::printf("%zu seeds and %ld mutated inputs, no failure\n", seeds.size(), runs);
    return 0;
}
