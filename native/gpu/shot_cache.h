// Stored form-factor rows of element shots (issue 10). A shooter block's row - the form
// factor with visibility, and the shot's normalisation scale, from the block to every
// element - depends on geometry only: the block's centre and normal are area-weighted
// (shooter_build.comp), its outline is its texels' square clipped to the triangle, and its
// visibility map sees a scene that does not move. So a later shot of the same block is the
// same row times its new radiosity: one pass over the elements instead of a visibility map
// and a gather. Progressive radiosity shoots most triangles several times (the Cornell room
// 2.4 shots per triangle to 97%), so where the rows of every block fit a memory budget the
// re-shots cost almost nothing and need not go coarser (Settings::coarse_reshots).
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>

#include "gpu/gl_handles.h"

namespace rb::gpu {

class ShotCache {
public:
    // Rows of `elements` floats; no more than `budget_bytes` in all (0: stores nothing).
    // Drops every stored row (the element set changed: subdivision).
    void reset(size_t elements, size_t budget_bytes);
    static uint64_t key(int tri, int level, int corner_x, int corner_y);
    // The row of a block, or 0 when it is not stored.
    GLuint find(uint64_t key) const;
    // A new row for the block, written by the shot being made (shot_apply.comp); 0 when the
    // budget is spent, and then the shot is made the usual way without storing it.
    GLuint store(uint64_t key);
    size_t rows() const { return m_rows.size(); }
    size_t bytes() const { return m_rows.size() * m_row_bytes; }

private:
    std::unordered_map<uint64_t, Buffer> m_rows;
    size_t m_row_bytes = 0;
    size_t m_capacity = 0;  // rows
};

}  // namespace rb::gpu
