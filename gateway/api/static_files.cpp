#include "gateway/api/static_files.hpp"

#include <algorithm>
#include <string>
#include <system_error>

namespace reckon::gateway {

namespace {

int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

// The path of a request target, percent-decoded; nullopt for a bad escape or for an escape that
// hides a separator or a NUL (%2f, %5c, %00): such a name can only be an attempt to smuggle one
// past the checks below, and no dashboard file needs it.
std::optional<std::string> decode_path(std::string_view path) {
    std::string out;
    out.reserve(path.size());
    for (std::size_t i = 0; i < path.size(); ++i) {
        if (path[i] != '%') {
            out += path[i];
            continue;
        }
        if (path.size() - i < 3) return std::nullopt;  // '%' needs two hex digits after it
        const int hi = hex_digit(path[i + 1]), lo = hex_digit(path[i + 2]);
        if (hi < 0 || lo < 0) return std::nullopt;
        const char c = static_cast<char>(hi * 16 + lo);
        if (c == '/' || c == '\\' || c == '\0') return std::nullopt;
        out += c;
        i += 2;
    }
    return out;
}

// Whether `inner` is `outer` or lies below it; both canonical, compared segment by segment so
// that /srv/web is not taken to contain /srv/web2.
bool is_within(const std::filesystem::path& outer, const std::filesystem::path& inner) {
    const auto [o, i] = std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end());
    return o == outer.end();
}

}  // namespace

std::optional<std::filesystem::path> resolve_static_path(const std::filesystem::path& root, std::string_view target) {
    const std::string_view raw = target.substr(0, target.find_first_of("?#"));
    if (raw.empty() || raw.front() != '/') return std::nullopt;
    const auto decoded = decode_path(raw);
    if (!decoded) return std::nullopt;
    const std::string& path = *decoded;
    if (path.find('\\') != std::string::npos || path.find('\0') != std::string::npos) return std::nullopt;

    // Segment by segment after the leading '/': an empty segment ("//etc/passwd", "/a//b") would
    // make the rest an absolute path once joined to the root, and "." or ".." would walk it.
    std::string rel;
    std::string_view rest = std::string_view(path).substr(1);
    while (!rest.empty()) {
        const auto slash = rest.find('/');
        const std::string_view segment = rest.substr(0, slash);
        if (segment.empty() || segment == "." || segment == "..") return std::nullopt;
        rel.append(segment);
        if (slash == std::string_view::npos) break;
        rel += '/';
        rest.remove_prefix(slash + 1);
    }
    if (rel.empty() || rel.back() == '/') rel += "index.html";

    // Symlinks resolved: whatever the name, the file must really be under the real root.
    std::error_code ec;
    const std::filesystem::path real_root = std::filesystem::canonical(root, ec);
    if (ec) return std::nullopt;
    const std::filesystem::path file = std::filesystem::canonical(real_root / rel, ec);
    if (ec || !is_within(real_root, file)) return std::nullopt;
    if (!std::filesystem::is_regular_file(file, ec)) return std::nullopt;
    return file;
}

std::string_view mime_type(const std::filesystem::path& file) {
    const std::string ext = file.extension().string();
    if (ext == ".html") return "text/html; charset=utf-8";
    if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
    if (ext == ".css") return "text/css; charset=utf-8";
    if (ext == ".json") return "application/json";
    if (ext == ".svg") return "image/svg+xml";
    if (ext == ".png") return "image/png";
    if (ext == ".ico") return "image/vnd.microsoft.icon";
    return "application/octet-stream";
}

}  // namespace reckon::gateway
