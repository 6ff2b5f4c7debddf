// Scenes authored in code. Every wall is a thin closed box that overlaps its neighbours, so the void
// inside is sealed from the outside at any voxel resolution, and each wall's inner face points into the
// room. Lengths in metres, point-light intensity in W/sr.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <utility>
#include <vector>

#include <fmt/core.h>

#include "engine/scene/geometry.h"
#include "engine/scene/loaders.h"

namespace skelgi {
namespace {

std::uint32_t add_material(Scene& s, std::string name, glm::vec3 albedo) {
    Material m;
    m.name = std::move(name);
    m.albedo = albedo;
    s.materials.push_back(std::move(m));
    return std::uint32_t(s.materials.size() - 1);
}

Mesh& add_mesh(Scene& s, std::string name, std::uint32_t material) {
    Mesh m;
    m.name = std::move(name);
    m.material = material;
    s.meshes.push_back(std::move(m));
    return s.meshes.back();
}

Light point_light(std::string name, glm::vec3 position, glm::vec3 intensity) {
    Light l;
    l.name = std::move(name);
    l.type = LightType::Point;
    l.position = position;
    l.intensity = intensity;
    return l;
}

Camera camera(std::string name, glm::vec3 eye, glm::vec3 target, float fov_y_deg) {
    Camera c;
    c.name = std::move(name);
    c.eye = eye;
    c.target = target;
    c.fov_y_deg = fov_y_deg;
    return c;
}

constexpr float kWall = 0.1f;  // wall thickness: thin, yet several voxels at the resolutions we use

// Interior [lo, hi]; each wall box extends over the corners so neighbouring walls overlap.
void add_room_shell(Scene& s, glm::vec3 lo, glm::vec3 hi, std::uint32_t floor_mat, std::uint32_t ceiling_mat,
                    std::uint32_t wall_mat, const std::string& prefix) {
    const float t = kWall;
    add_box_minmax(add_mesh(s, prefix + "floor", floor_mat), {lo.x - t, lo.y - t, lo.z - t}, {hi.x + t, lo.y, hi.z + t});
    add_box_minmax(add_mesh(s, prefix + "ceiling", ceiling_mat), {lo.x - t, hi.y, lo.z - t}, {hi.x + t, hi.y + t, hi.z + t});
    Mesh& walls = add_mesh(s, prefix + "walls", wall_mat);
    add_box_minmax(walls, {lo.x - t, lo.y - t, lo.z - t}, {hi.x + t, hi.y + t, lo.z});  // back (-z)
    add_box_minmax(walls, {lo.x - t, lo.y - t, hi.z}, {hi.x + t, hi.y + t, hi.z + t});  // front (+z)
    add_box_minmax(walls, {lo.x - t, lo.y - t, lo.z - t}, {lo.x, hi.y + t, hi.z + t});  // -x
    add_box_minmax(walls, {hi.x, lo.y - t, lo.z - t}, {hi.x + t, hi.y + t, hi.z + t});  // +x
}

// The Cornell box's closed shell around [-1, 1] x [0, 2] x [-1, 1]: one mesh per wall, white but for the
// left and right walls.
void add_cornell_shell(Scene& s, std::uint32_t white, std::uint32_t left, std::uint32_t right) {
    const float t = kWall;
    add_box_minmax(add_mesh(s, "floor", white), {-1 - t, -t, -1 - t}, {1 + t, 0, 1 + t});
    add_box_minmax(add_mesh(s, "ceiling", white), {-1 - t, 2, -1 - t}, {1 + t, 2 + t, 1 + t});
    add_box_minmax(add_mesh(s, "back_wall", white), {-1 - t, -t, -1 - t}, {1 + t, 2 + t, -1});
    add_box_minmax(add_mesh(s, "front_wall", white), {-1 - t, -t, 1}, {1 + t, 2 + t, 1 + t});
    add_box_minmax(add_mesh(s, "left_wall", left), {-1 - t, -t, -1 - t}, {-1, 2 + t, 1 + t});
    add_box_minmax(add_mesh(s, "right_wall", right), {1, -t, -1 - t}, {1 + t, 2 + t, 1 + t});
}

// Classic Cornell box (reflectances from the Cornell data), closed on the camera side too so that the
// void is sealed: interior [-1, 1] x [0, 2] x [-1, 1].
Scene cornell() {
    Scene s;
    const auto white = add_material(s, "white", {0.73f, 0.73f, 0.73f});
    const auto red = add_material(s, "red", {0.63f, 0.065f, 0.05f});
    const auto green = add_material(s, "green", {0.14f, 0.45f, 0.091f});
    add_cornell_shell(s, white, red, green);
    // The two blocks stand on the floor, sunk slightly into it so they touch without a sliver of void.
    add_box(add_mesh(s, "short_block", white), {0.33f, 0.29f, 0.3f}, {0.3f, 0.3f, 0.3f}, -17.0f);
    add_box(add_mesh(s, "tall_block", white), {-0.34f, 0.59f, -0.3f}, {0.3f, 0.6f, 0.3f}, 18.0f);
    s.lights.push_back(point_light("ceiling_light", {0.0f, 1.9f, 0.0f}, {10.0f, 10.0f, 10.0f}));
    s.cameras.push_back(camera("default", {0.0f, 1.0f, 0.95f}, {0.0f, 1.0f, -1.0f}, 60.0f));
    return s;
}

// Two 4 x 3 x 4 m rooms side by side along x, split by a wall at x = 0 with one 1 x 2.1 m doorway.
Scene two_rooms(bool door_closed) {
    Scene s;
    const auto white = add_material(s, "white", {0.75f, 0.75f, 0.75f});
    const auto floor = add_material(s, "floor", {0.5f, 0.45f, 0.4f});
    const auto wood = add_material(s, "door", {0.45f, 0.3f, 0.18f});
    add_room_shell(s, {-4, 0, -2}, {4, 3, 2}, floor, white, white, "");
    const float h = 0.5f * kWall;
    Mesh& divider = add_mesh(s, "divider", white);
    add_box_minmax(divider, {-h, -kWall, -2 - kWall}, {h, 3 + kWall, -0.5f});  // beside the doorway (-z)
    add_box_minmax(divider, {-h, -kWall, 0.5f}, {h, 3 + kWall, 2 + kWall});    // beside the doorway (+z)
    add_box_minmax(divider, {-h, 2.1f, -0.6f}, {h, 3 + kWall, 0.6f});          // lintel
    if (door_closed) {
        // Thinner than the divider and overlapping the frame on every side, so the doorway is sealed.
        add_box_minmax(add_mesh(s, "door", wood), {-0.6f * h, -kWall, -0.55f}, {0.6f * h, 2.15f, 0.55f});
    }
    s.lights.push_back(point_light("lamp", {-2.0f, 2.6f, 0.0f}, {20.0f, 19.0f, 17.0f}));
    s.cameras.push_back(camera("default", {-3.6f, 1.6f, 1.6f}, {0.0f, 1.1f, 0.0f}, 60.0f));
    s.cameras.push_back(camera("dark", {3.6f, 1.6f, -1.6f}, {0.0f, 1.1f, 0.0f}, 60.0f));
    return s;
}

// The options of builtin:thin-wall (docs/scenes.md).
struct ThinWallOptions {
    float wall = 0.03f;   // every wall's thickness, metres
    float shift = 0.0f;   // the divider's centre x, metres
    float tilt = 0.0f;    // degrees: the divider leans by this along z and along y
    bool sun = false;     // the lit room open to the sky under a sun (else closed, with a point light)
};

// Two 4 x 3 x 4 m rooms side by side along x (interior x in [-4, 4], y in [0, 3], z in [-2, 2]) split by a
// divider with no opening, every wall `wall` thick. The divider's mid-plane is x = shift + tan(tilt) (z +
// y - 1.5): with a tilt its normal has three non-zero components, so it crosses the voxel lattice
// diagonally. The room at x < divider is lit (a point light, or with `sun` open to the sky under a sun);
// the other is sealed: the exact irradiance there is 0.
Scene thin_wall(const ThinWallOptions& o) {
    Scene s;
    const auto white = add_material(s, "white", {0.75f, 0.75f, 0.75f});
    const auto floor = add_material(s, "floor", {0.5f, 0.45f, 0.4f});
    const float t = o.wall;
    const glm::vec3 lo(-4, 0, -2), hi(4, 3, 2);
    add_box_minmax(add_mesh(s, "floor", floor), {lo.x - t, lo.y - t, lo.z - t}, {hi.x + t, lo.y, hi.z + t});
    Mesh& walls = add_mesh(s, "walls", white);
    add_box_minmax(walls, {lo.x - t, lo.y - t, lo.z - t}, {hi.x + t, hi.y + t, lo.z});  // back (-z)
    add_box_minmax(walls, {lo.x - t, lo.y - t, hi.z}, {hi.x + t, hi.y + t, hi.z + t});  // front (+z)
    add_box_minmax(walls, {lo.x - t, lo.y - t, lo.z - t}, {lo.x, hi.y + t, hi.z + t});  // -x
    add_box_minmax(walls, {hi.x, lo.y - t, lo.z - t}, {hi.x + t, hi.y + t, hi.z + t});  // +x
    // The divider: a sheared box from the floor's underside to the ceiling's top, into both long walls.
    const float k = std::tan(glm::radians(o.tilt));
    const auto mid = [&](float y, float z) { return o.shift + k * (z + y - 1.5f); };
    Mesh& divider = add_mesh(s, "divider", white);
    glm::vec3 corner[8];
    float top_min = hi.x;
    for (int c = 0; c < 8; ++c) {  // corner c: bit 0 the +x side, bit 1 the top, bit 2 the +z end
        const float y = (c & 2) ? hi.y + t : lo.y - t, z = (c & 4) ? hi.z + t : lo.z - t;
        corner[c] = {mid(y, z) + ((c & 1) ? 0.5f * t : -0.5f * t), y, z};
        if (c & 2) top_min = std::min(top_min, corner[c].x);
    }
    // Faces wound counter-clockwise seen from outside, four vertices each with the face's normal.
    const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (const auto& q : quads) {
        const auto base = std::uint32_t(divider.positions.size());
        const glm::vec3 n = glm::normalize(glm::cross(corner[q[1]] - corner[q[0]], corner[q[2]] - corner[q[1]]));
        for (int i : q) {
            divider.positions.push_back(corner[i]);
            divider.normals.push_back(n);
        }
        for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) divider.indices.push_back(base + i);
    }
    // The ceiling: over both rooms, or with a sun over the sealed room only (from the divider's top on).
    const float roof_x0 = o.sun ? top_min : lo.x - t;
    add_box_minmax(add_mesh(s, "ceiling", white), {roof_x0, hi.y, lo.z - t}, {hi.x + t, hi.y + t, hi.z + t});
    if (o.sun) {
        Light sun;
        sun.name = "sun";
        sun.type = LightType::Directional;
        sun.direction = -glm::normalize(glm::vec3(-0.35f, 0.86f, 0.37f));  // the atrium's
        sun.intensity = glm::vec3(20.0f, 19.0f, 17.0f);
        sun.angular_radius = glm::radians(0.27f);
        s.lights.push_back(sun);
    } else {
        s.lights.push_back(point_light("lamp", {-2.0f, 2.6f, 0.0f}, {20.0f, 19.0f, 17.0f}));
    }
    s.cameras.push_back(camera("default", {-3.6f, 1.6f, 1.6f}, {0.0f, 1.1f, 0.0f}, 60.0f));
    s.cameras.push_back(camera("dark", {3.6f, 1.6f, -1.6f}, {0.0f, 1.1f, 0.0f}, 60.0f));
    return s;
}

Result<ThinWallOptions> parse_thin_wall(const std::string& spec, const std::string& query) {
    ThinWallOptions o;
    std::size_t at = 0;
    while (at < query.size()) {
        const std::size_t end = std::min(query.find('&', at), query.size());
        const std::string item = query.substr(at, end - at);
        at = end + 1;
        const std::size_t eq = item.find('=');
        const std::string key = item.substr(0, eq), value = eq == std::string::npos ? std::string() : item.substr(eq + 1);
        if (key == "light") {
            if (value != "point" && value != "sun")
                return make_error(fmt::format("{}: light '{}': expected point or sun", spec, value));
            o.sun = value == "sun";
            continue;
        }
        float* target = key == "wall" ? &o.wall : key == "shift" ? &o.shift : key == "tilt" ? &o.tilt : nullptr;
        if (!target)
            return make_error(fmt::format("{}: unknown option '{}' (expected wall=M, shift=M, tilt=DEG or light=point|sun)", spec, item));
        char* stop = nullptr;
        const float v = std::strtof(value.c_str(), &stop);
        const bool number = !value.empty() && stop == value.c_str() + value.size() && std::isfinite(v);
        const bool in_range = key == "wall" ? v > 0.0f && v <= 0.5f : key == "shift" ? std::abs(v) <= 0.5f : v >= 0.0f && v <= 30.0f;
        if (!number || !in_range)
            return make_error(fmt::format("{}: {} '{}': expected {}", spec, key, value,
                                          key == "wall" ? "metres in (0, 0.5]" : key == "shift" ? "metres in [-0.5, 0.5]" : "degrees in [0, 30]"));
        *target = v;
    }
    return o;
}

// An S-shaped corridor: three 3 m wide legs along x joined by two U-turns, in a 10 x 3 x 9.2 m shell.
// Leg 1 z in [0, 3], turn at x > 8; leg 2 z in [3.1, 6.1], turn at x < 2; leg 3 z in [6.2, 9.2].
Scene corridor() {
    Scene s;
    const auto beige = add_material(s, "beige", {0.75f, 0.75f, 0.75f});
    const auto red = add_material(s, "red", {0.75f, 0.15f, 0.15f});
    add_room_shell(s, {0, 0, 0}, {10, 3, 9.2f}, beige, beige, beige, "");
    Mesh& partitions = add_mesh(s, "partitions", red);
    add_box_minmax(partitions, {-kWall, -kWall, 3.0f}, {8.0f, 3 + kWall, 3.1f});
    add_box_minmax(partitions, {2.0f, -kWall, 6.1f}, {10 + kWall, 3 + kWall, 6.2f});
    s.lights.push_back(point_light("end_light", {0.6f, 2.5f, 1.5f}, {30.0f, 30.0f, 30.0f}));
    s.cameras.push_back(camera("default", {9.5f, 1.6f, 1.5f}, {0.6f, 1.6f, 1.5f}, 60.0f));
    s.cameras.push_back(camera("dark", {9.5f, 1.6f, 7.7f}, {2.0f, 1.4f, 7.7f}, 60.0f));
    return s;
}

// One rectangle in the plane y = y0 over [x0, x1] x [z0, z1], facing +y or -y, uv (0, 0) at (x0, z0) and
// (1, 1) at (x1, z1).
void add_horizontal_quad(Mesh& mesh, float y0, float x0, float x1, float z0, float z1, bool up) {
    const auto base = std::uint32_t(mesh.positions.size());
    const glm::vec3 n(0.0f, up ? 1.0f : -1.0f, 0.0f);
    for (const glm::vec2 c : {glm::vec2(0, 0), glm::vec2(0, 1), glm::vec2(1, 1), glm::vec2(1, 0)}) {
        mesh.positions.push_back({x0 + c.x * (x1 - x0), y0, z0 + c.y * (z1 - z0)});
        mesh.normals.push_back(n);
        mesh.uvs.push_back(c);
    }
    // Counter-clockwise seen from +y; finalize_scene's orient_to_normals turns the downward one round.
    for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) mesh.indices.push_back(base + i);
}

