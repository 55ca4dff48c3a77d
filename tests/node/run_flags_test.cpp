// The flags of `reckon-node run` as the binary parses them: the v1 flags (--key, --state-dir,
// --region, --status-interval, --queue-limit) beside the existing ones, and a clear error naming
// the flag for each bad value.
#include "node/run_flags.hpp"

#include "common/config/config_error.hpp"

#include <gtest/gtest.h>

namespace reckon::node {
namespace {

NodeConfig parse(std::vector<std::string> args) {
    CLI::App app;
    RunFlags f;
    CLI::App* run = app.add_subcommand("run");
    add_run_flags(run, f);
    std::vector<std::string> argv = {"reckon-node", "run"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<const char*> ptrs;
    for (const auto& a : argv) ptrs.push_back(a.c_str());
    app.parse(static_cast<int>(ptrs.size()), ptrs.data());
    return merge_run_flags(*run, f);
}

std::string error_of(std::vector<std::string> args) {
    try {
        parse(std::move(args));
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

TEST(RunFlags, DefaultsOfTheV1Settings) {
    const NodeConfig c = parse({});
    EXPECT_EQ(c.region, "eu868");
    EXPECT_EQ(c.status_interval_s, 30.0);
    EXPECT_EQ(c.queue_limit, 100000u);
    EXPECT_EQ(c.max_connections, 256u);
    EXPECT_TRUE(c.key.empty());
    EXPECT_EQ(c.effective_state_dir(), c.log_dir) << "the state dir defaults to the log dir";
    EXPECT_FALSE(c.node_id_given);
}

TEST(RunFlags, EveryV1FlagAndTheOldOnesStillWork) {
    const NodeConfig c = parse({"--key", "/k.json", "--state-dir", "/var/lib/reckon", "--region", "us915", "--sf", "9",
                                "--status-interval", "2.5", "--queue-limit", "500", "--node-id", "4", "--log-dir", "/logs",
                                "--fix-rate", "2", "--air", "127.0.0.1:1800", "--token", "t", "--no-mag",
                                "--algorithm", "madgwick"});
    EXPECT_EQ(c.key, "/k.json");
    EXPECT_EQ(c.effective_state_dir(), "/var/lib/reckon");
    EXPECT_EQ(c.region, "us915");
    EXPECT_EQ(c.status_interval_s, 2.5);
    EXPECT_EQ(c.queue_limit, 500u);
    EXPECT_EQ(c.node_id, 4);
    EXPECT_TRUE(c.node_id_given);
    EXPECT_EQ(c.log_dir, "/logs");
    EXPECT_EQ(c.fix_rate_hz, 2.0);
    EXPECT_EQ(c.air.port, 1800);
    EXPECT_FALSE(c.use_mag);
    EXPECT_EQ(parse({"--region", "none"}).region, "none");
    EXPECT_EQ(parse({"--max-connections", "12"}).max_connections, 12u);
}

TEST(RunFlags, EachBadValueNamesItsFlag) {
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"--region", "mars"}, "--region"},
        {{"--region", "EU868"}, "--region"},
        {{"--region", "us915", "--sf", "12"}, "--region us915"},  // 1.3 s frames, 400 ms dwell
        {{"--status-interval", "0"}, "--status-interval"},
        {{"--status-interval", "-3"}, "--status-interval"},
        {{"--status-interval", "100000"}, "--status-interval"},
        {{"--queue-limit", "0"}, "--queue-limit"},
        {{"--queue-limit", "-1"}, "--queue-limit"},
        {{"--queue-limit", "20000000"}, "--queue-limit"},
        {{"--max-connections", "0"}, "--max-connections"},
        {{"--max-connections", "-5"}, "--max-connections"},
        {{"--max-connections", "2000000"}, "--max-connections"},
        {{"--node-id", "0"}, "--node-id"},
        {{"--rate", "5"}, "--rate"},
    };
    for (const auto& [args, flag] : cases) {
        const std::string e = error_of(args);
        EXPECT_NE(e.find(flag), std::string::npos) << args[0] << " " << args[1] << ": '" << e << "'";
    }
    EXPECT_THROW(parse({"--status-interval", "fast"}), CLI::ParseError) << "not a number: CLI11 names the flag";
}

}  // namespace
}  // namespace reckon::node
