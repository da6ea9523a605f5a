// Input bounds that keep the float32 solve finite (issue 14): light far above any real one
// overflowed float32 during the solve (emission or intensity 3e38: Inf pages, NaN stats), and
// scenes of extreme scale lost their element areas (1e-20 m: areas below float32's smallest
// normal number, nothing shot) or their distances (1e30 m). The limits sit many orders of
// magnitude beyond real scenes, so no real input meets them.
#pragma once

namespace rb {

// Exitance (W/m²), intensity (W/sr, and a luminaire's peak candela x scale x colour) and
// irradiance (W/m²). The Sun's own surface emits 6.3e7 W/m².
constexpr double k_max_light = 1e20;
// The scene's extent (bounding-box diagonal of its geometry and point lights), metres:
// 0.1 mm to 1000 km.
constexpr double k_min_scene_extent = 1e-4;
constexpr double k_max_scene_extent = 1e6;

}  // namespace rb
