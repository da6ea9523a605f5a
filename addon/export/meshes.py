"""Surfaces in the light transport -> MeshDesc (world space, loop triangles, corner normals).

Each surface is split by material slot, so every core mesh has one material (one albedo
texture, one normal map).  A bake target also gets a ReceiverMap, which keeps the loop of
every exported corner so the importer can write the result back onto the object's own mesh;
everything else (instances, objects that are not targets) only casts shadows and bounces
light.  Which objects these are is objects.py's decision.
"""
import numpy as np

from . import materials
from .objects import flag
from .. import texel_density
from ..importer import names
from .scene_desc import MeshDesc, ReceiverMap


def export_surface(item, desc):
    """Add one objects.Item's surface to desc (temporary evaluated mesh, cleared after)."""
    me = item.ob_eval.to_mesh()
    if me is None:
        return
    try:
        exported = _export_one(item, me, desc)
    finally:
        item.ob_eval.to_mesh_clear()
    if exported and item.instance:
        desc.instance_count += 1
    elif exported and not item.target:
        desc.transport_only.append(item.name)


def _corner_normals(me):
    """(L,3) per-loop normals: custom split normals where set, else smooth/flat shading."""
    out = np.empty(len(me.loops) * 3, dtype=np.float32)
    if hasattr(me, "corner_normals"):          # Blender 4.1+
        me.corner_normals.foreach_get("vector", out)
    else:                                      # Blender 3.x / 4.0
        me.calc_normals_split()
        me.loops.foreach_get("normal", out)
    return out.reshape(-1, 3).astype(np.float64)


def _loop_triangles(me):
    me.calc_loop_triangles()
    n = len(me.loop_triangles)
    tri_loops = np.empty(n * 3, dtype=np.int64)
    tri_verts = np.empty(n * 3, dtype=np.int64)
    tri_polys = np.empty(n, dtype=np.int64)
    tri_mats = np.empty(n, dtype=np.int64)
    me.loop_triangles.foreach_get("loops", tri_loops)
    me.loop_triangles.foreach_get("vertices", tri_verts)
    me.loop_triangles.foreach_get("polygon_index", tri_polys)
    me.loop_triangles.foreach_get("material_index", tri_mats)
    return tri_loops.reshape(-1, 3), tri_verts.reshape(-1, 3), tri_polys, tri_mats


def _uv_per_loop(me, uv_name):
    layer = me.uv_layers.get(uv_name) if uv_name else None
    if layer is None:
        # Never RadBake's own layer: a mesh without UVs gets it as its render layer, and a
        # rebake must read the scene as the first bake did.
        layer = next((l for l in me.uv_layers if l.active_render
                      and l.name != names.UV_LAYER), None)
    if layer is None:
        return None, None
    uv = np.empty(len(me.loops) * 2, dtype=np.float32)
    layer.data.foreach_get("uv", uv)
    return uv.reshape(-1, 2).astype(np.float64), layer.name


def _tangents_per_loop(me, uv_name, mat3, flip):
    """(L,4) world tangents + bitangent sign as Blender's MikkTSpace computes them."""
    me.calc_tangents(uvmap=uv_name)
    t = np.empty(len(me.loops) * 3, dtype=np.float32)
    s = np.empty(len(me.loops), dtype=np.float32)
    me.loops.foreach_get("tangent", t)
    me.loops.foreach_get("bitangent_sign", s)
    t = t.reshape(-1, 3).astype(np.float64) @ mat3.T
    t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-20)
    # A mirroring transform flips the tangent frame's handedness.
    s = s.astype(np.float64) * (-1.0 if flip else 1.0)
    return np.concatenate([t, s[:, None]], axis=1)


