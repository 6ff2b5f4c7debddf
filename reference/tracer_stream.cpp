// The batched path loop: a batch of irradiance paths (the samples of one query point, or one sample of
// every pixel of an image row) advanced together, vertex by vertex. At each step the light samples' shadow
// rays of all live paths go to Embree as one rtcOccluded1M stream and their cosine rays as one
// rtcIntersect1M stream, instead of one rtcOccluded1/rtcIntersect1 call per ray. Each path draws from its
// own random stream in the same order as the one-ray loop (Tracer::Impl::irradiance_path), so the two
// loops estimate the same thing sample for sample; tests/reference checks that they agree.
#include "reference/tracer_impl.h"

namespace skelgi::reference {

void Tracer::Impl::irradiance_paths(std::vector<StreamPath>& paths, int max_bounces, StreamScratch& s,
                                    std::uint64_t& rays) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);  // incoherent: diffuse bounces scatter everywhere
    for (;;) {
        s.shadow.clear();
        s.shadow_path.clear();
        s.shadow_light.clear();
        s.bounce.clear();
        s.bounce_path.clear();
        for (std::uint32_t i = 0; i < paths.size(); ++i) {
            StreamPath& sp = paths[i];
            if (!sp.alive) continue;
            PathState& p = sp.state;
            const LightSample ls = prepare_light_sample(p.x, p.n, sp.rng);
            if (ls.valid) {
                ++rays;
                const glm::vec3 weighted = p.throughput * p.brdf * ls.contribution;
                if (!ls.needs_ray) {
                    add_light_sample(p, weighted);
                } else {
                    s.shadow.push_back(make_ray(ls.org, ls.dir, ls.tfar));
                    s.shadow_path.push_back(i);
                    s.shadow_light.push_back(weighted);
                }
            }
            if (!start_bounce(p, sp.rng)) {
                sp.alive = false;  // its pending shadow ray still counts below
                continue;
            }
            ++rays;
            s.bounce.push_back(make_ray_hit(p.x + p.n * eps, p.wi));
            s.bounce_path.push_back(i);
        }
        if (s.shadow.empty() && s.bounce.empty()) return;
        if (!s.shadow.empty())
            rtcOccluded1M(scene, &ctx, s.shadow.data(), unsigned(s.shadow.size()), sizeof(RTCRay));
        if (!s.bounce.empty())
            rtcIntersect1M(scene, &ctx, s.bounce.data(), unsigned(s.bounce.size()), sizeof(RTCRayHit));
        // Shadow results first: they belong to the vertex the path is still at (its depth).
        for (std::size_t k = 0; k < s.shadow.size(); ++k)
            if (s.shadow[k].tfar >= 0.0f) add_light_sample(paths[s.shadow_path[k]].state, s.shadow_light[k]);
        for (std::size_t k = 0; k < s.bounce.size(); ++k) {
            StreamPath& sp = paths[s.bounce_path[k]];
            const RTCRayHit& rh = s.bounce[k];
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
                sp.alive = false;
                continue;
            }
            sp.alive = continue_at_hit(sp.state, hit_of(rh), sp.rng, max_bounces);
        }
    }
}

}  // namespace skelgi::reference
