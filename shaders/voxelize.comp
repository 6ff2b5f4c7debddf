#version 460
// Conservative voxelization, one invocation per tile of one triangle's candidate box: the GPU half of
// engine/vk/voxelizer.cpp. It must give the bits of skeleton/voxelize_cpu.cpp exactly, so:
//  - the vertices arrive already in grid units (the CPU did the division: Vulkan does not promise a
//    correctly rounded double division, it does promise correctly rounded add, subtract and multiply);
//  - every arithmetic result lands in a `precise` variable, which forbids fusing a multiply and an add
//    (the CPU reference rounds after each operation), and each expression keeps the contract's order;
//  - min and max are written as std::min / std::max are, so even NaN operands (from products that
//    overflow on far-away vertices) compare the same way.
// Bits: voxel i is bit i % 32 of 32-bit word i / 32, which on a little-endian host is exactly bit i % 64
// of the 64-bit word i / 64 of VoxelGrid::solid_bits.
layout(local_size_x = 64) in;

// Triangles in grid units: 9 doubles each (p0, p1, p2). Bound as a window; record_base says where
// record 0 of this batch starts in it.
layout(std430, set = 0, binding = 0) readonly buffer Records { double v[]; } records;
// Tiles: 5 uints each: triangle (in this batch), x0, y0, z0, and the tile's size minus one per axis
// (8 bits each: x | y << 8 | z << 16).
layout(std430, set = 0, binding = 1) readonly buffer Tiles { uint w[]; } tiles;
// The solid bits, bound as a window (a z-slab) that starts at global word word_base.
layout(std430, set = 0, binding = 2) buffer Bits { uint w[]; } bits;

layout(push_constant) uniform Push {
    uint tile_base;    // uint index of this dispatch's first tile in the window
    uint tile_count;   // tiles in this dispatch
    uint record_base;  // double index of record 0 in the window
    uint word_base;    // global index of bits.w[0]
    uint dims_x;
    uint dims_y;
} pc;

// std::min(a, b) is (b < a) ? b : a and std::max(a, b) is (a < b) ? b : a.
double min_d(double a, double b) { return b < a ? b : a; }
double max_d(double a, double b) { return a < b ? b : a; }

// The three vertices' projections on an axis, against the box's radius r on it.
bool separated(double a, double b, double c, double r) {
    double lo = min_d(a, min_d(b, c));
    double hi = max_d(a, max_d(b, c));
    return lo > r || hi < -r;
}

// The axis e x u_x of one edge e: the vertices' projections use only q.y and q.z, so along a row of voxels
// (fixed y, z) it is the same test for every x, done once per row.
bool edge_separates_x(dvec3 e, double r, dvec2 q0, dvec2 q1, dvec2 q2) {  // q = (q.y, q.z)
    precise double x0 = e.z * q0.x - e.y * q0.y;
    precise double x1 = e.z * q1.x - e.y * q1.y;
    precise double x2 = e.z * q2.x - e.y * q2.y;
    return separated(x0, x1, x2, r);
}

// The axes e x u_y and e x u_z of one edge e; r holds their radii (r.y, r.z used).
bool edge_separates_yz(dvec3 e, dvec3 r, dvec3 q0, dvec3 q1, dvec3 q2) {
    precise double y0 = e.x * q0.z - e.z * q0.x;
    precise double y1 = e.x * q1.z - e.z * q1.x;
    precise double y2 = e.x * q2.z - e.z * q2.x;
    if (separated(y0, y1, y2, r.y)) return true;
    precise double z0 = e.y * q0.x - e.x * q0.y;
    precise double z1 = e.y * q1.x - e.x * q1.y;
    precise double z2 = e.y * q2.x - e.x * q2.y;
    return separated(z0, z1, z2, r.z);
}

// Radii of the box (half-size h) on the axes e x u_x, e x u_y, e x u_z.
dvec3 edge_radii(dvec3 e, double h) {
    precise double rx = h * (abs(e.y) + abs(e.z));
    precise double ry = h * (abs(e.x) + abs(e.z));
    precise double rz = h * (abs(e.x) + abs(e.y));
    return dvec3(rx, ry, rz);
}

