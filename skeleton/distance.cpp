#include "skeleton/distance.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "util/parallel.h"

namespace skelgi {

namespace {

constexpr std::int64_t kInf = std::int64_t(1) << 62;

// floor(a / b) for b > 0. Through a double division (several times faster than a 64-bit integer one),
// exact while |a| < 2^53: both operands are exact doubles, and a quotient k - r/b (r >= 1) is more than
// half an ulp below k, so it cannot round up to k. The envelopes' operands stay below 2^40 (squared
// distances of grids under 2^12 voxels a side, differences of them); larger ones take the integer path.
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
    constexpr std::int64_t kExact = std::int64_t(1) << 52;
    if (a > -kExact && a < kExact && b < kExact) {
        const double t = double(a) / double(b);
        const std::int64_t q = std::int64_t(t);  // toward zero; floor by hand (std::floor is a library
        return q - (double(q) > t ? 1 : 0);      // call on the baseline x86-64 target)
    }
    std::int64_t q = a / b;
    if ((a % b != 0) && (a < 0)) --q;
    return q;
}

// One line of the separable transform: out[i] = min_j f[j] + (i - j)^2 over finite f[j] (Felzenszwalb &
// Huttenlocher's lower envelope of parabolas, integer breakpoints). v, z: scratch of size n and n + 1.
void envelope_1d(const std::int64_t* f, std::int64_t* out, int n, std::vector<int>& v, std::vector<std::int64_t>& z,
                 int* arg = nullptr) {
    int k = -1;
    for (int q = 0; q < n; ++q) {
        if (f[q] >= kInf) continue;
        const std::int64_t fq = f[q] + std::int64_t(q) * q;
        while (k >= 0) {
            const int p = v[std::size_t(k)];
            // first integer i where the parabola of q is at or below the one of p
            const std::int64_t s = floor_div(fq - (f[p] + std::int64_t(p) * p) + 2 * std::int64_t(q - p) - 1,
                                             2 * std::int64_t(q - p));
            if (s <= z[std::size_t(k)]) {
                --k;
            } else {
                ++k;
                v[std::size_t(k)] = q;
                z[std::size_t(k)] = s;
                break;
            }
        }
        if (k < 0) {
            k = 0;
            v[0] = q;
            z[0] = -kInf;
        }
    }
    if (k < 0) {
        std::fill(out, out + n, kInf);
        if (arg) std::fill(arg, arg + n, -1);
        return;
    }
    int j = 0;
    for (int i = 0; i < n; ++i) {
        while (j < k && z[std::size_t(j) + 1] <= i) ++j;
        const std::int64_t d = i - v[std::size_t(j)];
        out[i] = f[v[std::size_t(j)]] + d * d;
        if (arg) arg[i] = v[std::size_t(j)];
    }
}

}  // namespace

