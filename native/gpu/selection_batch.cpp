#include "gpu/selection_batch.h"

#include <algorithm>

#include "core/luminance.h"

namespace rb::gpu {

std::vector<int> batch_after(const std::vector<glm::vec4>& power, int best, float best_w,
                             const std::function<bool(int)>& accept, double to_target) {
    const float floor = k_batch_share * best_w;
    std::vector<int> next;
    for (size_t p = 0; p < power.size(); ++p)
        if (int(p) != best && power[p].w > 0.0f && power[p].w >= floor && accept(int(p))) next.push_back(int(p));
    const size_t take = std::min(next.size(), size_t(k_batch - 1));
    std::partial_sort(next.begin(), next.begin() + ptrdiff_t(take), next.end(), [&](int a, int b) {
        return power[size_t(a)].w > power[size_t(b)].w || (power[size_t(a)].w == power[size_t(b)].w && a < b);
    });
    next.resize(take);
    double shot = best >= 0 && size_t(best) < power.size() ? luminance(power[size_t(best)]) : 0.0;
    for (size_t i = 0; i < next.size(); ++i) {
        if (shot >= to_target) {
            next.resize(i);
            break;
        }
        shot += luminance(power[size_t(next[i])]);
    }
    return next;
}

}  // namespace rb::gpu