// A closed 2 x 2 x 2 m room (interior [-1, 1] x [0, 2] x [-1, 1]) with a point light under the ceiling and
// a horizontal grille below it: a 1.6 x 1.6 m alpha-masked (MASK, cutoff 0.5) quad pair at y = 1.2 whose
// 16 x 16 texture is opaque on every fourth texel row and column (bars 0.1 m wide) and transparent between
// (holes 0.3 m wide), so light falls through the holes and the bars' shadows stripe the floor. A BLEND
// panel of alpha 0.3 (read as MASK at 0.5, so wholly cut out) stands in the room and must vanish
// everywhere. Tests of the alpha test in the rasterizer, the voxelizers and the tracer use it.
Scene cutout() {
    Scene s;
    const auto white = add_material(s, "white", {0.73f, 0.73f, 0.73f});
    const auto red = add_material(s, "red", {0.63f, 0.065f, 0.05f});
    Texture grille_texture{"grille", 16, 16, {}};
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            const bool bar = x % 4 == 0 || y % 4 == 0;
            for (int c = 0; c < 3; ++c) grille_texture.rgba8.push_back(255);
            grille_texture.rgba8.push_back(bar ? 255 : 0);
        }
    s.textures.push_back(std::move(grille_texture));
    Material grille;
    grille.name = "grille";
    grille.albedo = {0.2f, 0.3f, 0.8f};
    grille.albedo_texture = 0;
    grille.alpha_mode = AlphaMode::Mask;
    grille.alpha_cutoff = 0.5f;
    s.materials.push_back(grille);
    const auto grille_mat = std::uint32_t(s.materials.size() - 1);
    Material ghost;
    ghost.name = "ghost";
    ghost.albedo = {0.8f, 0.8f, 0.1f};
    ghost.alpha = 0.3f;
    ghost.alpha_mode = AlphaMode::Blend;
    s.materials.push_back(ghost);
    const auto ghost_mat = std::uint32_t(s.materials.size() - 1);

    add_cornell_shell(s, white, red, white);
    add_horizontal_quad(add_mesh(s, "grille_top", grille_mat), 1.21f, -0.8f, 0.8f, -0.8f, 0.8f, true);
    add_horizontal_quad(add_mesh(s, "grille_bottom", grille_mat), 1.2f, -0.8f, 0.8f, -0.8f, 0.8f, false);
    add_box_minmax(add_mesh(s, "ghost", ghost_mat), {-0.5f, 0.0f, -0.45f}, {0.5f, 0.9f, -0.4f});
    s.lights.push_back(point_light("lamp", {0.0f, 1.8f, 0.0f}, {10.0f, 10.0f, 10.0f}));
    // Under the grille looking up through it; above it looking down at the striped floor.
    s.cameras.push_back(camera("default", {0.0f, 0.35f, 0.95f}, {0.0f, 1.1f, -0.4f}, 60.0f));
    s.cameras.push_back(camera("floor", {0.85f, 1.85f, 0.85f}, {-0.1f, 0.0f, -0.1f}, 60.0f));
    return s;
}