def _export_one(item, me, desc):
    """Returns whether the surface had triangles."""
    ob = item.ob
    calc = flag(ob, "calculation_surface", default=False)
    if calc and (item.instance or not item.target):
        return False          # it only measures light: without its own bake it is nothing
    tri_loops, tri_verts, tri_polys, tri_mats = _loop_triangles(me)
    if len(tri_loops) == 0:
        return False
    m = item.matrix
    mat3, offset = m[:3, :3], m[:3, 3]
    flip = np.linalg.det(mat3) < 0.0
    layout_loops, layout_verts = tri_loops, tri_verts
    if flip:
        # Negative scale mirrors the winding; swap corners so the front side stays front.
        tri_loops, tri_verts = tri_loops[:, [0, 2, 1]], tri_verts[:, [0, 2, 1]]
    co = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", co)
    world = co.reshape(-1, 3).astype(np.float64) @ mat3.T + offset
    normal_mat = np.linalg.inv(mat3).T          # normals transform by the inverse transpose
    normals = _corner_normals(me) @ normal_mat.T
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-20)

    props = getattr(ob, "radbake", None)
    density = texel_density.object_density(desc.texel_density,
                                           getattr(props, "texel_density_scale", 1.0),
                                           getattr(props, "texel_density_override", 0.0))
    # The scene's own density reaches the core through its Settings; a mesh carries only an
    # object's own (scale or override), which the planner then reports.
    own_density = density if density != desc.texel_density else 0.0
    rmap = None
    if item.target and _receiver_topology_ok(ob, me, desc):
        rmap = ReceiverMap(object_name=ob.name, loop_count=len(me.loops),
                           tri_loops=layout_loops, tri_polys=tri_polys,
                           tri_corners=_mesh_corners(ob.data, layout_verts),
                           tri_part=np.zeros(len(tri_loops), dtype=np.int64),
                           tri_local=np.zeros(len(tri_loops), dtype=np.int64),
                           flipped=bool(flip), texel_density=density,
                           world_scale=texel_density.axis_scale(mat3))
    if calc:
        if rmap is None:
            return False      # (the topology warning says why it is not baked)
        desc.meshes.append(MeshDesc(name=f"{item.name}/calculation surface", positions=world,
                                    triangles=tri_verts.astype(np.int32), reflectance=(0.0, 0.0, 0.0),
                                    normals=normals[tri_loops], calculation_surface=True,
                                    texels_per_metre=own_density))
        rmap.parts.append(len(desc.meshes) - 1)
        rmap.tri_local[:] = np.arange(len(tri_loops))
        desc.receivers.append(rmap)
        return True
    slots = [s.material for s in item.ob_eval.material_slots]
    for part_no, slot in enumerate(np.unique(tri_mats)):
        sel = np.nonzero(tri_mats == slot)[0]
        mat = slots[slot] if 0 <= slot < len(slots) else None
        info = materials.read_material(mat, desc)
        md = _mesh_part(item.name, me, info, sel, tri_loops, tri_verts, world, normals,
                        mat3, flip)
        md.texels_per_metre = own_density
        if rmap is not None:
            rmap.tri_part[sel] = part_no
            rmap.tri_local[sel] = np.arange(len(sel))
            rmap.parts.append(len(desc.meshes))
        desc.meshes.append(md)
    if rmap is not None:
        desc.receivers.append(rmap)
    return True


def _mesh_corners(mesh, tri_verts):
    """(T,3,3) corners in the original mesh's coordinates (not the object's, not evaluated)."""
    n = len(mesh.vertices)
    if n == 0 or tri_verts.max(initial=-1) >= n:
        return np.zeros(tri_verts.shape + (3,))
    co = np.empty(n * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)[tri_verts]


def _receiver_topology_ok(ob, me, desc):
    """Results go back onto ob.data's loops, so the evaluated loops must be the same ones."""
    if len(me.loops) == len(ob.data.loops) and len(me.polygons) == len(ob.data.polygons):
        return True
    desc.warnings.append(f"{ob.name}: its modifiers change the topology, so it lights and "
                         f"shadows the scene but receives no bake (apply them to bake it)")
    return False


def _mesh_part(label, me, info, sel, tri_loops, tri_verts, world, normals, mat3, flip):
    loops = tri_loops[sel]
    used, inverse = np.unique(tri_verts[sel], return_inverse=True)
    md = MeshDesc(name=f"{label}/{info.name}", positions=world[used],
                  triangles=inverse.reshape(-1, 3).astype(np.int32),
                  reflectance=info.reflectance, emission=info.emission,
                  normals=normals[loops])
    uv_name = info.uv_name()
    if info.albedo_texture is not None or info.normal_map is not None:
        uv, uv_layer = _uv_per_loop(me, uv_name)
        if uv is None:
            info.notes.append("textures ignored: the mesh has no UV map")
        else:
            md.texcoords = uv[loops]
            md.albedo_texture = info.albedo_texture
            if info.normal_map is not None:
                md.tangents = _tangents_per_loop(me, uv_layer, mat3, flip)[loops]
                md.normal_map = info.normal_map
                md.normal_map_strength = info.normal_strength
    return md
