// Post-process (paper 3.1): element values scattered into a page, then the display-only
// dilation passes, read back as float RGBA.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "atlas/atlas_layout.h"
#include "gpu/gl_handles.h"

namespace rb::gpu {

class PostPass {
public:
    PostPass();
    // Elements [first, first+count) all lie on this page; values = per-element vec4 buffer.
    std::vector<float> page_image(const AtlasPage& page, const std::vector<int>& owner, int first, int count,
                                  GLuint elems, GLuint values, const glm::vec3& ambient, bool weight_by_rho,
                                  int passes);

private:
    Program m_scatter, m_dilate;
};

}  // namespace rb::gpu
