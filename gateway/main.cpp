// reckon-gateway: receives fixes from the air, stores them and serves the live dashboard; and
// the offline tools that run the same common/ code over recorded data.
#include "gateway/commands/airtime_command.hpp"
#include "gateway/commands/analyze_command.hpp"
#include "gateway/commands/calibrate_command.hpp"
#include "gateway/commands/fuse_command.hpp"
#include "gateway/commands/keygen_command.hpp"
#include "gateway/commands/navigate_command.hpp"
#include "gateway/commands/serve_command.hpp"
#include "gateway/commands/simulate_command.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <vector>

int main(int argc, char** argv) {
    CLI::App app{"reckon-gateway: receives Reckon fixes, stores tracks, serves the live dashboard, and analyses recordings"};
    app.require_subcommand(1);
    std::vector<std::unique_ptr<reckon::gateway::Command>> commands;
    commands.push_back(std::make_unique<reckon::gateway::ServeCommand>(app));
    commands.push_back(std::make_unique<reckon::gateway::FuseCommand>(app));
    commands.push_back(std::make_unique<reckon::gateway::NavigateCommand>(app));
    commands.push_back(std::make_unique<reckon::gateway::AnalyzeCommand>(app));
    commands.push_back(std::make_unique<reckon::gateway::SimulateCommand>(app));
    commands.push_back(std::make_unique<reckon::gateway::CalibrateCommand>(app));
    commands.push_back(std::make_unique<reckon::gateway::AirtimeCommand>(app));
    commands.push_back(std::make_unique<reckon::gateway::KeygenCommand>(app));
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return reckon::gateway::parse_error_status(app, e);
    }
    try {
        for (const auto& c : commands) {
            if (c->subcommand()->parsed()) return c->run();
        }
    } catch (const std::exception& e) {
        std::cerr << "reckon-gateway: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
