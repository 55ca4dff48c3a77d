// `reckon-gateway airtime` in-process: the figure of Semtech's LoRa calculator for SF7/125 kHz/
// 16 bytes (51.456 ms), other settings worked out by hand from the SX1276 datasheet formula
// (section 4.1.1.7), and a usage error naming the flag for every bad value.
#include "gateway/commands/airtime_command.hpp"

#include "command_runner.hpp"

#include <gtest/gtest.h>

namespace reckon::gateway {
namespace {

using testing::Outcome;

Outcome airtime(std::vector<std::string> args) { return testing::run_command<AirtimeCommand>("airtime", std::move(args)); }

TEST(AirtimeCommand, PrintsSemtechFigures) {
    // SF7/125 kHz/4/5, 16 bytes, 8 preamble symbols, explicit header, CRC: 12.25 + 38 symbols of 1.024 ms.
    Outcome o = airtime({"--sf", "7", "--bw", "125000", "--cr", "5", "--bytes", "16"});
    EXPECT_EQ(o.status, 0) << o.err;
    EXPECT_EQ(o.out, "51.456 ms\n");
    // SF12 turns on low data rate optimisation by itself (32.768 ms symbols).
    o = airtime({"--sf", "12", "--bytes", "16"});
    EXPECT_EQ(o.out, "1318.912 ms\n");
    o = airtime({"--sf", "12", "--bytes", "16", "--ldro", "off"});
    EXPECT_EQ(o.out, "1155.072 ms\n");
    o = airtime({"--sf", "9", "--bw", "500000", "--cr", "8", "--bytes", "51", "--no-crc"});
    EXPECT_EQ(o.status, 0) << o.err;
    EXPECT_EQ(o.out, "119.040 ms\n");
    o = airtime({"--sf", "6", "--bytes", "10", "--implicit-header", "--preamble", "6"});
    EXPECT_EQ(o.status, 0) << o.err;
    EXPECT_EQ(o.out, "19.584 ms\n");
}

TEST(AirtimeCommand, UsageErrorsNameTheFlag) {
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"--sf", "13", "--bytes", "16"}, "--sf '13'"},
        {{"--sf", "x", "--bytes", "16"}, "--sf 'x'"},
        {{"--bw", "0", "--bytes", "16"}, "--bw '0'"},
        {{"--bw", "125k", "--bytes", "16"}, "--bw '125k'"},
        {{"--cr", "4", "--bytes", "16"}, "--cr '4'"},
        {{}, "--bytes is required"},
        {{"--bytes", "256"}, "--bytes '256'"},
        {{"--bytes", "-1"}, "--bytes '-1'"},
        {{"--bytes", "16", "--preamble", "5"}, "--preamble '5'"},
        {{"--bytes", "16", "--ldro", "maybe"}, "--ldro 'maybe'"},
        {{"--sf", "6", "--bytes", "16"}, "--implicit-header"},
    };
    for (const auto& [args, fragment] : cases) {
        const Outcome o = airtime(args);
        EXPECT_EQ(o.status, 2) << fragment;
        EXPECT_NE(o.err.find(fragment), std::string::npos) << o.err;
        EXPECT_TRUE(o.out.empty());
    }
}

}  // namespace
}  // namespace reckon::gateway
