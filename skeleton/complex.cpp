#include "skeleton/complex.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <type_traits>
#include <utility>

#include "skeleton/collapse_store.h"
#include "skeleton/distance.h"

namespace skelgi {

namespace {

constexpr int bit_index(std::uint8_t bit) { return std::countr_zero(unsigned(bit)); }
// Which kind of face a bit index is: dimension and axis (edge axis or square normal).
struct FaceKind {
    int dim;
    int axis;
};
constexpr FaceKind kind_of(int t) {
    switch (t) {
        case 0: return {0, -1};
        case 1: return {1, 0};
        case 2: return {1, 1};
        case 3: return {1, 2};
        case 4: return {2, 2};
        case 5: return {2, 0};
        case 6: return {2, 1};
        default: return {3, -1};
    }
}

struct Face {
    std::size_t p;
    std::uint8_t bit;
};

// Small fixed-capacity list of faces (a face has at most 6 cofaces and 6 facets).
struct FaceList {
    Face f[6];
    int n = 0;
    void add(std::size_t p, std::uint8_t bit) { f[n++] = Face{p, bit}; }
};

class Lattice {
public:
    explicit Lattice(const PaddedLayout& l) : s_{1, l.sy, l.sz} {}
    std::size_t stride(int a) const { return s_[a]; }

    // Every face that has this one as a facet, present or not.
    FaceList cofaces(std::size_t p, int t) const {
        FaceList out;
        const FaceKind k = kind_of(t);
        if (k.dim == 0) {
            for (int a = 0; a < 3; ++a) {
                out.add(p, edge_bit(a));
                out.add(p - s_[a], edge_bit(a));
            }
        } else if (k.dim == 1) {
            const int a = k.axis;
            for (int b = 0; b < 3; ++b) {
                if (b == a) continue;
                const int n = 3 - a - b;
                out.add(p, square_bit(n));
                out.add(p - s_[b], square_bit(n));
            }
        } else if (k.dim == 2) {
            out.add(p, kCube);
            out.add(p - s_[k.axis], kCube);
        }
        return out;
    }
    FaceList facets(std::size_t p, int t) const {
        FaceList out;
        const FaceKind k = kind_of(t);
        if (k.dim == 3) {
            for (int n = 0; n < 3; ++n) {
                out.add(p, square_bit(n));
                out.add(p + s_[n], square_bit(n));
            }
        } else if (k.dim == 2) {
            const int n = k.axis, a = (n + 1) % 3, b = (n + 2) % 3;
            out.add(p, edge_bit(a));
            out.add(p + s_[b], edge_bit(a));
            out.add(p, edge_bit(b));
            out.add(p + s_[a], edge_bit(b));
        } else if (k.dim == 1) {
            out.add(p, kPoint);
            out.add(p + s_[k.axis], kPoint);
        }
        return out;
    }
    // Max of a per-voxel field over the voxels whose cubes contain the face.
    std::uint16_t field_max(const std::vector<std::uint16_t>& f, std::size_t p, int t) const {
        const FaceKind k = kind_of(t);
        std::size_t offs[8];
        int n = 0;
        offs[n++] = 0;
        auto spread = [&](int axis) {
            const int m = n;
            for (int i = 0; i < m; ++i) offs[n++] = offs[i] + s_[axis];
        };
        if (k.dim == 0) {
            spread(0), spread(1), spread(2);
        } else if (k.dim == 1) {
            spread((k.axis + 1) % 3), spread((k.axis + 2) % 3);
        } else if (k.dim == 2) {
            spread(k.axis);
        }
        std::uint16_t m = 0;
        for (int i = 0; i < n; ++i) m = std::max(m, f[p - offs[i]]);
        return m;
    }

private:
    std::size_t s_[3];
};

// The same incidences as Lattice, as signed index offsets per face type, for the collapse's inner loop:
// each check and step is instantiated per type, so the loops over cofaces, facets and voxels unroll.
struct FaceTables {
    std::ptrdiff_t co[8][6];  // cofaces: offset and bit
    std::uint8_t co_bit[8][6];
    std::ptrdiff_t fa[8][6];  // facets
    std::uint8_t fa_bit[8][6];
    std::ptrdiff_t vox[8][8];  // voxels whose cubes contain the face (offsets <= 0)
    explicit FaceTables(const Lattice& lat) {
        for (int t = 0; t < 8; ++t) {
            const FaceList c = lat.cofaces(kBase, t), f = lat.facets(kBase, t);
            for (int i = 0; i < c.n; ++i) co[t][i] = std::ptrdiff_t(c.f[i].p - kBase), co_bit[t][i] = c.f[i].bit;
            for (int i = 0; i < f.n; ++i) {
                fa[t][i] = std::ptrdiff_t(f.f[i].p - kBase), fa_bit[t][i] = f.f[i].bit;
                if (f.f[i].bit != (1u << facet_type(t, i))) std::abort();  // the static dispatch relies on it
            }
            const FaceKind k = kind_of(t);
            int n = 0;
            vox[t][n++] = 0;
            auto spread = [&](int axis) {
                const int m = n;
                for (int i = 0; i < m; ++i) vox[t][n++] = vox[t][i] - std::ptrdiff_t(lat.stride(axis));
            };
            if (k.dim == 0) spread(0), spread(1), spread(2);
            else if (k.dim == 1) spread((k.axis + 1) % 3), spread((k.axis + 2) % 3);
            else if (k.dim == 2) spread(k.axis);
        }
    }
    static constexpr int coface_count(int t) { return t == 0 ? 6 : t <= 3 ? 4 : t <= 6 ? 2 : 0; }
    static constexpr int facet_count(int t) { return t == 0 ? 0 : t <= 3 ? 2 : t <= 6 ? 4 : 6; }
    static constexpr int voxel_count(int t) { return t == 0 ? 8 : t <= 3 ? 4 : t <= 6 ? 2 : 1; }
    // The type (bit index) of facet i of a face of type t, in Lattice::facets order (the offsets differ
    // with the strides, the types do not; the constructor checks both agree).
    static constexpr int facet_type(int t, int i) {
        if (t == 7) return square_type(i / 2);  // the squares of normal 0, 1, 2, two each
        if (t >= 4) {
            const int n = kind_of(t).axis;
            return 1 + (i < 2 ? (n + 1) % 3 : (n + 2) % 3);  // edges along n + 1, then n + 2
        }
        return 0;  // an edge's two points
    }
    static constexpr int square_type(int n) { return n == 0 ? 5 : n == 1 ? 6 : 4; }

private:
    static constexpr std::size_t kBase = std::size_t(1) << 40;  // any index far from 0: offsets are differences
};

// Edited: the collapse of an edit (collapse_edited), which replays a history where it still holds and marks
// the faces it handles itself live; a template parameter so that the whole-grid collapse's inner loop has
// no extra work.
template <bool Edited>
class Collapser {
    // kNone: no bounded complement component, nothing to punch; kUntold: too many to label (or, in an edit,
    // not labelled), every remaining sheet is punched; kLabelled: comp_ holds them.
    enum class Cavities { kNone, kUntold, kLabelled };
public:
    Collapser(CubicalComplex& c, const std::vector<std::uint16_t>& d, const std::vector<std::uint16_t>& o,
              const SkeletonOptions& opt, CollapseHistory* record, std::uint8_t* live = nullptr)
        : c_(c), d_(d), o_(o), lat_(c.layout), ft_(lat_), scale_(opt.lifespan_scale), cancel_(opt.cancel),
          record_(record), live_(live), deadlines_(make_deadlines(c.bits.size())) {}

