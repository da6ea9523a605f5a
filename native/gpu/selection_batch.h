// Batched selection (issue 10): after one reduction, the next shooters by unshot power shoot
// before the next reduction. Selection is a pass over every element and a read-back; at
// 209 k triangles (4.4 M elements) it was 56 of the 382 ms of a cluster iteration, and on
// the street at 32 texels/m (468 triangles, 4.3 M elements) 0.1 s of each ~0.6 s
// triangle shot. A queued shooter shoots its unshot power as it is when its turn comes
// (the shooter is built from the residual then), so what a batch changes is only the order:
// those ranked after the first shoot before one that the first shots may have lifted above
// them. 50 k-triangle box room (bench_scaling, clusters): the same RMS at every sampled
// iteration with batches of up to 8 within 1/2 of the best or up to 16 within 1/4.
#pragma once

#include <functional>
#include <vector>

#include <glm/glm.hpp>

namespace rb::gpu {

constexpr float k_batch_share = 0.25f;  // down to this share of the best's power (.w)
constexpr int k_batch = 16;             // shots per reduction, the best included

// The shooters to queue after `best`: power[i].w > 0 and >= k_batch_share of best_w, and
// accept(i); at most k_batch - 1, strongest first (ties: the lower index). `to_target`: the
// unshot power (luminance of .rgb) still to shoot before the target convergence; a shot
// takes at most its own power off the unshot total, so the batch ends with the shot after
// which the shots so far (the best's included) could have reached the target: a batch never
// shoots past it (without: up to k_batch - 1 shots past, 67 -> 82 iterations to 90% in
// bench_density.py).
std::vector<int> batch_after(const std::vector<glm::vec4>& power, int best, float best_w,
                             const std::function<bool(int)>& accept, double to_target);

}  // namespace rb::gpu
