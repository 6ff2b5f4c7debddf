// Safe output: write to a temporary file beside the target, then rename, so an interrupted run never
// leaves a truncated file where a complete one was.
#pragma once
#include <filesystem>
#include <span>
#include <string_view>

#include "util/result.h"

namespace skelgi {

struct OutputPolicy {
    bool force = false;  // allow replacing an existing file outside the default output folder
    std::filesystem::path default_folder;  // files inside it may always be replaced
};

// Refuses to replace an existing file unless policy allows it.
Status check_writable(const std::filesystem::path& target, const OutputPolicy& policy);
Status write_file_atomic(const std::filesystem::path& target, std::span<const unsigned char> bytes);
Status write_file_atomic(const std::filesystem::path& target, std::string_view text);

}  // namespace skelgi