    // Complement components, to punch only sheets that enclose a cavity: every cube cell outside the
    // complex gets the component of the solid it belongs to (0: the unbounded one, touching the grid
    // border); a removed cube joins the cell across the square it was removed with. Complement
    // components never merge during collapse (homotopy is preserved), so they are exactly b2 + 1.
    // Memory: a first flood per solid component (one bit per cell) finds the bounded ones; without any,
    // every label would be 0 and no sheet can be punched, so no label is stored; else each cell's label
    // takes the fewest bits that hold them (one bit for one cavity).
    Cavities label_complement() {
        const PaddedLayout& l = c_.layout;
        const glm::ivec3 vd = l.dims - 3;
        std::vector<std::uint32_t> stack;  // padded indices fit 32 bits (checked by build_skeleton)
        auto flood = [&](std::size_t p0, auto&& seen, auto&& visit) {
            stack.assign(1, std::uint32_t(p0));
            seen(p0);
            while (!stack.empty()) {
                const std::size_t q = stack.back();
                stack.pop_back();
                visit(q);
                const glm::ivec3 v = l.coords(q);
                for (int a = 0; a < 3; ++a)
                    for (int sgn = -1; sgn <= 1; sgn += 2) {
                        glm::ivec3 w = v;
                        w[a] += sgn;
                        if (w[a] < 0 || w[a] >= vd[a]) continue;
                        const std::size_t j = l.index(w.x, w.y, w.z);
                        if ((c_.bits[j] & kCube) || seen(j)) continue;
                        stack.push_back(std::uint32_t(j));
                    }
            }
        };
        // First floods: which solid components touch the grid border? Keep the first cell of the others.
        std::vector<std::uint32_t> bounded;
        {
            std::vector<std::uint64_t> seen((l.size() + 63) / 64, 0);
            auto test_and_set = [&](std::size_t i) {
                const std::uint64_t m = std::uint64_t(1) << (i & 63);
                const bool was = (seen[i >> 6] & m) != 0;
                seen[i >> 6] |= m;
                return was;
            };
            for (int z = 0; z < vd.z; ++z)
                for (int y = 0; y < vd.y; ++y)
                    for (int x = 0; x < vd.x; ++x) {
                        const std::size_t p0 = l.index(x, y, z);
                        if ((c_.bits[p0] & kCube) || ((seen[p0 >> 6] >> (p0 & 63)) & 1)) continue;
                        bool border = false;
                        flood(p0, test_and_set, [&](std::size_t q) {
                            const glm::ivec3 v = l.coords(q);
                            if (v.x == 0 || v.y == 0 || v.z == 0 || v.x == vd.x - 1 || v.y == vd.y - 1 ||
                                v.z == vd.z - 1)
                                border = true;
                        });
                        if (!border) bounded.push_back(std::uint32_t(p0));
                    }
        }
        if (bounded.empty()) return Cavities::kNone;
        if (bounded.size() >= kUnlabelled) return Cavities::kUntold;  // too many cavities to tell apart
        comp_.allocate(l.size(), bounded.size() + 1);
        // Second floods: label the bounded components 1, 2, ... (a cell is seen once its label is set).
        for (std::size_t k = 0; k < bounded.size(); ++k) {
            const std::uint32_t label = std::uint32_t(k + 1);
            auto seen = [&](std::size_t i) {
                if (comp_.get(i) != 0) return true;
                comp_.set(i, label);
                return false;
            };
            flood(bounded[k], seen, [](std::size_t) {});
        }
        parent_.resize(bounded.size() + 1);
        std::iota(parent_.begin(), parent_.end(), 0u);
        return Cavities::kLabelled;
    }

