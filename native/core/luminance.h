// The luminance weights the solver measures power by (shader twin: luminance() in
// shaders/common.glsl): shooter selection, convergence, energy balance and the planner all
// weigh RGB the same way. (Tone mapping uses Rec. 709's, in io/preview.cpp.)
#pragma once

namespace rb {

template <class C>
double luminance(const C& c) {
    return 0.3 * double(c.x) + 0.59 * double(c.y) + 0.11 * double(c.z);
}

}  // namespace rb
