#include "tools/walkthrough/viewer_reference.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/core.h>

namespace skelgi::walkthrough {

namespace {

constexpr std::size_t kCacheSize = 8;

}  // namespace

std::string reference_id(const Camera& c, std::uint32_t width, std::uint32_t height, const void* geometry,
                         const std::vector<Light>& lights) {
    std::string id = fmt::format("{}x{} {} eye {} {} {} target {} {} {} fov {}", width, height, geometry, c.eye.x, c.eye.y,
                                 c.eye.z, c.target.x, c.target.y, c.target.z, c.fov_y_deg);
    for (const Light& l : lights)
        id += fmt::format(" | {} {} {} {} {} {} {} {}", int(l.type), l.position.x, l.position.y, l.position.z, l.intensity.x,
                          l.intensity.y, l.intensity.z, l.mesh);
    return id;
}

std::vector<std::uint8_t> upscaled_irradiance_view(const reference::Image& irr, std::uint32_t width, std::uint32_t height,
                                                   reference::FalseColourRange range) {
    reference::Image big;
    big.width = int(width);
    big.height = int(height);
    big.pixels.assign(std::size_t(width) * height, glm::vec3(0.0f));
    if (irr.width > 0 && irr.height > 0)
        for (std::uint32_t y = 0; y < height; ++y)
            for (std::uint32_t x = 0; x < width; ++x) {
                const std::size_t sx = std::min<std::size_t>(std::size_t(irr.width) - 1, std::size_t(x) * std::size_t(irr.width) / width);
                const std::size_t sy = std::min<std::size_t>(std::size_t(irr.height) - 1, std::size_t(y) * std::size_t(irr.height) / height);
                big.pixels[std::size_t(y) * width + x] = irr.pixels[sy * std::size_t(irr.width) + sx];
            }
    return reference::irradiance_view_rgba8(big, range);
}

BackgroundReference::BackgroundReference(int spp, int downscale)
    : spp_(std::max(1, spp)), downscale_(std::max(1, downscale)), worker_([this] { run(); }) {}

BackgroundReference::~BackgroundReference() {
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
    }
    cv_.notify_all();
    worker_.join();
}

std::shared_ptr<const std::vector<std::uint8_t>> BackgroundReference::get(const ReferenceKey& key, bool start) {
    std::lock_guard lock(mutex_);
    for (Traced& t : cache_)
        if (t.id == key.id) {
            if (t.range.log10_min != key.range.log10_min || t.range.log10_max != key.range.log10_max) {
                t.range = key.range;  // recoloured, not traced again
                t.image = std::make_shared<const std::vector<std::uint8_t>>(
                    upscaled_irradiance_view(t.irradiance, key.width, key.height, t.range));
            }
            return t.image;
        }
    if (start && tracing_ != key.id && failed_id_ != key.id && (!wanted_ || wanted_->id != key.id)) {
        wanted_ = std::make_unique<ReferenceKey>(key);
        cv_.notify_all();
    }
    return nullptr;
}

bool BackgroundReference::wait(const ReferenceKey& key) {
    get(key, true);
    std::unique_lock lock(mutex_);
    for (;;) {
        for (const Traced& t : cache_)
            if (t.id == key.id) return true;
        if (failed_id_ == key.id || stop_) return false;
        cv_.wait(lock);
    }
}

std::string BackgroundReference::status() const {
    std::lock_guard lock(mutex_);
    return status_;
}

void BackgroundReference::run() {
    std::unique_lock lock(mutex_);
    for (;;) {
        cv_.wait(lock, [&] { return stop_ || wanted_; });
        if (stop_) return;
        const ReferenceKey key = *wanted_;
        wanted_.reset();
        tracing_ = key.id;
        const std::uint32_t w = std::max(1u, key.width / std::uint32_t(downscale_));
        const std::uint32_t h = std::max(1u, key.height / std::uint32_t(downscale_));
        reference::ReferenceViewOptions o;
        o.use_cache = false;  // cached here, in memory, per camera and state
        o.progress = false;
        o.threads = int(std::max(1u, std::thread::hardware_concurrency() - 1));  // leave the render thread a core
        status_ = fmt::format("tracing {}x{} at {} spp", w, h, spp_);
        lock.unlock();
        const auto t0 = std::chrono::steady_clock::now();
        std::shared_ptr<const std::vector<std::uint8_t>> image;
        std::string error;
        Result<reference::ReferenceView> traced = reference::reference_irradiance_view(*key.scene, key.camera, w, h, spp_, o);
        if (!traced) error = traced.error().message;
        else image = std::make_shared<const std::vector<std::uint8_t>>(
                 upscaled_irradiance_view(traced->irradiance, key.width, key.height, key.range));
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        lock.lock();
        tracing_.clear();
        if (image) {
            cache_.push_front({key.id, std::move(traced->irradiance), key.range, std::move(image)});
            if (cache_.size() > kCacheSize) cache_.pop_back();
            status_ = fmt::format("{}x{} at {} spp, traced in {:.2f} s", w, h, spp_, s);
        } else {
            failed_id_ = key.id;
            status_ = "reference failed: " + error;
        }
        cv_.notify_all();
    }
}

}  // namespace skelgi::walkthrough