// A wall in the plane z in [z0, z1] from x0 to x1, one storey [y0, y1], with `bays` round-headed openings
// (width w, springline `spring` above y0) between equal piers, and a parapet of height `sill` in each
// opening (0: none). Each arch is stepped: three bands whose open half-width is that of a semicircle at the
// band's top, so the opening is never wider than the arch. All boxes overlap the ones above and below.
void add_arcade(Mesh& mesh, float x0, float x1, float z0, float z1, float y0, float y1, int bays, float w, float spring,
                float sill) {
    const float pier = (x1 - x0 - float(bays) * w) / float(bays + 1);
    const float r = 0.5f * w;
    // Bands of 0.35, 0.175 and 0.175 m for r = 0.7: no piece thinner than 0.1 m (0.6 voxel at res 128).
    const float bands[4] = {0.0f, 0.5f * r, 0.75f * r, r};
    for (int b = 0; b <= bays; ++b) {
        const float px = x0 + float(b) * (pier + w);
        add_box_minmax(mesh, {px, y0 - kWall, z0}, {px + pier, y1 + kWall, z1});  // pier, into both slabs
    }
    for (int b = 0; b < bays; ++b) {
        const float a0 = x0 + pier + float(b) * (pier + w), c = a0 + r;
        const float s = y0 + spring;
        for (int k = 0; k < 3; ++k) {
            const float h = bands[k + 1];
            const float open = std::sqrt(std::max(0.0f, r * r - h * h));
            const float lo = s + bands[k], hi = s + h + 0.01f;  // bands overlap by 1 cm
            if (open <= 0.0f) {
                add_box_minmax(mesh, {a0 - 0.01f, lo, z0}, {a0 + w + 0.01f, hi, z1});
            } else {
                add_box_minmax(mesh, {a0 - 0.01f, lo, z0}, {c - open, hi, z1});
                add_box_minmax(mesh, {c + open, lo, z0}, {a0 + w + 0.01f, hi, z1});
            }
        }
        add_box_minmax(mesh, {a0 - 0.01f, s + r, z0}, {a0 + w + 0.01f, y1 + kWall, z1});  // spandrel to the slab
        if (sill > 0.0f) add_box_minmax(mesh, {a0 - 0.01f, y0 - kWall, z0}, {a0 + w + 0.01f, y0 + sill, z1});
    }
}

