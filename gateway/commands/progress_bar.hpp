#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <mutex>
#include <string>

namespace reckon::gateway {

/// A progress bar on stderr, drawn only when stderr is a terminal (a pipe or a log file gets
/// nothing). Thread-safe.
class Progress {
public:
    Progress(std::size_t total, const char* what) : total_(total), what_(what), enabled_(isatty(STDERR_FILENO) == 1) {}
    void step(const std::string& item) {
        if (!enabled_) return;
        std::lock_guard lock(mutex_);
        ++done_;
        constexpr int kWidth = 30;
        const int filled = total_ ? static_cast<int>(kWidth * done_ / total_) : kWidth;
        std::string bar(static_cast<std::size_t>(filled), '#');
        bar.resize(kWidth, '.');
        std::fprintf(stderr, "\r\033[K%s [%s] %zu/%zu %s", what_, bar.c_str(), done_, total_, item.c_str());
        std::fflush(stderr);
    }
    void finish() {
        if (!enabled_) return;
        std::fprintf(stderr, "\r\033[K");
        std::fflush(stderr);
    }

private:
    std::size_t total_, done_ = 0;
    const char* what_;
    bool enabled_;
    std::mutex mutex_;
};

}  // namespace reckon::gateway