    CollapseResult run(bool punch, const CollapseHistory* history = nullptr) {
        const Cavities cavities = !punch ? Cavities::kNone : Edited ? Cavities::kUntold : label_complement();
        const std::size_t n = c_.bits.size();
        // Initially only squares on the void's boundary are free (every edge and point lies in a cube); an
        // edit starts with its live squares.
        for (std::size_t p = 0; p < n; ++p) {
            std::uint8_t b = c_.bits[p];
            if constexpr (Edited) b &= live_[p];
            if (!(b & (kSquareXY | kSquareYZ | kSquareXZ))) continue;
            for (int t = 4; t <= 6; ++t)
                if (b & (1u << t)) check(p, t, 0);
        }
        if constexpr (Edited) {
            replay(*history);
            if (result_.cancelled) return result_;
        } else {
            drain(0);
        }
        if (cavities != Cavities::kNone && !cancelled()) {
            // Punch the remaining closed sheets, thinnest first; a fresh fire front starts at each hole.
            std::vector<std::uint64_t> sheets;
            for (std::size_t p = 0; p < n; ++p) {
                std::uint8_t b = c_.bits[p];
                if constexpr (Edited) b &= live_[p];
                for (int t = 4; t <= 6; ++t)
                    if (b & (1u << t))
                        sheets.push_back((std::uint64_t(lat_.field_max(d_, p, t)) << 40) | (p << 3) | unsigned(t));
            }
            if (cancelled()) return result_;
            std::sort(sheets.begin(), sheets.end());
            for (std::uint64_t s : sheets) {
                if (cancelled()) break;
                const std::size_t p = (s >> 3) & ((std::uint64_t(1) << 37) - 1);
                const int t = int(s & 7);
                const std::uint8_t bit = std::uint8_t(1u << t);
                if (!(c_.bits[p] & bit) || count_present(lat_.cofaces(p, t)) != 0) continue;
                if (cavities == Cavities::kLabelled) {
                    // the two open cubes beside the sheet must lie in different complement components
                    const int nrm = kind_of(t).axis;
                    const std::uint32_t a = find(comp_.get(p)), b = find(comp_.get(p - lat_.stride(nrm)));
                    if (a == b) continue;
                    parent_[std::max(a, b)] = std::min(a, b);
                }
                const std::uint32_t now = std::uint32_t(s >> 40);
                c_.bits[p] &= std::uint8_t(~bit);
                ++result_.punched;
                if (record_) record_->events.push_back(CollapseHistory::event(CollapseHistory::kPunch, p * 8 + unsigned(t), now));
                const FaceList fs = lat_.facets(p, t);
                for (int i = 0; i < fs.n; ++i) check(fs.f[i].p, bit_index(fs.f[i].bit), now);
                drain(now);
            }
        }
        if (result_.cancelled) return result_;
        for (std::size_t p = 0; p < n; ++p) {
            const std::uint8_t b = c_.bits[p];
            result_.remaining_cubes += (b & kCube) ? 1 : 0;
            result_.remaining_squares += std::size_t(((b >> 4) & 1) + ((b >> 5) & 1) + ((b >> 6) & 1));  // no library popcount
        }
        result_.working_bytes = comp_.bytes() + queue_.peak_bytes() + deadlines_.peak_bytes();
        return result_;
    }

