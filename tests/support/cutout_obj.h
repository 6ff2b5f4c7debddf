// builtin:cutout written out as OBJ + MTL with its cut-outs in MTL terms: the grille's alpha as a grey
// map_d (a binary PGM, which stb_image reads; no map_Kd, so the loader pairs the mask with white) and the
// BLEND panel's alpha 0.3 as `Tr 0.7` (tinyobjloader reads d = 1 - Tr). Positions are written with 9
// significant digits and uvs are 0 or 1, so the loaded triangles are the built-in ones bit for bit and the
// voxelizers must give the same grid. The point light is not written (OBJ has none).
#pragma once
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/scene/scene.h"

namespace skelgi::test {

inline std::filesystem::path write_cutout_obj(const std::filesystem::path& dir) {
    Result<Scene> s = load_scene("builtin:cutout");
    if (!s) return {};
    std::filesystem::create_directories(dir);
    std::ostringstream mtl, obj;
    mtl.precision(9);
    obj.precision(9);
    obj << "mtllib cutout.mtl\n";
    for (const Material& m : s->materials) {
        mtl << "newmtl " << m.name << "\nKd " << m.albedo.x << " " << m.albedo.y << " " << m.albedo.z << "\n";
        if (m.albedo_texture >= 0) {
            const Texture& t = s->textures[std::size_t(m.albedo_texture)];
            const std::string file = m.name + "_mask.pgm";
            std::ofstream pgm(dir / file, std::ios::binary);
            pgm << "P5\n" << t.width << " " << t.height << "\n255\n";
            for (std::size_t i = 3; i < t.rgba8.size(); i += 4) pgm.put(char(t.rgba8[i]));
            mtl << "map_d " << file << "\n";
        } else if (m.cut_out()) {
            mtl << "Tr " << 1.0f - m.alpha << "\n";
        }
    }
    // Normals too, so that the loader turns the same triangles round to face them as the built-in ones.
    std::size_t base = 1, uv_base = 1;
    for (const Mesh& mesh : s->meshes) {
        obj << "g " << mesh.name << "\nusemtl " << s->materials[mesh.material].name << "\n";
        for (const glm::vec3& p : mesh.positions) obj << "v " << p.x << " " << p.y << " " << p.z << "\n";
        for (const glm::vec3& n : mesh.normals) obj << "vn " << n.x << " " << n.y << " " << n.z << "\n";
        for (const glm::vec2& uv : mesh.uvs) obj << "vt " << uv.x << " " << 1.0f - uv.y << "\n";
        for (std::size_t t = 0; t < mesh.indices.size(); t += 3) {
            obj << "f";
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t v = mesh.indices[t + std::size_t(k)];
                obj << " " << base + v << "/";
                if (!mesh.uvs.empty()) obj << uv_base + v;
                obj << "/" << base + v;
            }
            obj << "\n";
        }
        base += mesh.positions.size();
        uv_base += mesh.uvs.size();
    }
    std::ofstream(dir / "cutout.mtl", std::ios::binary) << mtl.str();
    std::ofstream(dir / "cutout.obj", std::ios::binary) << obj.str();
    return dir / "cutout.obj";
}

}  // namespace skelgi::test
