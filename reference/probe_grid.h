// The equal-time baseline a user would otherwise pick: irradiance probes on a regular grid (as in DDGI,
// Majercik et al. 2019, without its moment textures), each probe's incoming radiance traced by the
// reference path tracer with few rays and stored as order-2 spherical harmonics.
//
// Query: trilinear weights of the 8 surrounding probes, times a visibility test (a shadow ray from the
// point to the probe: exact where DDGI approximates it with depth moments) and DDGI's smooth back-face
// weight ((1 + cos)/2)^2 toward the probe. The exact visibility also rejects probes inside solid
// geometry (the segment crosses the solid's surface), so no probe validity flags are needed. When none
// of the 8 is visible, the 4x4x4 neighbourhood (inverse-square distance weights) is tried before 0.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "reference/tracer.h"
#include "skeleton/grid.h"

namespace skelgi::reference {

struct ProbeOptions {
    std::size_t target_probes = 1000;  // grid sized to about this many probes (equal to the skeleton's nodes)
    int rays_per_probe = 64;
    int max_bounces = kUnlimitedBounces;
    std::uint64_t seed = 1;
    int threads = 0;
};

struct ProbeGrid {
    glm::ivec3 dims{0};
    glm::dvec3 origin{0.0};   // position of probe (0,0,0)
    glm::dvec3 spacing{0.0};  // per axis
    // Per probe, 9 SH coefficients (RGB) of incoming radiance: all of it (point and spot lights added as
    // Diracs), and without any light seen directly (the part that reflected at least once: what
    // "probes + exact direct" uses).
    std::vector<std::array<glm::vec3, 9>> total, indirect;
    std::uint64_t rays = 0;
    int rays_per_probe = 0;
    double ms = 0.0;

    std::size_t count() const { return total.size(); }
};

// Probes at the cell centres of a grid over `box` (cells as cubic as the box allows).
ProbeGrid build_probe_grid(const Tracer& tracer, const Aabb& box, const ProbeOptions& options);

// Irradiance at p on the side of unit normal n; `indirect_only` reads the indirect coefficients.
glm::dvec3 probe_irradiance(const ProbeGrid& grid, const Tracer& tracer, glm::dvec3 p, glm::dvec3 n,
                            bool indirect_only);

// Irradiance from order-2 SH radiance coefficients (Ramamoorthi and Hanrahan, "An Efficient
// Representation for Irradiance Environment Maps", 2001): E(n) = sum_l A_l sum_m L_lm Y_lm(n),
// A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4. Clamped at 0 (order-2 ringing can dip below).
glm::dvec3 sh_irradiance(const std::array<glm::vec3, 9>& sh, glm::dvec3 n);
// The 9 real SH basis functions at unit direction d, in the order (0,0), (1,-1), (1,0), (1,1), (2,-2..2).
std::array<double, 9> sh_basis(glm::dvec3 d);

}  // namespace skelgi::reference
