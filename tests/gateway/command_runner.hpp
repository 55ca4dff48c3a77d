#pragma once
// Runs one `reckon-gateway` subcommand in-process through its CLI11 definition, capturing what
// it prints, so that the command tests exercise exactly the parsing and exit codes of main.
#include "gateway/commands/command.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace reckon::gateway::testing {

struct Outcome {
    int status;
    std::string out, err;
};

template <class Command>
Outcome run_command(const char* name, std::vector<std::string> args) {
    CLI::App app{"test"};
    Command cmd(app);
    args.insert(args.begin(), name);
    std::reverse(args.begin(), args.end());  // CLI11 parses a reversed vector
    std::stringstream out, err;
    auto* old_out = std::cout.rdbuf(out.rdbuf());
    auto* old_err = std::cerr.rdbuf(err.rdbuf());
    int status = 0;
    try {
        app.parse(args);
        status = cmd.run();
    } catch (const CLI::ParseError& e) {
        status = parse_error_status(app, e, err, err);
    }
    std::cout.rdbuf(old_out);
    std::cerr.rdbuf(old_err);
    return {status, out.str(), err.str()};
}

}  // namespace reckon::gateway::testing
