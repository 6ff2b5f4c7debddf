// The CPU lookup's fallback (engine/pipeline/indirect_lookup.h) visits its offsets by distance; the shader
// scans them in z, y, x order and keeps the first nearest. Both must pick the same voxel on any field.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "engine/pipeline/indirect_lookup.h"
#include "util/config.h"

namespace skelgi::test {
namespace {

// The shader's scan (shaders/lighting.frag), written out.
std::uint32_t scanned(glm::ivec3 dims, const std::vector<gpu::LookupCell>& field, glm::ivec3 v, glm::vec3 n) {
    auto inside = [&](glm::ivec3 u) { return glm::all(glm::greaterThanEqual(u, glm::ivec3(0))) && glm::all(glm::lessThan(u, dims)); };
    int best = 1 << 30;
    std::uint32_t node = SKELGI_NO_NODE;
    const int r = SKELGI_LOOKUP_FALLBACK_REACH;
    for (int dz = -r; dz <= r; ++dz)
        for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
                const glm::ivec3 o(dx, dy, dz), u = v + o;
                const int d2 = dx * dx + dy * dy + dz * dz;
                if (d2 >= best || !(glm::dot(glm::vec3(o), n) > 0.0f) || !inside(u)) continue;
                const std::uint32_t k = field[std::size_t((u.z * dims.y + u.y) * dims.x + u.x)].node;
                if (k == SKELGI_NO_NODE) continue;
                best = d2;
                node = k;
            }
    return node;
}

TEST(Lookup, TheFallbackPicksTheShadersVoxel) {
    const glm::ivec3 dims(9, 7, 8);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f), cell(0.0f, 1.0f);
    int compared = 0, found = 0;
    for (int trial = 0; trial < 40; ++trial) {
        // Sparse nodes, every walk empty: the lookup falls back on every point.
        std::vector<gpu::LookupCell> field(std::size_t(dims.x) * dims.y * dims.z);
        const float density = 0.02f + 0.03f * float(trial % 5);
        for (std::size_t i = 0; i < field.size(); ++i) {
            field[i].node = cell(rng) < density ? std::uint32_t(i) : SKELGI_NO_NODE;
            field[i].walk = 0x3FFFFu;  // 7 (SKELGI_WALK_NONE) in each of the six 3-bit fields
        }
        for (int k = 0; k < 200; ++k) {
            const glm::ivec3 v(int(cell(rng) * float(dims.x)) % dims.x, int(cell(rng) * float(dims.y)) % dims.y,
                              int(cell(rng) * float(dims.z)) % dims.z);
            glm::vec3 n(unit(rng), unit(rng), unit(rng));
            if (k % 4 == 0) n = glm::vec3(0.0f, 0.0f, 0.0f) + glm::vec3(k % 8 == 0 ? 1.0f : -1.0f, 0.0f, 0.0f);  // ties
            if (glm::length(n) < 1e-3f) continue;
            n = glm::normalize(n);
            const glm::vec3 p = (glm::vec3(v) + glm::vec3(cell(rng), cell(rng), cell(rng))) * 0.5f;
            const LookupHit h = lookup_node(dims, glm::vec3(0.0f), 0.5f, field, p, n);
            const std::uint32_t want = scanned(dims, field, v, n);
            EXPECT_EQ(h.node, want) << "voxel " << v.x << " " << v.y << " " << v.z << ", normal " << n.x << " " << n.y << " " << n.z;
            ++compared;
            found += want != SKELGI_NO_NODE ? 1 : 0;
        }
    }
    EXPECT_GT(found, compared / 4);       // most points find a node ...
    EXPECT_LT(found, compared);           // ... and some find none within reach
}

// The batched lookup (prefetching ahead) answers what the one-point lookup does, on a field with walks of
// every length, points outside the grid and a field of the wrong size among them.
TEST(Lookup, TheBatchedLookupIsTheOnePointLookup) {
    const glm::ivec3 dims(11, 9, 10);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f), cell(0.0f, 1.0f);
    std::vector<gpu::LookupCell> field(std::size_t(dims.x) * dims.y * dims.z);
    for (std::size_t i = 0; i < field.size(); ++i) field[i].node = cell(rng) < 0.3f ? std::uint32_t(i % 17) : SKELGI_NO_NODE;
    // Walks as lookup_field makes them: each to a voxel with a node, inside the grid, 0-6 steps, or none.
    const glm::ivec3 step[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    auto at = [&](glm::ivec3 u) -> const gpu::LookupCell* {
        if (glm::any(glm::lessThan(u, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(u, dims))) return nullptr;
        return &field[std::size_t((u.z * dims.y + u.y) * dims.x + u.x)];
    };
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                std::uint32_t walk = 0;
                for (int d = 0; d < 6; ++d) {
                    std::uint32_t k = SKELGI_WALK_NONE;
                    const int want = int(rng() % 7);
                    for (int s = want; s <= 6 && k == SKELGI_WALK_NONE; ++s) {
                        const gpu::LookupCell* c = at(glm::ivec3(x, y, z) + s * step[d]);
                        if (c == nullptr) break;
                        if (c->node != SKELGI_NO_NODE) k = std::uint32_t(s);
                    }
                    walk |= k << (3 * d);
                }
                field[std::size_t((z * dims.y + y) * dims.x + x)].walk = walk;
            }
    std::vector<glm::vec3> p, n;
    for (int k = 0; k < 3000; ++k) {
        p.push_back(glm::vec3(cell(rng) * 6.5f - 0.5f, cell(rng) * 5.5f - 0.5f, cell(rng) * 6.0f - 0.5f));  // some outside
        glm::vec3 d(unit(rng), unit(rng), unit(rng));
        n.push_back(glm::length(d) > 1e-3f ? glm::normalize(d) : glm::vec3(0.0f, 1.0f, 0.0f));
    }
    const std::vector<gpu::LookupCell> short_field(field.begin(), field.end() - 1);
    for (const std::vector<gpu::LookupCell>* f : {static_cast<const std::vector<gpu::LookupCell>*>(&field), &short_field}) {
        std::vector<LookupHit> got(p.size());
        lookup_nodes(dims, glm::vec3(0.0f), 0.5f, *f, p, n, got);
        std::size_t found = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const LookupHit want = lookup_node(dims, glm::vec3(0.0f), 0.5f, *f, p[i], n[i]);
            ASSERT_EQ(got[i].node, want.node) << i;
            EXPECT_EQ(got[i].through_solid, want.through_solid) << i;
            if (want.node != SKELGI_NO_NODE) {
                EXPECT_EQ(got[i].q, want.q) << i;
            }
            found += want.node != SKELGI_NO_NODE;
        }
        if (f == &field) {
            EXPECT_GT(found, p.size() / 2);
        } else {
            EXPECT_EQ(found, 0u);  // a field that does not fit the grid finds nothing
        }
    }
}

}  // namespace
}  // namespace skelgi::test
