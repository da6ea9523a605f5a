// Adaptive subdivision at shadow boundaries (paper 4). Detection: from the shooter's view,
// every triangle's rasterised fragments are counted (n_r, no depth test) and the visible
// ones (n_v: lit as a shot would find them, against a depth pre-pass of the occluders);
// b_l <= n_v/n_r <= b_u marks a shadow boundary. The paper counts with two occlusion
// queries per triangle; here one draw counts every triangle at once (boundary_count.frag).
// Which shooters look: those of direct light only (lamps, the sun, area lights), before the
// atlas is made (Engine::refine_for_direct_light), unless Settings::subdivision_reflected,
// which also looks before every reflecting triangle's first shot, as the paper does.
// Refinement is internal and never touches the user's mesh: regular 1 -> 4 refinement of a
// triangle is carried by its tile, whose edge doubles per level (the result for each
// original triangle lives in one tile at the resolution its children reached), with Baum's
// balance criterion (neighbours differ by at most one level).
#pragma once

#include <vector>

#include "atlas/elements.h"
#include "core/scene.h"
#include "core/settings.h"
#include "gpu/gl_handles.h"
#include "gpu/visibility_pass.h"

namespace rb::gpu {

class ShadowBoundaryDetector {
public:
    explicit ShadowBoundaryDetector(int resolution);
    // n_v / n_r per global triangle, -1 where the triangle covers fewer than `min_fragments`.
    // Every triangle is measured; only `occluders` fill the depth (calculation surfaces
    // receive shadows and cast none).
    // depth_tolerance: the gather's (Settings::depth_tolerance), so that n_v counts the
    // fragments a shot would light; light_shot: the view is a lamp's, whose map is drawn so
    // (VisibilityPass::render with ids: the horizon's grid), else an element's.
    // penumbra (optional): per triangle the narrowest penumbra width (m) of its hidden
    // fragments seen from an area light `light_extent` across (+inf where none).
    std::vector<float> visible_ratio(const VisibilityView& view, GLuint tri_buffer, int tri_count,
                                     const OccluderRuns& occluders, float depth_tolerance, bool light_shot,
                                     int min_fragments = 4, float light_extent = 0.0f,
                                     std::vector<float>* penumbra = nullptr);
    // Sets flag[t] for every triangle whose visible_ratio lies in [b_l, b_u] (Settings'
    // subdivision_lower / upper): a shadow boundary seen from this view. From an area light
    // (light_extent > 0, with texel[t] the triangle's texel edge, m) only where its narrowest
    // penumbra is at most k_resolved_penumbra texels wide: a wider one is already resolved by
    // the tile's texels (the Cornell room's ceiling panel: every box edge), and refining it
    // costs elements in every later shot for nothing; such triangles are set in *wide.
    void mark_boundaries(const VisibilityView& view, GLuint tri_buffer, const OccluderRuns& occluders,
                         const Settings& settings, bool light_shot, std::vector<char>& flag,
                         float light_extent = 0.0f, const std::vector<float>* texel = nullptr,
                         std::vector<char>* wide = nullptr);
    static constexpr float k_resolved_penumbra = 2.0f;

private:
    int m_resolution;
    Program m_depth_program;  // the visibility map's own (its depth, for the pre-pass)
    Program m_count_program;  // its stages with boundary_count.frag
    Texture m_depth;
    Texture m_nearest;  // R32I: the occluder nearest per texel
    Framebuffer m_depth_fbo;
    Framebuffer m_count_fbo;  // no attachment: the counts go to a buffer
    VertexArray m_vao;
    Buffer m_counts;
    Buffer m_view;  // its views' ShotView (gpu/shot_view.h)
    int m_count_capacity = 0;  // triangles m_counts holds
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
