// Triangles that receive light but take no part in its transport ("passive"): calculation
// surfaces (core/scene.h), and triangles that duplicate another in place - the same three
// vertex positions, wound the same way (a mesh duplicated without moving it, a scene
// imported twice). Both copies of a duplicate passed every visibility test, so each
// received, reflected and emitted the light of one surface: a closed cube with two of its
// faces doubled absorbed 1.9x the power it emitted (issue 14). A duplicate now shows the
// light at its place like its original but neither emits, reflects into the solve, casts
// shadows nor counts in the scene's area; the original is the first emitting copy in mesh
// order, or the first copy where none emits.
// Opposite windings (back-to-back faces of a thin wall) are not duplicates: each side
// lights its own half-space. Coplanar overlaps that are triangulated differently are not
// found here.
#pragma once

#include "atlas/elements.h"
#include "core/scene.h"

namespace rb {

// Fills set.passive, set.duplicates and set.duplicate_of_mesh (atlas/elements.h) from the
// scene and the set's global triangle order.
void mark_passive_triangles(const Scene& scene, ElementSet& set);

}  // namespace rb