// A Sponza-like courtyard, 20.3 x 8.3 x 11.3 m. The courtyard (x in [-6, 6], z in [-3, 3]) is open to the
// sky; on its long sides two storeys of galleries (z in [3.1, 5.5] and mirrored; floors y = 0 and 4.15)
// stand behind arcades of six round arches per storey (upper ones with a 1 m parapet); at each end a
// one-storey side room (x in [6.1, 10] and mirrored) is reached through a doorway from the courtyard and
// one from a gallery. Walls are thin on purpose: outer walls and slabs 0.15 m, the arcades 0.1 m, i.e.
// 0.92 and 0.62 voxel at res 128 (voxel 20.3 / 125 = 0.162 m). The sun (a directional light of 20 W/m^2
// at about 60 degrees elevation, with the real sun's disc) lights it through the open roof. Cameras: default (the courtyard), gallery (the
// north ground-floor gallery), side_room (the +x room, looking at its doorways).
Scene atrium() {
    Scene s;
    const auto stone = add_material(s, "stone", {0.55f, 0.5f, 0.42f});
    const auto plaster = add_material(s, "plaster", {0.75f, 0.72f, 0.66f});
    const auto sandstone = add_material(s, "sandstone", {0.7f, 0.58f, 0.45f});
    const auto tiles = add_material(s, "tiles", {0.5f, 0.22f, 0.18f});
    constexpr float T = 0.15f;  // outer walls and slabs
    constexpr float A = 0.1f;   // arcades
    // Floors: the courtyard and galleries in stone, the side rooms tiled.
    add_box_minmax(add_mesh(s, "floor", stone), {-6.1f, -T, -5.5f - T}, {6.1f, 0.0f, 5.5f + T});
    Mesh& room_floors = add_mesh(s, "room_floors", tiles);
    add_box_minmax(room_floors, {6.0f, -T, -5.5f - T}, {10.0f + T, 0.0f, 5.5f + T});
    add_box_minmax(room_floors, {-10.0f - T, -T, -5.5f - T}, {-6.0f, 0.0f, 5.5f + T});
    // Slabs: gallery floors (upper storey), gallery roofs, side-room roofs.
    Mesh& slabs = add_mesh(s, "slabs", plaster);
    for (float side : {1.0f, -1.0f}) {
        const float za = side > 0 ? 3.0f : -5.5f - T, zb = side > 0 ? 5.5f + T : -3.0f;
        add_box_minmax(slabs, {-6.1f, 4.0f, za}, {6.1f, 4.0f + T, zb});
        add_box_minmax(slabs, {-6.1f, 8.0f, za}, {6.1f, 8.0f + T, zb});
    }
    add_box_minmax(slabs, {6.0f, 4.0f, -5.5f - T}, {10.0f + T, 4.0f + T, 5.5f + T});
    add_box_minmax(slabs, {-10.0f - T, 4.0f, -5.5f - T}, {-6.0f, 4.0f + T, 5.5f + T});
    // Outer walls: the long sides (one storey at the side rooms, two along the galleries) and the ends.
    Mesh& walls = add_mesh(s, "walls", plaster);
    for (float side : {1.0f, -1.0f}) {
        const float za = side > 0 ? 5.5f : -5.5f - T, zb = za + T;
        add_box_minmax(walls, {-10.0f - T, -T, za}, {10.0f + T, 4.0f + T, zb});
        add_box_minmax(walls, {-6.1f, 4.0f, za}, {6.1f, 8.0f + T, zb});
        const float xa = side > 0 ? 10.0f : -10.0f - T;
        add_box_minmax(walls, {xa, -T, -5.5f - T}, {xa + T, 4.0f + T, 5.5f + T});
    }
    // The walls between the courtyard (and galleries) and the side rooms, two storeys, with 1.2 x 2.4 m
    // doorways: from the courtyard at z = 0 at both ends, from the north gallery at +x, the south at -x.
    for (float side : {1.0f, -1.0f}) {
        const float xa = side > 0 ? 6.0f : -6.0f - A, xb = xa + A;
        const float door = side > 0 ? 4.3f : -4.3f;  // the gallery doorway's centre
        std::vector<std::pair<float, float>> gaps = {{-0.6f, 0.6f}, {door - 0.6f, door + 0.6f}};
        std::sort(gaps.begin(), gaps.end());
        float z = -5.5f - T;
        for (const auto& [g0, g1] : gaps) {
            add_box_minmax(walls, {xa, -T, z}, {xb, 8.0f + T, g0});
            add_box_minmax(walls, {xa, 2.4f, g0 - 0.01f}, {xb, 8.0f + T, g1 + 0.01f});  // above the doorway
            z = g1;
        }
        add_box_minmax(walls, {xa, -T, z}, {xb, 8.0f + T, 5.5f + T});
    }
    // Arcades facing the courtyard: six arches per storey, the upper storey's behind a parapet.
    Mesh& arcades = add_mesh(s, "arcades", sandstone);
    for (float side : {1.0f, -1.0f}) {
        const float za = side > 0 ? 3.0f : -3.0f - A, zb = za + A;
        add_arcade(arcades, -6.0f, 6.0f, za, zb, 0.0f, 4.0f, 6, 1.4f, 2.3f, 0.0f);
        add_arcade(arcades, -6.0f, 6.0f, za, zb, 4.0f + T, 8.0f, 6, 1.4f, 2.1f, 1.0f);
    }
    Light sun;
    sun.name = "sun";
    sun.type = LightType::Directional;
    sun.direction = -glm::normalize(glm::vec3(-0.35f, 0.86f, 0.37f));
    sun.intensity = glm::vec3(20.0f, 19.0f, 17.0f);  // W/m^2 on a surface facing it
    sun.angular_radius = glm::radians(0.27f);        // the real sun's disc
    s.lights.push_back(sun);
    s.cameras.push_back(camera("default", {5.0f, 1.7f, 2.4f}, {-3.0f, 3.6f, -2.6f}, 60.0f));
    s.cameras.push_back(camera("gallery", {-5.5f, 1.7f, 4.4f}, {5.0f, 1.3f, 3.6f}, 60.0f));
    s.cameras.push_back(camera("side_room", {9.6f, 1.7f, -5.0f}, {6.0f, 1.1f, 0.6f}, 60.0f));
    return s;
}

