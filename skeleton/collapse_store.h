// Working storage of the collapse (docs/method.md step 4, skeleton/complex.cpp), sized for a 256^3 grid
// within the build's memory budget (docs/skeleton.md, "Memory"): the bucket queue of pending free faces,
// the deadline table of live curve edges and the complement labels. Internal to skeleton/; plain containers, no policy.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace skelgi::collapse_store {

// FIFO queues of 32-bit face ids per integer key (fire-front time), drained in increasing key order.
// Measured at 256^3 (builtin:cornell): up to 8.9 M faces pending at once, most of them neighbours of
// the face pushed before them. Each key's queue is a list of 1 KiB chunks holding the ids as
// variable-length deltas to the previous id of the same key (zigzag, 7 bits per byte: 1-2 bytes for a
// neighbour instead of 4), and drained chunks go back to a free list, so the queue costs about its
// pending entries and never holds a vector's doubling slack.
class BucketQueue {
public:
    void push(std::uint32_t key, std::uint32_t id) {
        if (key >= buckets_.size()) buckets_.resize(std::size_t(key) + 1 + buckets_.size() / 2);
        Bucket& b = buckets_[key];
        if (b.tail == kNil || used_[b.tail] + kMaxCode > kChunkBytes) {
            const std::uint32_t c = new_chunk();
            if (b.tail == kNil) b.head = c;
            else next_[b.tail] = c;
            b.tail = c;
        }
        const std::int64_t delta = std::int64_t(id) - std::int64_t(b.last);
        std::uint64_t z = (std::uint64_t(delta) << 1) ^ std::uint64_t(delta >> 63);
        std::uint8_t* out = chunk(b.tail) + used_[b.tail];
        int n = 0;
        while (z >= 0x80) {
            out[n++] = std::uint8_t(z | 0x80);
            z >>= 7;
        }
        out[n++] = std::uint8_t(z);
        used_[b.tail] = std::uint16_t(used_[b.tail] + n);
        b.last = id;
    }

    // Pops every id from key `from` upward, in push order within a key, calling step(id, key); step may
    // push ids at keys >= the current one (they are drained in this same call). After abandon() (called
    // from a step) the drain returns and the queue must not be used again.
    template <class Step>
    void drain(std::uint32_t from, Step&& step) {
        drain_below(from, ~std::size_t(0), step);
    }
    // The same for the keys below `limit` only: later keys stay queued.
    template <class Step>
    void drain_below(std::uint32_t from, std::size_t limit, Step&& step) {
        for (std::size_t key = from; key < buckets_.size() && key < limit && !abandoned_; ++key) {
            if (buckets_[key].head == kNil) continue;
            std::uint32_t c = buckets_[key].head;
            std::size_t pos = 0;
            std::uint32_t prev = 0;
            for (;;) {
                if (pos < used_[c]) {  // re-read each time: step may have appended to this chunk
                    const std::uint8_t* in = chunk(c);
                    std::uint64_t z = 0;
                    int shift = 0;
                    std::uint8_t byte;
                    do {
                        byte = in[pos++];
                        z |= std::uint64_t(byte & 0x7F) << shift;
                        shift += 7;
                    } while (byte & 0x80);
                    const std::int64_t delta = std::int64_t(z >> 1) ^ -std::int64_t(z & 1);
                    prev = std::uint32_t(std::int64_t(prev) + delta);
                    step(prev, std::uint32_t(key));
                    if (abandoned_) return;
                    continue;
                }
                const std::uint32_t nx = next_[c];
                free_.push_back(c);
                if (nx == kNil) break;
                c = nx;
                pos = 0;
            }
            buckets_[key] = Bucket{};
        }
    }

    void abandon() { abandoned_ = true; }

