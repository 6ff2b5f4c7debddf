// Scenes authored in code. Every wall is a thin closed box that overlaps its neighbours, so the void
// inside is sealed from the outside at any voxel resolution, and each wall's inner face points into the
// room. Lengths in metres, point-light intensity in W/sr.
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

// Classic Cornell box (reflectances from the Cornell data), closed on the camera side too so that the
// void is sealed: interior [-1, 1] x [0, 2] x [-1, 1].
Scene cornell() {
    Scene s;
    const auto white = add_material(s, "white", {0.73f, 0.73f, 0.73f});
    const auto red = add_material(s, "red", {0.63f, 0.065f, 0.05f});
    const auto green = add_material(s, "green", {0.14f, 0.45f, 0.091f});
    const float t = kWall;
    add_box_minmax(add_mesh(s, "floor", white), {-1 - t, -t, -1 - t}, {1 + t, 0, 1 + t});
    add_box_minmax(add_mesh(s, "ceiling", white), {-1 - t, 2, -1 - t}, {1 + t, 2 + t, 1 + t});
    add_box_minmax(add_mesh(s, "back_wall", white), {-1 - t, -t, -1 - t}, {1 + t, 2 + t, -1});
    add_box_minmax(add_mesh(s, "front_wall", white), {-1 - t, -t, 1}, {1 + t, 2 + t, 1 + t});
    add_box_minmax(add_mesh(s, "left_wall", red), {-1 - t, -t, -1 - t}, {-1, 2 + t, 1 + t});
    add_box_minmax(add_mesh(s, "right_wall", green), {1, -t, -1 - t}, {1 + t, 2 + t, 1 + t});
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

    const float t = kWall;
    add_box_minmax(add_mesh(s, "floor", white), {-1 - t, -t, -1 - t}, {1 + t, 0, 1 + t});
    add_box_minmax(add_mesh(s, "ceiling", white), {-1 - t, 2, -1 - t}, {1 + t, 2 + t, 1 + t});
    add_box_minmax(add_mesh(s, "back_wall", white), {-1 - t, -t, -1 - t}, {1 + t, 2 + t, -1});
    add_box_minmax(add_mesh(s, "front_wall", white), {-1 - t, -t, 1}, {1 + t, 2 + t, 1 + t});
    add_box_minmax(add_mesh(s, "left_wall", red), {-1 - t, -t, -1 - t}, {-1, 2 + t, 1 + t});
    add_box_minmax(add_mesh(s, "right_wall", white), {1, -t, -1 - t}, {1 + t, 2 + t, 1 + t});
    add_horizontal_quad(add_mesh(s, "grille_top", grille_mat), 1.21f, -0.8f, 0.8f, -0.8f, 0.8f, true);
    add_horizontal_quad(add_mesh(s, "grille_bottom", grille_mat), 1.2f, -0.8f, 0.8f, -0.8f, 0.8f, false);
    add_box_minmax(add_mesh(s, "ghost", ghost_mat), {-0.5f, 0.0f, -0.45f}, {0.5f, 0.9f, -0.4f});
    s.lights.push_back(point_light("lamp", {0.0f, 1.8f, 0.0f}, {10.0f, 10.0f, 10.0f}));
    // Under the grille looking up through it; above it looking down at the striped floor.
    s.cameras.push_back(camera("default", {0.0f, 0.35f, 0.95f}, {0.0f, 1.1f, -0.4f}, 60.0f));
    s.cameras.push_back(camera("floor", {0.85f, 1.85f, 0.85f}, {-0.1f, 0.0f, -0.1f}, 60.0f));
    return s;
}

}  // namespace

Result<Scene> load_builtin(const std::string& spec) {
    const std::string body = spec.substr(std::string("builtin:").size());
    const std::size_t q = body.find('?');
    const std::string name = body.substr(0, q);
    const std::string query = q == std::string::npos ? std::string() : body.substr(q + 1);
    Scene s;
    if (name == "cornell" || name == "corridor" || name == "cutout") {
        if (!query.empty()) return make_error(fmt::format("{}: builtin:{} takes no options", spec, name));
        s = name == "cornell" ? cornell() : name == "cutout" ? cutout() : corridor();
    } else if (name == "two-rooms") {
        bool closed = false;
        if (query == "door=closed") {
            closed = true;
        } else if (!query.empty() && query != "door=open") {
            return make_error(fmt::format("{}: unknown option '{}' (expected door=open or door=closed)", spec, query));
        }
        s = two_rooms(closed);
    } else {
        return make_error(fmt::format("{}: unknown built-in scene (expected cornell, two-rooms, corridor or cutout)", spec));
    }
    s.source = spec;
    return s;
}

}  // namespace skelgi
