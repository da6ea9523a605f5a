// Adaptive subdivision at shadow boundaries (paper 4). Detection: from the shooter's view,
// every triangle is counted twice with occlusion queries, all its rasterised fragments
// (no depth test) and the visible ones (after a depth pre-pass, LEQUAL); b_l <= n_v/n_r <=
// b_u marks a shadow boundary. Refinement is internal and never touches the user's mesh:
// regular 1 -> 4 refinement of a triangle is carried by its tile, whose edge doubles per
// level (the result for each original triangle lives in one tile at the resolution its
// children reached), with Baum's balance criterion (neighbours differ by at most one level).
#pragma once

#include <vector>

#include "atlas/elements.h"
#include "core/scene.h"
#include "gpu/gl_handles.h"
#include "gpu/visibility_pass.h"

namespace rb::gpu {

class ShadowBoundaryDetector {
public:
    explicit ShadowBoundaryDetector(int resolution);
    // n_v / n_r per global triangle, -1 where the triangle covers fewer than `min_fragments`.
    // Every triangle is measured; only `occluders` fill the depth (calculation surfaces
    // receive shadows and cast none).
    std::vector<float> visible_ratio(const VisibilityView& view, GLuint tri_buffer, int tri_count,
                                     const OccluderRuns& occluders, int min_fragments = 4);

private:
    int m_resolution;
    Program m_program;
    Texture m_depth;
    Framebuffer m_fbo;
    VertexArray m_vao;
    std::vector<Query> m_queries;
};

// Raises levels[mesh][tri] of the flagged triangles by one (up to max_level) and then the
// neighbours (sharing an edge) until no two neighbours differ by more than one level.
// Returns how many triangles changed level.
int refine_levels(const Scene& scene, const std::vector<TriangleRef>& flagged, int max_level,
                  std::vector<std::vector<int>>& levels);

// Per-element values of the old element set carried to the new one: bilinear on the old
// tile's texels of the same triangle (children inherit the parent's values by linear
// interpolation, paper 4). `conserve` rescales per triangle so Σ value·area is unchanged.
std::vector<glm::vec4> resample_elements(const ElementSet& old_set, const AtlasLayout& old_layout,
                                         const ElementSet& new_set, const AtlasLayout& new_layout,
                                         const std::vector<glm::vec4>& values, bool conserve);

}  // namespace rb::gpu