    // Bytes held at the fullest (chunks are reused, never freed before the queue goes).
    std::size_t peak_bytes() const {
        return slabs_.size() * kChunksPerSlab * kChunkBytes + next_.capacity() * 6 + buckets_.capacity() * sizeof(Bucket);
    }

private:
    bool abandoned_ = false;
    static constexpr std::uint32_t kNil = 0xFFFFFFFFu;
    static constexpr std::size_t kChunkBytes = 1024, kChunksPerSlab = 256, kMaxCode = 5;  // 33-bit zigzag
    struct Bucket {
        std::uint32_t head = kNil, tail = kNil;
        std::uint32_t last = 0;  // the last id pushed: the base of the next delta
    };
    std::uint8_t* chunk(std::uint32_t c) const { return slabs_[c / kChunksPerSlab].get() + (c % kChunksPerSlab) * kChunkBytes; }
    std::uint32_t new_chunk() {
        std::uint32_t c;
        if (!free_.empty()) {
            c = free_.back();
            free_.pop_back();
        } else {
            c = std::uint32_t(next_.size());
            if (c % kChunksPerSlab == 0) slabs_.push_back(std::make_unique<std::uint8_t[]>(kChunksPerSlab * kChunkBytes));
            next_.push_back(kNil);
            used_.push_back(0);
        }
        next_[c] = kNil;
        used_[c] = 0;
        return c;
    }
    std::vector<Bucket> buckets_;
    std::vector<std::unique_ptr<std::uint8_t[]>> slabs_;
    std::vector<std::uint32_t> next_;  // per chunk: the next chunk of its key, kNil at the tail
    std::vector<std::uint16_t> used_;  // per chunk: bytes written
    std::vector<std::uint32_t> free_;
};

// Map edge id -> protection deadline (fixed-point time) of the curve edges alive at the moment; an
// entry is erased when its edge is removed. Measured at 256^3 (builtin:cornell): up to 1.6 M live.
// Robin Hood linear probing with backward-shift deletion (no tombstones), filled up to 80 %, so the
// table is at most 2.5x its live entries (16 MiB there; the previous table with tombstones and a 25-50 %
// fill took 64 MiB plus 32 MiB while rehashing). Cache layout (profiled: the probes were about 27 % of
// the corridor's build at 256): key and value share a slot, and an id's home slot keeps its low 6 bits
// (8 consecutive lattice points along x, all their faces) adjacent; only the block above is hashed.
class DeadlineTable {
public:
    static constexpr float kProtected = -1.0f;
    DeadlineTable() { slots_.assign(std::size_t(1) << bits_, Slot{kEmpty, 0.f}); }
    float* find(std::uint32_t key) {
        const std::size_t mask = slots_.size() - 1;
        std::size_t i = home(key);
        for (std::size_t d = 0;; ++d, i = (i + 1) & mask) {
            const std::uint32_t k = slots_[i].key;
            if (k == key) return &slots_[i].value;
            if (k == kEmpty || ((i - home(k)) & mask) < d) return nullptr;  // it would sit before k
        }
    }
    void set(std::uint32_t key, float value) {
        if (float* v = find(key)) {
            *v = value;
            return;
        }
        if (5 * (count_ + 1) > 4 * slots_.size()) grow();
        insert(Slot{key, value});
        ++count_;
    }
    void erase(std::uint32_t key) {
        const std::size_t mask = slots_.size() - 1;
        std::size_t i = home(key);
        for (std::size_t d = 0;; ++d, i = (i + 1) & mask) {
            const std::uint32_t k = slots_[i].key;
            if (k == kEmpty || (k != key && ((i - home(k)) & mask) < d)) return;
            if (k == key) break;
        }
        // Backward shift: pull the following displaced entries one slot toward their home.
        for (std::size_t j = (i + 1) & mask; slots_[j].key != kEmpty && ((j - home(slots_[j].key)) & mask) != 0;
             j = (j + 1) & mask) {
            slots_[i] = slots_[j];
            i = j;
        }
        slots_[i].key = kEmpty;
        --count_;
    }