std::vector<std::uint32_t> squared_distance_map(const VoxelGrid& grid, const std::atomic<bool>* cancel, int threads) {
    auto cancelled = [&] { return cancel && cancel->load(std::memory_order_relaxed); };
    const int W = grid.dims.x, H = grid.dims.y, D = grid.dims.z;
    const std::size_t n = grid.voxel_count();
    std::vector<std::uint32_t> out(n, kNoSolid);
    const std::size_t longest = std::size_t(std::max(W, std::max(H, D)));
    // Every pass transforms independent lines: a work item is a slice of lines, with its own scratch,
    // writing only its own voxels, so the map is the same whatever the thread count.
    struct Scratch {
        std::vector<std::int64_t> f, g, z;
        std::vector<int> v;
        explicit Scratch(std::size_t len) : f(len), g(len), z(len + 1), v(len) {}
    };
    // Pass 1 (x): distance to the nearest solid in the row, two sweeps; one z slice per item.
    parallel_for(std::size_t(D), threads, nullptr, [&](std::size_t zz) {
        std::vector<std::int64_t> f(static_cast<std::size_t>(W));
        for (int y = 0; y < H; ++y) {
            const std::size_t row = grid.index(0, y, int(zz));
            std::int64_t last = -1;
            for (int x = 0; x < W; ++x) {
                if (grid.solid(row + std::size_t(x))) last = x;
                f[std::size_t(x)] = last < 0 ? kInf : x - last;
            }
            last = -1;
            for (int x = W - 1; x >= 0; --x) {
                if (grid.solid(row + std::size_t(x))) last = x;
                if (last >= 0) f[std::size_t(x)] = std::min<std::int64_t>(f[std::size_t(x)], last - x);
                const std::int64_t d = f[std::size_t(x)];
                out[row + std::size_t(x)] = d >= kInf ? kNoSolid : std::uint32_t(d * d);
            }
        }
    });
    auto load = [](std::uint32_t s) { return s == kNoSolid ? kInf : std::int64_t(s); };
    auto store = [](std::int64_t s) { return s >= kInf ? kNoSolid : std::uint32_t(s); };
    if (cancelled()) return out;
    // Pass 2 (y), one z slice per item.
    parallel_for(std::size_t(D), threads, nullptr, [&](std::size_t zz) {
        Scratch s(longest);
        for (int x = 0; x < W; ++x) {
            for (int y = 0; y < H; ++y) s.f[std::size_t(y)] = load(out[grid.index(x, y, int(zz))]);
            envelope_1d(s.f.data(), s.g.data(), H, s.v, s.z);
            for (int y = 0; y < H; ++y) out[grid.index(x, y, int(zz))] = store(s.g[std::size_t(y)]);
        }
    });
    if (cancelled()) return out;
    // Pass 3 (z): one y per item, the x-z plane gathered row by row so reads stay contiguous.
    parallel_for(std::size_t(H), threads, nullptr, [&](std::size_t yy) {
        const int y = int(yy);
        Scratch s(longest);
        std::vector<std::int64_t> plane(std::size_t(W) * std::size_t(D));
        for (int zz = 0; zz < D; ++zz)
            for (int x = 0; x < W; ++x)
                plane[std::size_t(x) * std::size_t(D) + std::size_t(zz)] = load(out[grid.index(x, y, zz)]);
        for (int x = 0; x < W; ++x) {
            envelope_1d(plane.data() + std::size_t(x) * std::size_t(D), s.g.data(), D, s.v, s.z);
            std::copy(s.g.begin(), s.g.begin() + D, plane.begin() + std::ptrdiff_t(std::size_t(x) * std::size_t(D)));
        }
        for (int zz = 0; zz < D; ++zz)
            for (int x = 0; x < W; ++x)
                out[grid.index(x, y, zz)] = store(plane[std::size_t(x) * std::size_t(D) + std::size_t(zz)]);
    });
    return out;
}

BallCentres maximal_ball_centres(const VoxelGrid& grid, const std::vector<std::uint32_t>& d2) {
    const int W = grid.dims.x, H = grid.dims.y, D = grid.dims.z;
    const std::size_t n = grid.voxel_count();
    const std::size_t sx = 1, sy = std::size_t(W), sz = std::size_t(W) * std::size_t(H);
    // First pass: which voxels are centres (a bit each), and how many per squared radius.
    std::vector<std::uint64_t> is_centre((n + 63) / 64, 0);
    std::vector<std::uint32_t> count;
    for (int z = 0; z < D; ++z)
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const std::size_t i = grid.index(x, y, z);
                const std::uint32_t a = d2[i];
                if (a == 0 || a == kNoSolid) continue;
                // Ball of c inside the ball of a face neighbour q iff D(q) >= D(c) + 1, i.e.
                // d2(q) >= d2(c) + 2 D(c) + 1.
                const double need = double(a) + 2.0 * std::sqrt(double(a)) + 1.0;
                auto covers = [&](std::size_t j) { return double(d2[j]) >= need; };
                const bool inside = (x > 0 && covers(i - sx)) || (x + 1 < W && covers(i + sx)) ||
                                    (y > 0 && covers(i - sy)) || (y + 1 < H && covers(i + sy)) ||
                                    (z > 0 && covers(i - sz)) || (z + 1 < D && covers(i + sz));
                if (inside) continue;
                is_centre[i >> 6] |= std::uint64_t(1) << (i & 63);
                if (a >= count.size()) count.resize(std::size_t(a) + 1, 0);
                ++count[a];
            }
    // Counting sort: decreasing squared radius, equal radii by increasing index (a fixed order, so the
    // result is deterministic), 4 bytes per centre.
    BallCentres c;
    std::vector<std::uint32_t> fill(count.size(), 0);
    std::uint32_t total = 0;
    for (std::size_t a = count.size(); a-- > 0;) {
        if (count[a] == 0) continue;
        fill[a] = total;
        total += count[a];
        c.runs.push_back({std::uint32_t(a), total});
    }
    std::vector<std::uint32_t>().swap(count);
    c.index.resize(total);
    for (std::size_t w = 0; w < is_centre.size(); ++w)
        for (std::uint64_t bits = is_centre[w]; bits; bits &= bits - 1) {
            const std::size_t i = w * 64 + std::size_t(std::countr_zero(bits));
            c.index[fill[d2[i]]++] = std::uint32_t(i);
        }
    return c;
}

