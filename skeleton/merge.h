// Optional merging of skeleton nodes whose maximal balls overlap (docs/method.md step 5, the authors'
// "segmented" skeleton; docs/skeleton.md, "Merging"). Off by default: SkeletonOptions::merge_fraction.
#pragma once
#include <cstdint>
#include <vector>

#include "skeleton/graph.h"

namespace skelgi {

// Contracts edges (a, b) whose nodes lie closer than fraction * max(maxball_a, maxball_b), greedily
// by increasing length / max(maxball) (ties by edge index), each test made between the current merged
// nodes. A merged node keeps the position and maximal ball of its member with the largest ball (ties:
// the lower id), so it stays a skeleton point in the void. An edge is never contracted when its two
// nodes share a neighbour or are joined by more than one edge: each contraction then removes exactly
// one node and one edge, so components and cycles (E - V + C) are those of the input. Surviving nodes
// keep their relative order; edges are rebuilt (sorted, Euclidean lengths) with their adjacency.
// Returns, per input node, its node in the merged graph.
std::vector<std::uint32_t> merge_overlapping_nodes(SkeletonGraph& graph, double fraction);

}  // namespace skelgi
