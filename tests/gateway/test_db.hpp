#pragma once

#include "tests/support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

namespace reckon::gateway::testing {

/// A fresh directory for one test's database, removed afterwards.
using reckon::testing::TempDir;

}  // namespace reckon::gateway::testing
