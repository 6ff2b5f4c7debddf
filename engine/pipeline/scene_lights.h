// From a loaded Scene to what the skeleton side needs: its lights as LightSources and, for the
// reflective heuristic, surface samples mapped to nodes.
#pragma once
#include <string>
#include <vector>

#include "engine/scene/scene.h"
#include "skeleton/graph.h"
#include "skeleton/grid.h"
#include "skeleton/light_table.h"
#include "skeleton/reflectivity.h"

namespace skelgi {

// One LightSource per Scene light, in scene order. Area lights: centre = area-weighted centroid of the
// emitter mesh, normal = its area-weighted mean normal, radiance = its material's emission.
std::vector<LightSource> light_sources(const Scene& scene);

// The intensity (W/sr, RGB) of a point light a user adds to a scene, and where it came from: the first
// point or spot light's intensity; else, with only area lights, the isotropic intensity of the brightest
// one's flux (mean_intensity: the new lamp sends out as much light as that emitter); else, with a sun, the
// intensity that gives the sun's irradiance at half the bounds' diagonal; else the intensity that gives
// config::kDefaultLightIrradiance there (default_light's rule at the scene's size).
struct AddedLightPower {
    glm::vec3 intensity{0.0f};
    std::string rule;  // which of the three, for the message: "as <name>", "the flux of <name>", "the scene's size"
};
AddedLightPower added_light_power(const Scene& scene, const std::vector<LightSource>& sources);

// A light moved by `distance` as the benchmarks move lights: a point, spot or area light along +x; a sun,
// which has no position, turned about +y by the angle that moves a shadow that far at `reach` from its caster.
void nudge_light(LightSource& source, double distance, double reach);
void nudge_light(Light& light, double distance, double reach);

// Average oriented reflectivity per node: every triangle is sampled (about `samples_per_voxel_area`
// points per voxel face of area, at least one), each sample mapped to a node with node_for_surface_point
// and weighted by the area it stands for and its material's albedo (texture ignored).
NodeReflectivity scene_reflectivity(const Scene& scene, const VoxelGrid& grid, const VoxelNodeMap& map,
                                    std::uint32_t node_count, double samples_per_voxel_area = 1.0);

}  // namespace skelgi