// Each triangle as n x n sub-triangles on its lattice (same surface, n^2 times the triangles), for scale
// tests: builtin:atrium?detail=7 has 122 892 triangles. Flat meshes only (each sub-triangle takes its
// triangle's first vertex normal); uvs are dropped (the built-ins have none).
void tessellate(Mesh& mesh, int n) {
    Mesh out;
    out.name = mesh.name;
    out.material = mesh.material;
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const glm::dvec3 a(mesh.positions[mesh.indices[t]]), b(mesh.positions[mesh.indices[t + 1]]),
            c(mesh.positions[mesh.indices[t + 2]]);
        const glm::vec3 normal = mesh.normals[mesh.indices[t]];
        const auto base = std::uint32_t(out.positions.size());
        const auto index = [&](int i, int j) { return base + std::uint32_t(j * (n + 1) - j * (j - 1) / 2 + i); };
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i + j <= n; ++i) {
                out.positions.push_back(glm::vec3(a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n)));
                out.normals.push_back(normal);
            }
        for (int j = 0; j < n; ++j)
            for (int i = 0; i + j < n; ++i) {
                out.indices.insert(out.indices.end(), {index(i, j), index(i + 1, j), index(i, j + 1)});
                if (i + j + 1 < n) out.indices.insert(out.indices.end(), {index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)});
            }
    }
    mesh = std::move(out);
}

}  // namespace