void main() {
    const uint t = gl_GlobalInvocationID.x;
    if (t >= pc.tile_count) return;
    const uint tile = pc.tile_base + 5u * t;
    const uint tri = tiles.w[tile];
    const uint x0 = tiles.w[tile + 1u], y0 = tiles.w[tile + 2u], z0 = tiles.w[tile + 3u];
    const uint size = tiles.w[tile + 4u];
    const uint x1 = x0 + (size & 255u), y1 = y0 + ((size >> 8) & 255u), z1 = z0 + ((size >> 16) & 255u);

    const uint r = pc.record_base + 9u * tri;
    const dvec3 p0 = dvec3(records.v[r], records.v[r + 1u], records.v[r + 2u]);
    const dvec3 p1 = dvec3(records.v[r + 3u], records.v[r + 4u], records.v[r + 5u]);
    const dvec3 p2 = dvec3(records.v[r + 6u], records.v[r + 7u], records.v[r + 8u]);
    const double h = 0.5;
    precise dvec3 e0 = p1 - p0;
    precise dvec3 e1 = p2 - p1;
    precise dvec3 e2 = p0 - p2;
    precise dvec3 f = p2 - p0;
    precise double nx = e0.y * f.z - e0.z * f.y;
    precise double ny = e0.z * f.x - e0.x * f.z;
    precise double nz = e0.x * f.y - e0.y * f.x;
    precise double plane_r = h * ((abs(nx) + abs(ny)) + abs(nz));
    const dvec3 r0 = edge_radii(e0, h), r1 = edge_radii(e1, h), r2 = edge_radii(e2, h);

    for (uint z = z0; z <= z1; ++z) {
        for (uint y = y0; y <= y1; ++y) {
            const uint row = pc.dims_x * (y + pc.dims_y * z);
            // The hits of one row go to at most two words: gather them, one atomic per word.
            // Everything that does not depend on x, once per row: the same operations on the same
            // operands as per voxel, so the same doubles. The tests only combine into "no axis
            // separates", so their order is free.
            precise double cy = double(y) + 0.5;
            precise double cz = double(z) + 0.5;
            precise dvec2 q0yz = dvec2(p0.y - cy, p0.z - cz);
            precise dvec2 q1yz = dvec2(p1.y - cy, p1.z - cz);
            precise dvec2 q2yz = dvec2(p2.y - cy, p2.z - cz);
            if (separated(q0yz.x, q1yz.x, q2yz.x, h) || separated(q0yz.y, q1yz.y, q2yz.y, h)) continue;
            if (edge_separates_x(e0, r0.x, q0yz, q1yz, q2yz) || edge_separates_x(e1, r1.x, q0yz, q1yz, q2yz) ||
                edge_separates_x(e2, r2.x, q0yz, q1yz, q2yz))
                continue;
            uint word = 0xffffffffu;
            uint mask = 0u;
            for (uint x = x0; x <= x1; ++x) {
                precise double cx = double(x) + 0.5;
                precise dvec3 q0 = dvec3(p0.x - cx, q0yz);
                precise dvec3 q1 = dvec3(p1.x - cx, q1yz);
                precise dvec3 q2 = dvec3(p2.x - cx, q2yz);
                // The plane first: it rejects most of a row's voxels.
                precise double d = (nx * q0.x + ny * q0.y) + nz * q0.z;
                if (abs(d) > plane_r) continue;
                if (separated(q0.x, q1.x, q2.x, h)) continue;
                if (edge_separates_yz(e0, r0, q0, q1, q2) || edge_separates_yz(e1, r1, q0, q1, q2) ||
                    edge_separates_yz(e2, r2, q0, q1, q2))
                    continue;
                const uint i = row + x;
                if ((i >> 5) != word) {
                    if (mask != 0u) atomicOr(bits.w[word - pc.word_base], mask);
                    word = i >> 5;
                    mask = 0u;
                }
                mask |= 1u << (i & 31u);
            }
            if (mask != 0u) atomicOr(bits.w[word - pc.word_base], mask);
        }
    }
}