    // Bytes at the fullest: the slots, plus the previous half while the last growth copied them.
    std::size_t peak_bytes() const { return slots_.size() * sizeof(Slot) * 3 / 2; }

private:
    struct Slot {
        std::uint32_t key;
        float value;
    };
    static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;  // face ids stay below 2^32 - 8
    static constexpr int kLowBits = 6;
    // bits_ >= 10 > kLowBits: the top bits_ - kLowBits bits of the block's Fibonacci hash pick the group.
    std::size_t home(std::uint32_t key) const {
        const std::uint64_t block = std::uint64_t(key >> kLowBits) * 0x9E3779B97F4A7C15ull;
        return std::size_t(((block >> (64 - (bits_ - kLowBits))) << kLowBits) | (key & ((1u << kLowBits) - 1)));
    }
    void insert(Slot s) {
        const std::size_t mask = slots_.size() - 1;
        std::size_t i = home(s.key);
        for (std::size_t d = 0;; ++d, i = (i + 1) & mask) {
            if (slots_[i].key == kEmpty) {
                slots_[i] = s;
                return;
            }
            const std::size_t dk = (i - home(slots_[i].key)) & mask;
            if (dk < d) {  // the resident is closer to its home: it moves on, s takes its place
                std::swap(s, slots_[i]);
                d = dk;
            }
        }
    }
    void grow() {
        std::vector<Slot> old = std::move(slots_);
        ++bits_;
        slots_.assign(std::size_t(1) << bits_, Slot{kEmpty, 0.f});
        for (const Slot& s : old)
            if (s.key != kEmpty) insert(s);
    }
    std::vector<Slot> slots_;
    std::size_t count_ = 0;
    int bits_ = 10;
};

// A small label per cell, packed in the fewest bits (1, 2, 4, 8 or 16) that hold 0 .. labels - 1.
class PackedLabels {
public:
    void allocate(std::size_t cells, std::size_t labels) {
        shift_ = 0;
        while (shift_ < 4 && (std::size_t(1) << (1u << shift_)) < labels) ++shift_;
        mask_ = (std::uint64_t(1) << (1u << shift_)) - 1;
        words_.assign(((cells << shift_) + 63) / 64, 0);
    }
    bool empty() const { return words_.empty(); }
    std::uint32_t get(std::size_t i) const {
        const std::size_t bit = i << shift_;
        return std::uint32_t((words_[bit >> 6] >> (bit & 63)) & mask_);
    }
    void set(std::size_t i, std::uint32_t v) {
        const std::size_t bit = i << shift_;
        std::uint64_t& w = words_[bit >> 6];
        w = (w & ~(mask_ << (bit & 63))) | ((std::uint64_t(v) & mask_) << (bit & 63));
    }
    std::size_t bytes() const { return words_.size() * 8; }

private:
    std::vector<std::uint64_t> words_;
    unsigned shift_ = 0;  // log2 of the bits per label
    std::uint64_t mask_ = 1;
};

// The same map for an edit's collapse (collapse_edited), which replays every birth of the collapse before
// it: a flat array of one deadline per lattice edge (12 bytes per lattice point), because hundreds of
// thousands of births into DeadlineTable cost more than the rest of the replay (measured on two-rooms at
// 128: 437 700 births). Removed edges keep their entry: an absent face is never looked up again.
class FlatDeadlines {
public:
    static constexpr float kProtected = DeadlineTable::kProtected;
    explicit FlatDeadlines(std::size_t lattice_points) : v_(3 * lattice_points, kNone) {}
    float* find(std::uint32_t id) {
        float& d = v_[slot(id)];
        return d == kNone ? nullptr : &d;
    }
    void set(std::uint32_t id, float value) { v_[slot(id)] = value; }
    void erase(std::uint32_t) {}
    // A replayed birth keeps its time (as -(3 + time), exact below 2^24) until the deadline is asked for.
    void set_birth(std::uint32_t id, std::uint32_t time) { v_[slot(id)] = -3.0f - float(time); }
    static bool is_birth(float v) { return v <= -3.0f; }
    static double birth_time(float v) { return -double(v) - 3.0; }
    std::size_t peak_bytes() const { return v_.size() * sizeof(float); }

private:
    static constexpr float kNone = -2.0f;
    static std::size_t slot(std::uint32_t id) { return std::size_t(id >> 3) * 3 + ((id & 7u) - 1u); }  // edges: bits 1-3
    std::vector<float> v_;
};

}  // namespace skelgi::collapse_store