namespace {

// The three envelope passes of power_opening over a working buffer of powers (0: no ball covers the
// voxel). T is the storage type: 16 bits when every centre's squared radius fits, else 32 (the powers
// never exceed the largest squared radius, so both give the same integers).
template <class T>
void power_passes(const VoxelGrid& grid, std::vector<T>& power, std::vector<std::uint16_t>& radius,
                  const std::atomic<bool>* cancel, int threads) {
    const int W = grid.dims.x, H = grid.dims.y, D = grid.dims.z;
    const std::size_t longest = std::size_t(std::max(W, std::max(H, D)));
    struct Scratch {
        std::vector<std::int64_t> f, g, z;
        std::vector<int> v, arg;
        std::vector<std::uint16_t> r;
        explicit Scratch(std::size_t len) : f(len), g(len), z(len + 1), v(len), arg(len), r(len) {}
    };
    // Each pass is the upper envelope of inverted parabolas, computed as the lower envelope of their negatives.
    auto line = [&](Scratch& s, std::size_t start, std::size_t stride, int len) {
        for (int k = 0; k < len; ++k) {
            const std::size_t i = start + stride * std::size_t(k);
            s.f[std::size_t(k)] = power[i] == 0 ? kInf : -std::int64_t(power[i]);
            s.r[std::size_t(k)] = radius[i];
        }
        envelope_1d(s.f.data(), s.g.data(), len, s.v, s.z, s.arg.data());
        for (int k = 0; k < len; ++k) {
            const std::size_t i = start + stride * std::size_t(k);
            const std::int64_t pw = -s.g[std::size_t(k)];
            const int a = s.arg[std::size_t(k)];
            if (a < 0 || s.g[std::size_t(k)] >= kInf || pw <= 0) {
                power[i] = 0;
            } else {
                power[i] = T(pw);
                radius[i] = s.r[std::size_t(a)];
            }
        }
    };
    // Lines of one pass are independent; a work item is a slice of them (same result at any thread count).
    const std::size_t sy = std::size_t(W), sz = std::size_t(W) * std::size_t(H);
    auto cancelled = [&] { return cancel && cancel->load(std::memory_order_relaxed); };
    parallel_for(std::size_t(D), threads, nullptr, [&](std::size_t zz) {
        Scratch s(longest);
        for (int y = 0; y < H; ++y) line(s, grid.index(0, y, int(zz)), 1, W);
    });
    if (cancelled()) return;
    parallel_for(std::size_t(D), threads, nullptr, [&](std::size_t zz) {
        Scratch s(longest);
        for (int x = 0; x < W; ++x) line(s, grid.index(x, 0, int(zz)), sy, H);
    });
    if (cancelled()) return;
    parallel_for(std::size_t(H), threads, nullptr, [&](std::size_t y) {
        Scratch s(longest);
        for (int x = 0; x < W; ++x) line(s, grid.index(x, int(y), 0), sz, D);
    });
    for (std::size_t i = 0; i < power.size(); ++i)
        if (power[i] == 0) radius[i] = 0;
}

template <class T>
void power_opening_as(const VoxelGrid& grid, const BallCentres& centres, std::vector<std::uint16_t>& radius,
                      const std::atomic<bool>* cancel, int threads) {
    // Only maximal balls compete: every other ball lies inside one of them. The working buffer starts
    // with each centre's squared radius (its power at the centre) and 0 elsewhere.
    std::vector<T> power(grid.voxel_count(), 0);
    centres.for_each([&](std::uint32_t i, std::uint32_t d2) {
        power[i] = T(d2);
        radius[i] = std::uint16_t(std::min(65535.0, std::round(std::sqrt(double(d2)) * kDistanceScale)));
    });
    power_passes(grid, power, radius, cancel, threads);
}

}  // namespace

void power_opening(const VoxelGrid& grid, const BallCentres& centres, std::vector<std::uint16_t>& radius,
                   const std::atomic<bool>* cancel, int threads) {
    radius.assign(grid.voxel_count(), 0);
    if (centres.max_d2() <= 0xFFFFu) {
        power_opening_as<std::uint16_t>(grid, centres, radius, cancel, threads);
    } else {
        power_opening_as<std::uint32_t>(grid, centres, radius, cancel, threads);
    }
}