    std::size_t replayed() const { return replayed_; }

    static auto make_deadlines(std::size_t lattice_points) {
        if constexpr (Edited) return collapse_store::FlatDeadlines(lattice_points);
        else return collapse_store::DeadlineTable();
    }

private:
    bool present(const Face& f) const { return c_.bits[f.p] & f.bit; }
    int count_present(const FaceList& l) const {
        int k = 0;
        for (int i = 0; i < l.n; ++i) k += present(l.f[i]) ? 1 : 0;
        return k;
    }
    // A face whose coface set just shrank: free -> queue it; an edge with no square left -> a curve is born.
    void check(std::size_t p, int t, std::uint32_t now) {
        // A cube (t = 7) has no coface.
        by_face_type(t, [&](auto type) { check_t<decltype(type)::value>(p, now); });
    }
    // Calls f(std::integral_constant<int, t>) for a face type t of 0..6 (faces with cofaces, the ones
    // checked and removed), so each gets code compiled for its type; nothing for a cube.
    template <class F>
    static void by_face_type(int t, F&& f) {
        switch (t) {
            case 0: f(std::integral_constant<int, 0>{}); break;
            case 1: f(std::integral_constant<int, 1>{}); break;
            case 2: f(std::integral_constant<int, 2>{}); break;
            case 3: f(std::integral_constant<int, 3>{}); break;
            case 4: f(std::integral_constant<int, 4>{}); break;
            case 5: f(std::integral_constant<int, 5>{}); break;
            case 6: f(std::integral_constant<int, 6>{}); break;
            default: break;
        }
    }
    static constexpr int dim_of(int t) { return t == 0 ? 0 : t <= 3 ? 1 : t <= 6 ? 2 : 3; }
    // Max of a per-voxel field over the N voxels whose cubes contain face (p, t).
    template <int N>
    std::uint16_t field_max(const std::uint16_t* f, std::size_t p, int t) const {
        std::uint16_t m = 0;
        for (int i = 0; i < N; ++i) m = std::max(m, f[std::ptrdiff_t(p) + ft_.vox[t][i]]);
        return m;
    }
    template <int T>
    void check_t(std::size_t p, std::uint32_t now) {
        const std::uint8_t* bits = c_.bits.data();
        if (!(bits[p] & (1u << T))) return;
        if constexpr (Edited) mark_live(p, std::uint8_t(1u << T));
        int k = 0, which = 0;
        for (int i = 0; i < FaceTables::coface_count(T); ++i)
            if (bits[std::ptrdiff_t(p) + ft_.co[T][i]] & ft_.co_bit[T][i]) ++k, which = i;
        const std::uint32_t id = std::uint32_t(p * 8 + std::size_t(T));
        if (k == 1) {
            const std::size_t gp = std::size_t(std::ptrdiff_t(p) + ft_.co[T][which]);
            const std::uint32_t dg = field_max<(4 >> dim_of(T))>(d_.data(), gp, bit_index(ft_.co_bit[T][which]));
            // Volumes burn in distance-map order. Sheets and curves burn like a grassfire along themselves:
            // one voxel of time per step, and never before the distance map reaches them, so a flat thin
            // sheet does not vanish in one instant (which would leave every curve it uncovers "old").
            const std::uint32_t key =
                dim_of(T) <= 1 ? std::max(dg, now + std::uint32_t(kDistanceScale)) : std::max(dg, now);
            queue_.push(key, id);
        } else if (k == 0 && dim_of(T) == 1) {
            born(id, field_max<4>(d_.data(), p, T), field_max<4>(o_.data(), p, T), now);
        }
    }
    // Lifespan filter: a curve edge born at `birth` is kept for good once a removal is tried after this
    // time (de, oe: its distance and opening).
    float deadline_after(double birth, double de, double oe) const { return float(birth + scale_ * (oe - de + birth)); }
    // An edge with no square left becomes a curve at `now`: its protection deadline.
    void born(std::uint32_t id, double de, double oe, std::uint32_t now) {
        deadlines_.set(id, deadline_after(double(now), de, oe));
        if (record_) record_->events.push_back(CollapseHistory::event(CollapseHistory::kBirth, id, now));
    }
    // collapse_edited: the history's events in order, each applied where it still holds, the live faces'
    // queue drained up to each event's time first (keys below it), and wholly before each punch and at the end.
    void replay(const CollapseHistory& h) {
        std::uint8_t* bits = c_.bits.data();
        std::uint32_t cur = 0;
        auto live = [&](std::size_t p, std::uint8_t bit) { return (live_[p] & bit) != 0; };
        // A face whose coface set shrank under a replayed step: the live ones learn it now.
        auto touch_live_facets = [&](std::size_t p, int t, std::uint32_t now) {
            for (int i = 0; i < FaceTables::facet_count(t); ++i) {
                const std::size_t q = std::size_t(std::ptrdiff_t(p) + ft_.fa[t][i]);
                // one test, nearly always false: present and live
                if (bits[q] & live_[q] & ft_.fa_bit[t][i]) check(q, bit_index(ft_.fa_bit[t][i]), now);
            }
        };
        auto go_live = [&](std::size_t p, int t, std::uint32_t now) {
            mark_live(p, std::uint8_t(1u << t));
            check(p, t, now);
        };
        // A recorded pair or protection holds when face (p, t) has exactly one coface left, the recorded
        // one (`which`), and that coface is not live.
        auto only_coface_is = [&](std::size_t p, int t, int which) {
            int k = 0, only = 0;
            for (int i = 0; i < FaceTables::coface_count(t); ++i)
                if (bits[std::ptrdiff_t(p) + ft_.co[t][i]] & ft_.co_bit[t][i]) ++k, only = i;
            return k == 1 && only == which && !live(std::size_t(std::ptrdiff_t(p) + ft_.co[t][which]), ft_.co_bit[t][which]);
        };
        for (std::size_t p = 0; p < c_.bits.size(); ++p)
            if (live_[p]) live_lo_ = std::min(live_lo_, p), live_hi_ = std::max(live_hi_, p);
        // Far from every live face (beyond two steps of the lattice in index order) a step's faces and their
        // cofaces and facets are all replayed ones, whose state is the history's: the step holds as recorded.
        const std::size_t reach = 2 * (1 + c_.layout.sy + c_.layout.sz);
        auto far = [&](std::size_t p) { return p + reach < live_lo_ || p > live_hi_ + reach; };
        for (std::uint64_t e : h.events) {
            if (cancelled()) return;
            const std::uint32_t id = std::uint32_t(e);
            const std::uint32_t time = std::uint32_t((e >> 32) & 0xFFFFFFu);
            const auto kind = CollapseHistory::Kind((e >> 56) & 3u);
            const std::size_t p = id >> 3;
            const int t = int(id & 7);
            const std::uint8_t bit = std::uint8_t(1u << t);
            if (kind == CollapseHistory::kPunch) {
                drain(cur);
                if (result_.cancelled) return;
                cur = time;
                if (!(bits[p] & bit) || live(p, bit)) continue;
                if (count_present(lat_.cofaces(p, t)) != 0) {
                    go_live(p, t, time);
                    continue;
                }
                bits[p] &= std::uint8_t(~bit);
                ++result_.punched;
                ++replayed_;
                if (record_) record_->events.push_back(e);
                touch_live_facets(p, t, time);
                continue;
            }
            if (time > cur) {
                queue_.drain_below(cur, time, [this](std::uint32_t i, std::uint32_t now) { step(i, now); });
                if (result_.cancelled) return;
                cur = time;
            }
            const int which = int((e >> 58) & 7u);
            if (kind != CollapseHistory::kProtect && far(p)) {
                if (kind == CollapseHistory::kPair) {
                    bits[p] &= std::uint8_t(~bit);
                    bits[std::ptrdiff_t(p) + ft_.co[t][which]] &= std::uint8_t(~ft_.co_bit[t][which]);
                    ++result_.removed_pairs;
                } else {
                    deadlines_.set_birth(id, time);
                }
                if (record_) record_->events.push_back(e);
                ++replayed_;
                continue;
            }
            if (!(bits[p] & bit) || live(p, bit)) continue;  // gone, or the live collapse's
            if (kind == CollapseHistory::kPair) {
                if (!only_coface_is(p, t, which)) {
                    go_live(p, t, time);
                    continue;
                }
                const std::size_t gp = std::size_t(std::ptrdiff_t(p) + ft_.co[t][which]);
                const std::uint8_t gbit = ft_.co_bit[t][which];
                bits[p] &= std::uint8_t(~bit);
                bits[gp] &= std::uint8_t(~gbit);
                ++result_.removed_pairs;
                ++replayed_;
                // A removed edge's deadline is not erased: an absent face is never looked up again, and
                // the probe costs a cache miss per point.
                if (record_) record_->events.push_back(e);
                touch_live_facets(gp, bit_index(gbit), time);
                touch_live_facets(p, t, time);
            } else if (kind == CollapseHistory::kBirth) {
                if (count_present(lat_.cofaces(p, t)) != 0) {
                    go_live(p, t, time);
                    continue;
                }
                deadlines_.set_birth(id, time);
                if (record_) record_->events.push_back(e);
                ++replayed_;
            } else {  // kProtect: the point popped with one edge left, `which`, past the edge's deadline
                if (!only_coface_is(p, t, which)) {
                    go_live(p, t, time);  // the live collapse pops it and asks the edge's deadline
                    continue;
                }
                const std::size_t gp = std::size_t(std::ptrdiff_t(p) + ft_.co[t][which]);
                const std::uint32_t gid = std::uint32_t(gp * 8 + std::size_t(bit_index(ft_.co_bit[t][which])));
                float* deadline = deadlines_.find(gid);
                if (deadline && *deadline == collapse_store::FlatDeadlines::kProtected) continue;
                deadlines_.set(gid, collapse_store::FlatDeadlines::kProtected);
                ++result_.protected_edges;
                ++replayed_;
                if (record_) record_->events.push_back(e);
            }
        }
        drain(cur);
    }
    void mark_live(std::size_t p, std::uint8_t bit) {
        live_[p] |= bit;
        live_lo_ = std::min(live_lo_, p);
        live_hi_ = std::max(live_hi_, p);
    }
    // The deadline of a live curve edge, or null. An edit's replayed births keep only their time until a
    // live step asks (collapse_store::FlatDeadlines).
    float* deadline_of(std::uint32_t id) {
        float* d = deadlines_.find(id);
        if constexpr (Edited) {
            if (d && collapse_store::FlatDeadlines::is_birth(*d)) {
                const std::size_t p = id >> 3;
                const int t = int(id & 7);
                *d = deadline_after(collapse_store::FlatDeadlines::birth_time(*d), lat_.field_max(d_, p, t),
                                    lat_.field_max(o_, p, t));
            }
        }
        return d;
    }
    // True once the collapse was cancelled, or when SkeletonOptions::cancel is set now (then marks it).
    bool cancelled() {
        if (!result_.cancelled && cancel_ && cancel_->load(std::memory_order_relaxed)) result_.cancelled = true;
        return result_.cancelled;
    }
    void drain(std::uint32_t from) {
        queue_.drain(from, [this](std::uint32_t id, std::uint32_t now) { step(id, now); });
    }
    void step(std::uint32_t id, std::uint32_t now) {
        // SkeletonOptions::cancel, every 2^16 steps: once cancelled the queue is abandoned (the rest of the
        // collapse is skipped) and the result is marked cancelled.
        if (cancel_ && (++steps_ & 0xFFFF) == 0 && cancel_->load(std::memory_order_relaxed)) {
            result_.cancelled = true;
            queue_.abandon();
            return;
        }
        const std::size_t p = id >> 3;
        // A cube is never free.
        by_face_type(int(id & 7), [&](auto type) { step_t<decltype(type)::value>(p, now); });
    }
    // Removes the free face (p, T) with its only coface g, then checks the faces whose cofaces shrank:
    // g's other facets, then p's facets (this order fixes the queue's push order, hence the skeleton).
    template <int T>
    void step_t(std::size_t p, std::uint32_t now) {
        std::uint8_t* bits = c_.bits.data();
        constexpr std::uint8_t bit = std::uint8_t(1u << T);
        if (!(bits[p] & bit)) return;
        int k = 0, which = 0;
        for (int i = 0; i < FaceTables::coface_count(T); ++i)
            if (bits[std::ptrdiff_t(p) + ft_.co[T][i]] & ft_.co_bit[T][i]) ++k, which = i;
        if (k != 1) return;
        const std::size_t gp = std::size_t(std::ptrdiff_t(p) + ft_.co[T][which]);
        const std::uint8_t gbit = ft_.co_bit[T][which];
        const int tg = bit_index(gbit);
        const std::uint32_t gid = std::uint32_t(gp * 8 + std::size_t(tg));
        if constexpr (T == 0) {
            // Lifespan filter: an old enough curve edge is kept for good.
            float* deadline = deadline_of(gid);
            if (deadline && *deadline == collapse_store::DeadlineTable::kProtected) return;
            if (deadline && double(now) > double(*deadline)) {
                *deadline = collapse_store::DeadlineTable::kProtected;
                ++result_.protected_edges;
                if (record_) record_->events.push_back(CollapseHistory::event(CollapseHistory::kProtect, p * 8, now, which));
                return;
            }
            bits[p] &= std::uint8_t(~bit);
            bits[gp] &= std::uint8_t(~gbit);
            ++result_.removed_pairs;
            if (deadline) deadlines_.erase(gid);
        } else {
            bits[p] &= std::uint8_t(~bit);
            bits[gp] &= std::uint8_t(~gbit);
            ++result_.removed_pairs;
        }
        if (record_) record_->events.push_back(CollapseHistory::event(CollapseHistory::kPair, p * 8 + std::size_t(T), now, which));
        if constexpr (Edited) mark_live(gp, gbit);
        if (dim_of(T) == 2 && !comp_.empty()) {  // g is a cube: it joins the cell across p
            const std::size_t other = std::size_t(std::ptrdiff_t(p) + ft_.co[T][which == 0 ? 1 : 0]);
            comp_.set(gp, comp_.get(other));
        }
        // Dispatch once on g's type, so that every face checked below has a type known at compile time.
        if constexpr (dim_of(T) == 0) {
            switch (tg) {
                case 1: check_after<T, 1>(p, gp, now); break;
                case 2: check_after<T, 2>(p, gp, now); break;
                default: check_after<T, 3>(p, gp, now); break;
            }
        } else if constexpr (dim_of(T) == 1) {
            switch (tg) {
                case 4: check_after<T, 4>(p, gp, now); break;
                case 5: check_after<T, 5>(p, gp, now); break;
                default: check_after<T, 6>(p, gp, now); break;
            }
        } else {
            check_after<T, 7>(p, gp, now);
        }
    }
    // After (p, T) went with its coface (gp, TG): g's other facets, then p's facets, in table order.
    template <int T, int TG>
    void check_after(std::size_t p, std::size_t gp, std::uint32_t now) {
        [&]<int... I>(std::integer_sequence<int, I...>) {
            (check_facet_of_coface<T, TG, I>(p, gp, now), ...);
        }(std::make_integer_sequence<int, FaceTables::facet_count(TG)>{});
        [&]<int... I>(std::integer_sequence<int, I...>) {
            (check_t<FaceTables::facet_type(T, I)>(std::size_t(std::ptrdiff_t(p) + ft_.fa[T][I]), now), ...);
        }(std::make_integer_sequence<int, FaceTables::facet_count(T)>{});
    }
    template <int T, int TG, int I>
    void check_facet_of_coface(std::size_t p, std::size_t gp, std::uint32_t now) {
        constexpr int tf = FaceTables::facet_type(TG, I);
        const std::size_t q = std::size_t(std::ptrdiff_t(gp) + ft_.fa[TG][I]);
        if (!(tf == T && q == p)) check_t<tf>(q, now);
    }

