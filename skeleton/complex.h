// docs/method.md step 4: the void as a cubical complex and its collapse.
//
// Layout: one byte per lattice point in a padded box of (W+3) x (H+3) x (D+3) cells, lattice point
// (x, y, z) in 0..W x 0..H x 0..D stored at (x+1, y+1, z+1); voxel (x, y, z) is the cube anchored at
// lattice point (x, y, z), so per-voxel fields (distance, opening) share the same padded index. The pad
// keeps every neighbour p +- e_axis in range without bounds checks.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/grid.h"
#include "skeleton/skeleton.h"

namespace skelgi {

// Bit of each face anchored at a lattice point p.
enum FaceBit : std::uint8_t {
    kPoint = 1u << 0,
    kEdgeX = 1u << 1,    // [p, p + e_x]
    kEdgeY = 1u << 2,
    kEdgeZ = 1u << 3,
    kSquareXY = 1u << 4,  // spanned by e_x, e_y (normal z)
    kSquareYZ = 1u << 5,  // normal x
    kSquareXZ = 1u << 6,  // normal y
    kCube = 1u << 7,
};

// The bit of the square with normal axis n (spanned by axes n + 1 and n + 2, mod 3), of the edge along a.
constexpr std::uint8_t square_bit(int n) { return n == 0 ? kSquareYZ : n == 1 ? kSquareXZ : kSquareXY; }
constexpr std::uint8_t edge_bit(int a) { return std::uint8_t(kEdgeX << a); }

struct PaddedLayout {
    glm::ivec3 dims{0};  // padded cell counts: voxel dims + 3
    std::size_t sy = 0, sz = 0;
    explicit PaddedLayout(glm::ivec3 voxel_dims = glm::ivec3(0))
        : dims(voxel_dims + 3), sy(std::size_t(dims.x)), sz(std::size_t(dims.x) * std::size_t(dims.y)) {}
    std::size_t size() const { return sz * std::size_t(dims.z); }
    std::size_t index(int x, int y, int z) const {
        return std::size_t(x + 1) + sy * std::size_t(y + 1) + sz * std::size_t(z + 1);
    }
    glm::ivec3 coords(std::size_t i) const {
        return glm::ivec3(int(i % sy) - 1, int((i / sy) % std::size_t(dims.y)) - 1, int(i / sz) - 1);
    }
};

struct CubicalComplex {
    PaddedLayout layout;
    std::vector<std::uint8_t> bits;
};

// The closed complex of the grid's void voxels (each void voxel's cube and all its faces).
CubicalComplex void_complex(const VoxelGrid& grid);

struct CollapseResult {
    std::size_t removed_pairs = 0;
    std::size_t protected_edges = 0;
    std::size_t punched = 0;
    std::size_t remaining_cubes = 0;
    std::size_t remaining_squares = 0;
    std::size_t working_bytes = 0;  // labels, queue and deadline table at their fullest
    bool cancelled = false;         // SkeletonOptions::cancel stopped it: the complex is half collapsed
};

// What a collapse did, in order, so that an edit can replay it (collapse_edited): each event is the face
// id (lattice index * 8 + bit index) in bits 0-31, the fire-front time in bits 32-55, the kind in bits
// 56-57 and, for a pair, which of the free face's cofaces went with it in bits 58-60. A birth names its
// edge; a protection the point whose pop kept its one edge (`which`) for good.
struct CollapseHistory {
    enum Kind : std::uint64_t { kPair = 0, kBirth = 1, kProtect = 2, kPunch = 3 };
    std::vector<std::uint64_t> events;
    static std::uint64_t event(Kind kind, std::size_t id, std::uint32_t time, int coface = 0) {
        return std::uint64_t(std::uint32_t(id)) | (std::uint64_t(time & 0xFFFFFFu) << 32) | (std::uint64_t(kind) << 56) |
               (std::uint64_t(coface) << 58);
    }
    std::size_t bytes() const { return events.size() * 8; }
};

// Distance-ordered collapse by free pairs with the lifespan filter (docs/skeleton.md). distance, opening:
// 16-bit fixed point (kDistanceScale), padded layout, 0 outside the void. `record`: when set, gets what
// the collapse did appended (a curve's birth and protection, each pair and punch).
CollapseResult collapse(CubicalComplex& c, const std::vector<std::uint16_t>& distance,
                        const std::vector<std::uint16_t>& opening, const SkeletonOptions& options,
                        CollapseHistory* record = nullptr);

// The collapse of an edited grid's void complex `c` (docs/skeleton.md, "Edits"), given the history of
// the collapse before the edit and the box of the voxels that changed. The faces with an incident voxel
// in the box are live from the start; every other face follows the history at its time while the
// history's step is still possible there (a pair: the face present, still free and with the same coface;
// a birth: an edge with no square left), and turns live where it is not. Live faces collapse as in
// collapse(), and any face a live step touches turns live. Every step taken is an elementary collapse
// (or a punch), so the complex keeps the void's homotopy type less the punches; with options'
// punch_cavities the sheets left among live faces are all punched (no complement labels here: callers
// check the topology). `live_box` gets the bounding box of the live faces' lattice points.
struct EditedCollapse {
    CollapseResult result;
    std::size_t replayed = 0;    // history events applied as recorded
    std::size_t live_faces = 0;  // faces the live collapse handled
    VoxelBox live_box;
};
EditedCollapse collapse_edited(CubicalComplex& c, const std::vector<std::uint16_t>& distance,
                               const std::vector<std::uint16_t>& opening, const SkeletonOptions& options,
                               const CollapseHistory& before, const VoxelBox& changed, CollapseHistory* record = nullptr);

}  // namespace skelgi