std::vector<std::uint16_t> fixed_distance_map(const std::vector<std::uint32_t>& d2) {
    std::vector<std::uint16_t> out(d2.size());
    for (std::size_t i = 0; i < d2.size(); ++i) {
        const double d = std::round(std::sqrt(double(d2[i])) * kDistanceScale);
        out[i] = d2[i] == kNoSolid || d > 65535.0 ? std::uint16_t(65535) : std::uint16_t(d);
    }
    return out;
}

std::vector<std::uint16_t> opening_map(const VoxelGrid& grid, const std::vector<std::uint16_t>& distance,
                                       const BallCentres& centres, double pass_through,
                                       const std::atomic<bool>* cancel) {
    const int W = grid.dims.x, H = grid.dims.y, D = grid.dims.z;
    std::vector<std::uint16_t> open(distance.size(), 0);
    // Which ball last visited a voxel (wrapping generation counter), so a flood may cross voxels that a
    // slightly larger ball already claimed without visiting them twice.
    const bool crossing = pass_through > 0.0;
    std::vector<std::uint16_t> stamp(crossing ? distance.size() : 0, 0);
    std::uint16_t generation = 0;
    const std::uint32_t slack = std::uint32_t(std::lround(pass_through * kDistanceScale));
    // Frontier entries carry their coordinates (no divisions per visited voxel); neighbours are visited
    // in the fixed order -x, +x, -y, +y, -z, +z.
    struct Cell {
        std::uint32_t index;
        std::int32_t x, y, z;
    };
    std::vector<Cell> frontier, next;
    const std::ptrdiff_t sy = W, sz = std::ptrdiff_t(W) * H;
    std::size_t run = 0;
    for (std::size_t k = 0; k < centres.size(); ++k) {
        if ((k & 1023) == 0 && cancel && cancel->load(std::memory_order_relaxed)) return open;
        while (k >= centres.runs[run].end) ++run;
        if (crossing && ++generation == 0) {
            std::fill(stamp.begin(), stamp.end(), std::uint16_t(0));
            generation = 1;
        }
        const std::int64_t r2 = std::int64_t(centres.runs[run].d2);
        const std::uint32_t c = centres.index[k];
        const int cx = int(c % std::uint32_t(W)), cy = int((c / std::uint32_t(W)) % std::uint32_t(H)),
                  cz = int(c / (std::uint32_t(W) * std::uint32_t(H)));
        const std::uint16_t value = distance[c];
        const std::uint32_t limit = std::uint32_t(value) + slack;
        if (open[c] == 0) open[c] = value;
        if (crossing) stamp[c] = generation;
        frontier.assign(1, Cell{c, cx, cy, cz});
        while (!frontier.empty()) {
            next.clear();
            for (const Cell& p : frontier) {
                const Cell nb[6] = {{std::uint32_t(p.index - 1), p.x - 1, p.y, p.z},
                                    {std::uint32_t(p.index + 1), p.x + 1, p.y, p.z},
                                    {std::uint32_t(std::ptrdiff_t(p.index) - sy), p.x, p.y - 1, p.z},
                                    {std::uint32_t(std::ptrdiff_t(p.index) + sy), p.x, p.y + 1, p.z},
                                    {std::uint32_t(std::ptrdiff_t(p.index) - sz), p.x, p.y, p.z - 1},
                                    {std::uint32_t(std::ptrdiff_t(p.index) + sz), p.x, p.y, p.z + 1}};
                for (const Cell& q : nb) {
                    if (q.x < 0 || q.y < 0 || q.z < 0 || q.x >= W || q.y >= H || q.z >= D) continue;
                    const std::int64_t dx = q.x - cx, dy = q.y - cy, dz = q.z - cz;
                    if (dx * dx + dy * dy + dz * dz >= r2) continue;
                    const std::uint32_t j = q.index;
                    if (distance[j] == 0) continue;
                    if (crossing) {
                        if (stamp[j] == generation) continue;
                        stamp[j] = generation;
                    }
                    if (open[j] == 0) {
                        open[j] = value;
                    } else if (!crossing || open[j] > limit) {
                        continue;  // claimed by a clearly larger ball: stop here (keeps the cost linear-ish)
                    }
                    next.push_back(q);
                }
            }
            frontier.swap(next);
        }
    }
    // Voxels no larger ball reached keep their own ball.
    for (std::size_t i = 0; i < open.size(); ++i)
        if (open[i] == 0) open[i] = distance[i];
    return open;
}

}  // namespace skelgi
