// Query points for `skelgi estimate`, `reference` and `compare`: CSV lines "x,y,z,nx,ny,nz[,name]".
// Blank lines and lines starting with '#' are skipped. Normals are normalised; a point without a name is
// named by its line number.
#pragma once
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "util/result.h"

namespace skelgi {

struct QueryPoint {
    std::string name;
    glm::dvec3 p{0.0};
    glm::dvec3 n{0.0, 1.0, 0.0};
};

inline constexpr std::size_t kMaxQueryPoints = 10'000'000;

// `source` names the text in error messages ("points.csv:12: ...").
Result<std::vector<QueryPoint>> parse_points_csv(std::string_view text, const std::string& source);
Result<std::vector<QueryPoint>> load_points_csv(const std::filesystem::path& path);

}  // namespace skelgi
