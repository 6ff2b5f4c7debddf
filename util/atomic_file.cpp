#include "util/atomic_file.h"

#include <cstdio>
#include <fstream>
#include <random>
#include <system_error>

namespace skelgi {

namespace fs = std::filesystem;

Status check_writable(const fs::path& target, const OutputPolicy& policy) {
    std::error_code ec;
    if (!fs::exists(target, ec) || policy.force) return Ok{};
    if (!policy.default_folder.empty()) {
        const fs::path folder = fs::weakly_canonical(policy.default_folder, ec);
        const fs::path parent = fs::weakly_canonical(target, ec).parent_path();
        if (!ec && parent == folder) return Ok{};
    }
    return make_error(target.string() + ": exists; pass --force to overwrite");
}

Status write_file_atomic(const fs::path& target, std::span<const unsigned char> bytes) {
    std::error_code ec;
    const fs::path parent = target.parent_path();
    if (!parent.empty()) fs::create_directories(parent, ec);
    if (ec) return make_error(parent.string() + ": cannot create folder: " + ec.message());
    std::random_device rd;
    const fs::path tmp = target.string() + ".tmp" + std::to_string(rd() % 1000000u);
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) return make_error(tmp.string() + ": cannot open for writing");
        out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
        out.flush();
        if (!out) {
            out.close();
            fs::remove(tmp, ec);
            return make_error(target.string() + ": write failed");
        }
    }
    fs::rename(tmp, target, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(tmp, ignored);
        return make_error(target.string() + ": cannot rename into place: " + ec.message());
    }
    return Ok{};
}

Status write_file_atomic(const fs::path& target, std::string_view text) {
    return write_file_atomic(target, std::span<const unsigned char>(
                                         reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

}  // namespace skelgi
