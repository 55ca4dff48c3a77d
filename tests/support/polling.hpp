#pragma once
// Waiting on systems that run in other threads or processes, and reading what they wrote: shared
// by the gateway, hw and integration suites.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>

namespace reckon::testing {

/// Polls `probe` until it returns true; false when `timeout` passes first. "Eventually" is the
/// only honest way to wait for another process or thread.
inline bool eventually(const std::function<bool()>& probe, std::chrono::milliseconds timeout,
                       std::chrono::milliseconds interval = std::chrono::milliseconds(50)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
        if (probe()) return true;
        if (std::chrono::steady_clock::now() >= deadline) return false;
        std::this_thread::sleep_for(interval);
    }
}

/// The whole file as bytes; empty when it cannot be read (the callers compare contents).
inline std::string read_file(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace reckon::testing
