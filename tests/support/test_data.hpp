#pragma once
// The recordings and reference outputs the suites check against, stored in tests/data/ (its
// README gives each file's source, licence and conversion); large files are gzip-compressed and
// read_text_file decompresses them.
#include "gateway/analysis/text_file.hpp"

#include <filesystem>
#include <string>

namespace reckon::testing {

inline std::filesystem::path test_data_path(const std::string& relative) {
    return std::filesystem::path(RECKON_TEST_DATA_DIR) / relative;
}

inline std::string read_test_data(const std::string& relative) {
    return gateway::read_text_file(test_data_path(relative));
}

}  // namespace reckon::testing
