#pragma once

#include "gateway/commands/command.hpp"

#include <string>

namespace reckon::gateway {

/// `reckon-gateway keygen --node-id N --output FILE`: writes a new random AES-128 node key
/// (OpenSSL RAND_bytes) as a key file (docs/wire-format.md) readable by its owner only (0600).
/// It never overwrites a file and never prints the key. Exit 0 written, 1 the file exists or
/// cannot be written or no randomness, 2 a usage error.
class KeygenCommand final : public Command {
public:
    explicit KeygenCommand(CLI::App& app);
    CLI::App* subcommand() const override { return sub_; }
    int run() override;

private:
    CLI::App* sub_;
    std::string node_id_, output_;
};

}  // namespace reckon::gateway
