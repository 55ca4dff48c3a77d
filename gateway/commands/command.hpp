#pragma once

#include <CLI/CLI.hpp>

#include <iostream>
#include <ostream>
#include <stdexcept>

namespace reckon::gateway {

/// A usage problem (a missing, unknown or malformed flag value): the command exits 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// One `reckon-gateway` subcommand: declares its flags on `app`, then runs when it was chosen.
/// run() returns the exit status: 0 done, 1 a runtime or input failure, 2 a usage error.
class Command {
public:
    virtual ~Command() = default;
    virtual CLI::App* subcommand() const = 0;
    virtual int run() = 0;
};

/// The exit status of a command line that CLI11 did not parse through: --help (and the like)
/// prints to `out` and exits 0; any other ParseError is a usage error, exit 2, its message on
/// `err`, and with no subcommand at all the usage too (CLI11's own codes, 106 for a missing
/// subcommand or 109 for an unknown flag, are not ours).
inline int parse_error_status(CLI::App& app, const CLI::ParseError& e, std::ostream& out = std::cout,
                              std::ostream& err = std::cerr) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e, out, err);
    if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && app.get_subcommands().empty()) {
        err << e.what() << "\n\n" << app.help();
        return 2;
    }
    app.exit(e, out, err);
    return 2;
}

}  // namespace reckon::gateway
