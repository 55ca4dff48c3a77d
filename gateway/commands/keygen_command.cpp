#include "gateway/commands/keygen_command.hpp"

#include "common/wire/key_file.hpp"

#include <openssl/crypto.h>
#include <openssl/rand.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <iostream>

namespace reckon::gateway {

KeygenCommand::KeygenCommand(CLI::App& app)
    : sub_(app.add_subcommand("keygen", "write a new random node key file (mode 0600) for reckon-node --key and serve --keys")) {
    sub_->add_option("--node-id", node_id_, "the node the key is for, 1..65535 (required)");
    sub_->add_option("--output", output_, "key file to create; an existing file is never overwritten (required)");
}

int KeygenCommand::run() {
    wire::NodeKey key;
    try {
        if (node_id_.empty()) throw UsageError("--node-id is required");
        long id = 0;
        const auto [end, ec] = std::from_chars(node_id_.data(), node_id_.data() + node_id_.size(), id);
        if (ec != std::errc{} || end != node_id_.data() + node_id_.size() || id < 1 || id > 65535)
            throw UsageError("--node-id '" + node_id_ + "': expected an integer 1..65535");
        if (output_.empty()) throw UsageError("--output is required");
        key.node_id = static_cast<std::uint16_t>(id);
    } catch (const UsageError& e) {
        std::cerr << "reckon-gateway keygen: " << e.what() << "\n";
        return 2;
    }
    if (RAND_bytes(key.key.data(), static_cast<int>(key.key.size())) != 1) {
        std::cerr << "reckon-gateway keygen: no randomness from OpenSSL RAND_bytes\n";
        return 1;
    }
    const std::string text = wire::format_key_file(key);
    OPENSSL_cleanse(key.key.data(), key.key.size());
    // O_EXCL: never replace a key a node may already be using; the mode is set before a byte is
    // written, and again with fchmod because the umask may only take bits away.
    const int fd = ::open(output_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0) {
        const int err = errno;
        std::cerr << "reckon-gateway keygen: --output " << output_ << ": "
                  << (err == EEXIST ? "exists; a key file is never overwritten (remove it first)" : std::strerror(err)) << "\n";
        return 1;
    }
    bool ok = ::fchmod(fd, 0600) == 0;
    std::size_t done = 0;
    while (ok && done < text.size()) {
        const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR) continue;
        ok = n > 0;
        if (ok) done += static_cast<std::size_t>(n);
    }
    ok = (::fsync(fd) == 0) && ok;
    const int err = errno;
    ok = (::close(fd) == 0) && ok;
    if (!ok) {
        ::unlink(output_.c_str());
        std::cerr << "reckon-gateway keygen: --output " << output_ << ": " << std::strerror(err) << "\n";
        return 1;
    }
    std::cout << "wrote a key for node " << key.node_id << " to " << output_ << " (mode 0600)\n";
    return 0;
}

}  // namespace reckon::gateway
