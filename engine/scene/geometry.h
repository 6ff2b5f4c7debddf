// Geometry helpers shared by the loaders and the built-in scenes: polygon triangulation, normals, boxes.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "engine/scene/scene.h"

namespace skelgi {

// Newell's normal of a (possibly non-planar, non-convex) polygon: its length is twice the polygon's area
// and it points to the side from which the vertices run counter-clockwise.
glm::dvec3 newell_normal(std::span<const glm::dvec3> polygon);

// Ear clipping in the polygon's best-fit plane (the plane of its Newell normal). Returns indices into
// `polygon`, 3 per triangle, wound like the polygon. Correct for simple non-convex polygons; degenerate
// or self-intersecting input still terminates and yields n - 2 triangles.
std::vector<std::uint32_t> triangulate_polygon(std::span<const glm::dvec3> polygon);

// Geometric normal of triangle (a, b, c), counter-clockwise front; zero for a degenerate triangle.
glm::vec3 face_normal(glm::vec3 a, glm::vec3 b, glm::vec3 c);

// Gives every triangle its own three vertices carrying the face normal. Used when a file has no normals:
// architectural scenes are mostly flat, and averaging across a wall corner would bend both walls' normals.
void make_flat_normals(Mesh& mesh);

// Where supplied vertex normals disagree with a triangle's winding, flips the winding so that the front
// (counter-clockwise) side is the side the normals point to: one-sided emitters depend on it.
void orient_to_normals(Mesh& mesh);

// Appends a closed box (12 triangles, normals facing out), rotated by `yaw_deg` about +y around its centre.
void add_box(Mesh& mesh, glm::vec3 center, glm::vec3 half_extent, float yaw_deg = 0.0f);

// Appends an axis-aligned closed box given by its corners.
void add_box_minmax(Mesh& mesh, glm::vec3 lo, glm::vec3 hi);

// One Light{Area} per mesh whose material emits (glTF emissiveFactor, OBJ Ke): emitters are lights.
void add_emissive_mesh_lights(Scene& scene);

}  // namespace skelgi