Result<Scene> load_builtin(const std::string& spec) {
    const std::string body = spec.substr(std::string("builtin:").size());
    const std::size_t q = body.find('?');
    const std::string name = body.substr(0, q);
    const std::string query = q == std::string::npos ? std::string() : body.substr(q + 1);
    Scene s;
    if (name == "atrium" && query.starts_with("detail=")) {
        const std::string v = query.substr(7);
        const bool digits = !v.empty() && v.size() <= 2 && std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; });
        const int n = digits ? std::stoi(v) : 0;
        if (n < 1 || n > 16) return make_error(fmt::format("{}: detail '{}': expected 1..16 (sub-triangles per edge)", spec, v));
        s = atrium();
        for (Mesh& m : s.meshes) tessellate(m, n);
    } else if (name == "cornell" || name == "corridor" || name == "cutout" || name == "atrium") {
        if (!query.empty() && name == "atrium")
            return make_error(fmt::format("{}: unknown option '{}' (expected detail=N)", spec, query));
        if (!query.empty()) return make_error(fmt::format("{}: builtin:{} takes no options", spec, name));
        s = name == "cornell" ? cornell() : name == "cutout" ? cutout() : name == "atrium" ? atrium() : corridor();
    } else if (name == "thin-wall") {
        Result<ThinWallOptions> o = parse_thin_wall(spec, query);
        if (!o) return o.error();
        s = thin_wall(*o);
    } else if (name == "two-rooms") {
        bool closed = false;
        if (query == "door=closed") {
            closed = true;
        } else if (!query.empty() && query != "door=open") {
            return make_error(fmt::format("{}: unknown option '{}' (expected door=open or door=closed)", spec, query));
        }
        s = two_rooms(closed);
    } else {
        return make_error(fmt::format("{}: unknown built-in scene (expected cornell, two-rooms, thin-wall, corridor, cutout or atrium)", spec));
    }
    s.source = spec;
    return s;
}

}  // namespace skelgi
