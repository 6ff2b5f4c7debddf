#include "engine/scene/query_points.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

namespace skelgi {

namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
    return s;
}

bool parse_double(std::string_view s, double& out) {
    s = trim(s);
    if (s.empty()) return false;
    if (s.front() == '+') s.remove_prefix(1);
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

Result<std::vector<QueryPoint>> parse_points_csv(std::string_view text, const std::string& source) {
    std::vector<QueryPoint> points;
    std::size_t line_no = 0;
    while (!text.empty()) {
        const std::size_t eol = text.find('\n');
        std::string_view line = text.substr(0, eol);
        text = eol == std::string_view::npos ? std::string_view{} : text.substr(eol + 1);
        ++line_no;
        line = trim(line);
        if (line.empty() || line.front() == '#') continue;
        if (line.find('\0') != std::string_view::npos)
            return make_error(source + ":" + std::to_string(line_no) + ": binary data in a CSV file");

        std::vector<std::string_view> fields;
        std::size_t start = 0;
        while (true) {
            const std::size_t comma = line.find(',', start);
            fields.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
            if (comma == std::string_view::npos) break;
            start = comma + 1;
        }
        const std::string where = source + ":" + std::to_string(line_no) + ": ";
        if (fields.size() != 6 && fields.size() != 7)
            return make_error(where + "expected x,y,z,nx,ny,nz[,name], got " + std::to_string(fields.size()) + " fields");
        double v[6];
        for (int i = 0; i < 6; ++i) {
            if (!parse_double(fields[i], v[i]))
                return make_error(where + "field " + std::to_string(i + 1) + " is not a number: '" +
                                  std::string(trim(fields[i]).substr(0, 40)) + "'");
            if (!std::isfinite(v[i])) return make_error(where + "field " + std::to_string(i + 1) + " is not finite");
        }
        QueryPoint q;
        q.p = {v[0], v[1], v[2]};
        const glm::dvec3 n{v[3], v[4], v[5]};
        const double len = glm::length(n);
        if (!(len > 1e-12) || !std::isfinite(len)) return make_error(where + "normal has zero length");
        q.n = n / len;
        q.name = fields.size() == 7 ? std::string(trim(fields[6])) : std::string();
        if (q.name.empty()) q.name = std::to_string(line_no);
        if (points.size() >= kMaxQueryPoints)
            return make_error(source + ": more than " + std::to_string(kMaxQueryPoints) + " points");
        points.push_back(std::move(q));
    }
    if (points.empty()) return make_error(source + ": no points");
    return points;
}

Result<std::vector<QueryPoint>> load_points_csv(const std::filesystem::path& path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) return make_error(path.string() + ": cannot read: " + ec.message());
    // ~100 bytes a line at most for kMaxQueryPoints points; anything bigger is not a points file.
    if (size > kMaxQueryPoints * 128) return make_error(path.string() + ": file too large for a points CSV");
    std::ifstream in(path, std::ios::binary);
    if (!in) return make_error(path.string() + ": cannot open");
    std::ostringstream ss;
    ss << in.rdbuf();
    return parse_points_csv(ss.str(), path.string());
}

}  // namespace skelgi
