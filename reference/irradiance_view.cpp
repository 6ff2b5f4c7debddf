#include "reference/irradiance_view.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <system_error>

#include <fmt/core.h>

#include "util/atomic_file.h"
#include "util/colour.h"
#include "util/legend.h"

namespace skelgi::reference {

namespace {

// FNV-1a, 64 bits: a content key, not a defence against crafted collisions.
class Fnv1a {
public:
    void bytes(const void* data, std::size_t size) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < size; ++i) h_ = (h_ ^ p[i]) * 0x100000001B3ULL;
    }
    template <class T>
    void value(const T& v) { bytes(&v, sizeof(T)); }
    template <class T>
    void vector(const std::vector<T>& v) {
        value(v.size());
        if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
    }
    void string(const std::string& s) {
        value(s.size());
        bytes(s.data(), s.size());
    }
    std::uint64_t digest() const { return h_; }

private:
    std::uint64_t h_ = 0xCBF29CE484222325ULL;
};

}  // namespace

std::filesystem::path default_reference_cache_dir() {
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
        return std::filesystem::path(xdg) / "skelgi" / "reference";
    if (const char* home = std::getenv("HOME"); home && *home)
        return std::filesystem::path(home) / ".cache" / "skelgi" / "reference";
    return std::filesystem::path("skelgi-cache") / "reference";
}

std::string reference_view_key(const Scene& scene, const Camera& camera, std::uint32_t width, std::uint32_t height,
                               int spp, std::uint64_t seed) {
    Fnv1a h;
    h.value(kTracerVersion);
    h.value(scene.meshes.size());
    for (const Mesh& m : scene.meshes) {
        h.vector(m.positions);
        h.vector(m.uvs);
        h.vector(m.indices);
        h.value(m.material);
    }
    h.value(scene.materials.size());
    for (const Material& m : scene.materials) {
        h.value(m.albedo);
        h.value(m.albedo_texture);
        h.value(m.emission);
    }
    h.value(scene.textures.size());
    for (const Texture& t : scene.textures) {
        h.value(t.width);
        h.value(t.height);
        h.vector(t.rgba8);
    }
    h.value(scene.lights.size());
    for (const Light& l : scene.lights) {
        h.value(l.type);
        h.value(l.position);
        h.value(l.intensity);
        h.value(l.direction);
        h.value(l.inner_cone);
        h.value(l.outer_cone);
        h.value(l.mesh);
    }
    h.value(camera.eye);
    h.value(camera.target);
    h.value(camera.up);
    h.value(camera.fov_y_deg);
    h.value(width);
    h.value(height);
    h.value(spp);
    h.value(seed);
    return fmt::format("{:016x}", h.digest());
}

glm::vec3 false_colour(float t) {
    t = std::clamp(t, 0.0f, 1.0f) * 4.0f;
    return glm::clamp(glm::vec3(t - 2.0f, t < 2.0f ? t : 4.0f - t, 2.0f - t), glm::vec3(0.0f), glm::vec3(1.0f));
}

std::vector<std::uint8_t> irradiance_view_rgba8(const Image& irradiance, FalseColourRange range) {
    const auto w = std::size_t(irradiance.width), h = std::size_t(irradiance.height);
    std::vector<std::uint8_t> out(w * h * 4, 255);
    const float span = range.log10_max - range.log10_min;
    // The renderer's strip: fragments whose centre y is below size - max(8, h / 16) (y down from the top).
    const float strip = float(legend_strip_rows(std::uint32_t(h)));
    const float px_per_decade = float(w) / span;
    for (std::size_t y = 0; y < h; ++y) {
        const bool legend = float(y) + 0.5f > float(h) - strip;
        for (std::size_t x = 0; x < w; ++x) {
            glm::vec3 c(0.0f);
            if (legend) {
                const float t = (float(x) + 0.5f) / float(w);
                const float decade = range.log10_min + t * span;
                const float f = decade + 0.5f - std::floor(decade + 0.5f);
                const bool tick = std::abs(f - 0.5f) * px_per_decade < 1.0f;
                c = tick ? glm::vec3(0.0f) : false_colour(t);
            } else {
                const glm::vec3 e = irradiance.pixels[y * w + x];
                const float mean = (e.r + e.g + e.b) / 3.0f;
                if (mean > 0.0f) c = false_colour((std::log10(mean) - range.log10_min) / span);
            }
            std::uint8_t* px = &out[(y * w + x) * 4];
            for (int k = 0; k < 3; ++k) px[k] = to_unorm8(srgb_encode(c[k]));
        }
    }
    draw_legend_labels(out, std::uint32_t(w), std::uint32_t(h), {range.log10_min, range.log10_max});
    return out;
}

Result<ReferenceView> reference_irradiance_view(const Scene& scene, const Camera& camera, std::uint32_t width,
                                                std::uint32_t height, int spp, const ReferenceViewOptions& options) {
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
        return make_error(fmt::format("reference view: size {}x{} out of range (1..16384)", width, height));
    if (spp < 1 || spp > 65536) return make_error(fmt::format("reference view: --spp {} out of range (1..65536)", spp));
    const FalseColourRange r = options.range;
    if (!std::isfinite(r.log10_min) || !std::isfinite(r.log10_max) || !(r.log10_min < r.log10_max))
        return make_error(fmt::format("reference view: bad log10 range [{}, {}]", r.log10_min, r.log10_max));
    const glm::vec3 fwd = camera.target - camera.eye;
    if (!(glm::length(fwd) > 0.0f) || !(glm::length(glm::cross(glm::normalize(fwd), camera.up)) > 0.0f) ||
        !(camera.fov_y_deg > 0.0f && camera.fov_y_deg < 180.0f))
        return make_error("camera '" + camera.name + "': eye, target, up and fov do not define a view");

    const auto start = std::chrono::steady_clock::now();
    ReferenceView view;
    view.width = width;
    view.height = height;
    const std::filesystem::path dir = options.cache_dir.empty() ? default_reference_cache_dir() : options.cache_dir;
    const std::filesystem::path file = dir / (reference_view_key(scene, camera, width, height, spp, options.seed) + ".pfm");
    if (options.use_cache) {
        std::ifstream in(file, std::ios::binary);
        if (in) {
            const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            auto image = decode_pfm(bytes);
            if (image && image->width == int(width) && image->height == int(height)) {
                view.irradiance = std::move(*image);
                view.from_cache = true;
                view.cache_file = file;
            }
        }
    }
    if (!view.from_cache) {
        auto tracer = Tracer::create(scene);
        if (!tracer) return tracer.error();
        ImageOptions o;
        o.width = int(width);
        o.height = int(height);
        o.spp = spp;
        o.trace.seed = options.seed;
        o.trace.threads = options.threads;
        o.trace.progress = options.progress;
        auto images = tracer->render(camera, o);
        if (!images) return images.error();
        view.irradiance = std::move(images->irradiance);
        if (options.use_cache && write_file_atomic(file, encode_pfm(view.irradiance))) view.cache_file = file;
    }
    view.rgba8 = irradiance_view_rgba8(view.irradiance, r);
    view.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return view;
}

}  // namespace skelgi::reference
