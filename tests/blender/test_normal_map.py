"""Normal maps from Blender to the bake (paper 3.3, issue 5): the sample's map reaches the core
with its pixels, the exported tangent frame rebuilds Cycles' mapped normal (svm_node_normal_map)
under a mirroring transform, and in the baked sample the facet halves facing the lamp are
brighter than the ones facing away."""
import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
from harness import expect  # noqa: E402

sys.path.insert(0, harness.SAMPLES)
import sample_geometry as geo  # noqa: E402

harness.addon()
from radbake import export  # noqa: E402

LAMP = np.array([-1.2, 0.2, 2.0])     # the sample's point lamp; the wall is y = 1.5, x in ±1.5


def _export():
    desc = export.export_scene(bpy.context, bpy.context.scene.radbake)
    export.cleanup(desc)
    wall = next(m for m in desc.meshes if m.name.startswith("back wall"))
    return desc, wall


def test_sample_normal_map_reaches_the_core_with_its_pixels():
    harness.open_sample("normalmap_box.blend")
    img = bpy.data.images["facets_normal"]
    expect(img.source == 'FILE' and img.packed_file is not None,
           f"facets_normal is {img.source}, packed={img.packed_file is not None}: the .blend "
           f"does not hold its pixels")
    desc, wall = _export()
    notes = [w for w in desc.warnings if "normal map" in w]
    expect(not notes, f"warnings: {notes}")
    u = (np.arange(128) + 0.5) / 128
    want = np.array([geo.facet_normal(x) for x in u])            # tangent space, per column
    got = wall.normal_map[64].astype(np.float64) * 2.0 - 1.0      # one row, decoded
    err = np.abs(got - want).max()
    expect(err < 2.5 / 255, f"decoded normal map differs from the facets by {err:.4f}")
    expect(wall.normal_map_strength == 1.0, f"strength {wall.normal_map_strength}")


def _mapped(n, t, sign, c):
    """Cycles svm_node_normal_map: B = sign * cross(N, T), n' = normalize(T x + B y + N z)."""
    b = sign[:, None] * np.cross(n, t)
    p = t * c[0] + b * c[1] + n * c[2]
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def test_exported_frame_rebuilds_cycles_normal_under_mirroring():
    harness.open_sample("normalmap_box.blend")
    ob = bpy.data.objects["back wall"]
    ob.matrix_world = (ob.matrix_world @ _rotation_z(25.0) @ _scale(-1.2, 1.2, 1.2))
    bpy.context.view_layer.update()
    desc, wall = _export()
    rmap = next(r for r in desc.receivers if r.object_name == ob.name)
    loops = rmap.tri_loops[rmap.tri_part == 0]
    # Cycles builds the mapped normal in object space, then applies the normal transform.
    me = ob.data
    me.calc_tangents(uvmap="UVMap")
    n_o = np.array([tuple(me.loops[i].normal) for i in loops.ravel()])
    t_o = np.array([tuple(me.loops[i].tangent) for i in loops.ravel()])
    s_o = np.array([me.loops[i].bitangent_sign for i in loops.ravel()])
    m = np.array(ob.matrix_world)[:3, :3]
    normal_mat = np.linalg.inv(m).T
    n_w = wall.normals.reshape(-1, 3)
    t_w, s_w = wall.tangents.reshape(-1, 4)[:, :3], wall.tangents.reshape(-1, 4)[:, 3]
    worst = 0.0
    for c in ((0.5, 0.0, math.sqrt(0.75)), (0.0, -0.6, 0.8), (-0.3, 0.4, math.sqrt(0.75))):
        want = _mapped(n_o, t_o, s_o, c) @ normal_mat.T
        want /= np.linalg.norm(want, axis=1, keepdims=True)
        got = _mapped(n_w, t_w, s_w, c)
        worst = max(worst, float(np.abs(got - want).max()))
    print(f"    mirrored frame: largest difference {worst:.2e}")
    expect(worst < 1e-4, f"exported frame differs from Cycles' by {worst}")
    c = wall.positions[wall.triangles].mean(axis=1)
    e = np.cross(*(wall.positions[wall.triangles][:, k] - wall.positions[wall.triangles][:, 0]
                   for k in (1, 2)))
    expect(np.all(np.sum(e * (np.array([0.0, 0.0, 1.25]) - c), axis=1) > 0),
           "the mirrored wall still faces into the room")


def _rotation_z(deg):
    from mathutils import Matrix
    return Matrix.Rotation(math.radians(deg), 4, 'Z')


def _scale(x, y, z):
    from mathutils import Matrix
    return Matrix.Diagonal((x, y, z, 1.0))


def test_srgb_tagged_normal_map_is_read_as_blender_shades_it_and_reported():
    harness.open_sample("normalmap_box.blend")
    bpy.data.images["facets_normal"].colorspace_settings.name = 'sRGB'
    desc, wall = _export()
    expect(any("sRGB" in w and "Non-Color" in w for w in desc.warnings), f"{desc.warnings}")
    stored = np.array(geo.facet_normal(0.01)) * 0.5 + 0.5      # a -u facet pixel
    got = wall.normal_map[64, 0].astype(np.float64)
    srgb = np.where(stored <= 0.04045, stored / 12.92, ((stored + 0.055) / 1.055) ** 2.4)
    expect(np.abs(got - srgb).max() < 0.01, f"{got} is not the sRGB-decoded {srgb}")


def test_baked_facets_facing_the_lamp_are_brighter():
    harness.open_sample("normalmap_box.blend")
    bpy.context.scene.radbake.preset = "fast"
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake did not finish")
    wall = bpy.data.objects["back wall"]
    n_face = np.array([0.0, -1.0, 0.0])
    ratios, contrast, direct = [], [], []
    for k in range(2, 8):                  # facets right of the lamp: the -u halves face it
        x0 = -1.5 + 3.0 * k / 8
        pts = [np.array([x0 + 0.09, 1.5, 1.4]), np.array([x0 + 0.28, 1.5, 1.4])]
        b = [float(probe.luminance(probe.value_at(wall, p))) for p in pts]
        ratios.append(b[0] / b[1])
        contrast.append((b[0] - b[1]) / (b[0] + b[1]))
        cos = []
        for p in pts:
            t = geo.facet_normal((p[0] + 1.5) / 3.0)
            n = t[0] * np.array([1.0, 0.0, 0.0]) + t[1] * np.array([0.0, 0.0, 1.0]) + t[2] * n_face
            d = LAMP - p
            cos.append(max(float(n @ d) / np.linalg.norm(d), 0.0))
        direct.append((cos[0] - cos[1]) / (cos[0] + cos[1]))
    print("    facing / away per facet: " + ", ".join(f"{r:.2f}" for r in ratios) +
          "; contrast (f-a)/(f+a): " + ", ".join(f"{c:.2f}" for c in contrast) +
          " (direct light alone: " + ", ".join(f"{c:.2f}" for c in direct) + ")")
    expect(all(r > 1.1 for r in ratios), f"facets facing the lamp not brighter: {ratios}")
    # Light from the rest of the room (ρ = 0.7 everywhere) reaches both halves alike and
    # dilutes the direct light's contrast; what is left must still be clear.
    expect(np.mean(contrast) > 0.25 * np.mean(direct),
           f"bump contrast {np.mean(contrast):.2f} is under a quarter of the direct light's "
           f"{np.mean(direct):.2f}")


harness.run(globals())