    std::uint32_t find(std::uint32_t a) {
        while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
        return a;
    }

    static constexpr std::size_t kUnlabelled = 0xFFFF;
    collapse_store::PackedLabels comp_;
    std::vector<std::uint32_t> parent_;
    CubicalComplex& c_;
    const std::vector<std::uint16_t>& d_;
    const std::vector<std::uint16_t>& o_;
    Lattice lat_;
    FaceTables ft_;
    double scale_;
    const std::atomic<bool>* cancel_;
    CollapseHistory* record_;
    std::uint8_t* live_;
    std::size_t live_lo_ = ~std::size_t(0), live_hi_ = 0;  // index range of the live faces' lattice points
    std::size_t steps_ = 0;
    std::size_t replayed_ = 0;
    collapse_store::BucketQueue queue_;
    std::conditional_t<Edited, collapse_store::FlatDeadlines, collapse_store::DeadlineTable> deadlines_;
    CollapseResult result_;
};

}  // namespace

CubicalComplex void_complex(const VoxelGrid& grid) {
    CubicalComplex c;
    c.layout = PaddedLayout(grid.dims);
    c.bits.assign(c.layout.size(), 0);
    for (int z = 0; z < grid.dims.z; ++z)
        for (int y = 0; y < grid.dims.y; ++y) {
            const std::size_t row = grid.index(0, y, z);
            const std::size_t prow = c.layout.index(0, y, z);
            for (int x = 0; x < grid.dims.x; ++x)
                if (!grid.solid(row + std::size_t(x))) c.bits[prow + std::size_t(x)] = kCube;
        }
    const std::size_t s[3] = {1, c.layout.sy, c.layout.sz};
    auto cube = [&](std::size_t p) { return (c.bits[p] & kCube) != 0; };
    for (int z = 0; z <= grid.dims.z; ++z)
        for (int y = 0; y <= grid.dims.y; ++y)
            for (int x = 0; x <= grid.dims.x; ++x) {
                const std::size_t p = c.layout.index(x, y, z);
                std::uint8_t b = c.bits[p] & kCube;
                for (int n = 0; n < 3; ++n)
                    if (cube(p) || cube(p - s[n])) b |= square_bit(n);
                for (int a = 0; a < 3; ++a) {
                    const std::size_t u = s[(a + 1) % 3], v = s[(a + 2) % 3];
                    if (cube(p) || cube(p - u) || cube(p - v) || cube(p - u - v)) b |= edge_bit(a);
                }
                if (b & (kEdgeX | kEdgeY | kEdgeZ) || cube(p - s[0]) || cube(p - s[1]) || cube(p - s[2]) ||
                    cube(p - s[0] - s[1]) || cube(p - s[0] - s[2]) || cube(p - s[1] - s[2]) ||
                    cube(p - s[0] - s[1] - s[2]))
                    b |= kPoint;
                c.bits[p] = b;
            }
    return c;
}

CollapseResult collapse(CubicalComplex& c, const std::vector<std::uint16_t>& distance,
                        const std::vector<std::uint16_t>& opening, const SkeletonOptions& options,
                        CollapseHistory* record) {
    Collapser<false> k(c, distance, opening, options, record);
    return k.run(options.punch_cavities);
}

EditedCollapse collapse_edited(CubicalComplex& c, const std::vector<std::uint16_t>& distance,
                               const std::vector<std::uint16_t>& opening, const SkeletonOptions& options,
                               const CollapseHistory& before, const VoxelBox& changed, CollapseHistory* record) {
    EditedCollapse out;
    std::vector<std::uint8_t> live(c.bits.size(), 0);
    // Live from the start: every face with an incident voxel in the box (its lattice point is in
    // box.lo .. box.hi + 1 and each face type at it has the voxel at that point, or at one step below it).
    if (!changed.empty()) {
        const glm::ivec3 lo = glm::max(changed.lo, glm::ivec3(0)), hi = glm::min(changed.hi + 1, c.layout.dims - 3);
        for (int z = lo.z; z <= hi.z; ++z)
            for (int y = lo.y; y <= hi.y; ++y)
                for (int x = lo.x; x <= hi.x; ++x) live[c.layout.index(x, y, z)] = 0xFF;
    }
    // Faces whose distance or opening changed (around the door, and through it the rooms' openings) are
    // not made live: their recorded steps are replayed while they hold. Tried: making every face of such a
    // voxel live from the start moved a curve end of two-rooms at 128 by 11 voxels from a whole build's
    // (the live region's border met the recorded curve there), where replaying them leaves 1-voxel shifts.
    if (record) record->events.reserve(record->events.size() + before.events.size() + before.events.size() / 8);
    Collapser<true> k(c, distance, opening, options, record, live.data());
    out.result = k.run(options.punch_cavities, &before);
    out.replayed = k.replayed();
    VoxelBox box{glm::ivec3(std::numeric_limits<int>::max()), glm::ivec3(std::numeric_limits<int>::min())};
    for (std::size_t p = 0; p < live.size(); ++p) {
        if (!live[p]) continue;
        out.live_faces += std::size_t(std::popcount(unsigned(live[p])));
        const glm::ivec3 v = c.layout.coords(p);
        box.lo = glm::min(box.lo, v);
        box.hi = glm::max(box.hi, v);
    }
    out.live_box = box.empty() ? VoxelBox{} : box;
    return out;
}

}  // namespace skelgi
