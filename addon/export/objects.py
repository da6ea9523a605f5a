"""Which objects a bake reads, decided in one place (issue 11).

Two roles.  The *light transport* (what casts shadows and bounces light, and every lamp)
follows what Cycles renders; the *bake targets* (what receives a lightmap) are the scene's
object choice (All Visible / Selected / Collection) among the visible mesh objects of the
transport.  Per object, radbake.bake_target=False keeps an object out of the targets and
radbake.light_transport=False makes RadBake ignore it like hide_render.

What the viewport depsgraph (the only one Python can get; Debian's Blender 3.4, `blender -b`)
holds, and what Cycles renders (checked by rendering), which this module reconciles:
- object_instances yields visible objects, hide_render ones too, and the members of
  collection instances (is_instance True, parent = the top-level instancer, matrix_world
  with the collection's instance_offset applied; a nested instancer appears as an EMPTY).
  It yields collection members with hide_render set or in a hide_render child collection,
  which Cycles does not render, and it yields geometry-nodes instances (is_instance True,
  original = parent = the host); Cycles renders those even when their source object has
  hide_render set.  A curve's or text's surface comes as a MESH instance of the curve.
- It does not yield eye-hidden (hide_get) or monitor-hidden (hide_viewport) objects,
  objects in a monitor-hidden collection, nor the instances of a hidden instancer; Cycles
  renders all of these, so a second pass adds them.  Eye-hidden objects are still evaluated
  (evaluated_get has their modifiers); monitor-hidden ones are not in the depsgraph at all
  (evaluated_get returns the original, whose matrix_world is stale).
- Touching material_slots on an evaluated EMPTY instance crashes Blender 3.4, so only mesh
  and lamp records are read.

Still not as Cycles renders: monitor-hidden members of a *visible* collection instance (the
depsgraph drops them), geometry-nodes and particle instances of a hidden host, the modifiers
(and constraints, drivers, bone parents) of monitor-hidden objects, and everything evaluated
with viewport settings instead of render ones (subdivision levels, modifier and particle
display switches).  Ray visibility (visible_shadow ...) and holdout are not read.
"""
from dataclasses import dataclass

import numpy as np

# Object types whose surface Cycles renders; a hidden one (second pass) is read with to_mesh.
GEOMETRY = {'MESH', 'CURVE', 'SURFACE', 'FONT', 'META'}
MAX_NESTING = 8          # collection instances inside collection instances, as Blender's limit


@dataclass
class Item:
    """One thing in the light transport: a mesh surface or a lamp."""
    ob: object           # the original object (names, lamp data, the target's own mesh)
    ob_eval: object      # what to_mesh()/material_slots read; valid only until the next item
    matrix: np.ndarray   # (4,4) world transform
    name: str            # label for the core mesh: the object's name, "instancer>object"
    target: bool = False
    instance: bool = False


def transport(context, settings, desc):
    """Yield an Item for everything in the light transport (settings None: no targets).

    Consume each item before taking the next: instance objects are temporary.  Warnings
    (a chosen object RadBake ignores, a hidden one read without its modifiers) go to desc.
    """
    dg = context.evaluated_depsgraph_get()
    rule = _Rule(context.view_layer)
    chosen = _chosen(context, settings, desc)
    seen = set()
    for inst in dg.object_instances:
        if inst.is_instance:
            item = _instance_item(inst, rule)
        else:
            seen.add(inst.object.original.as_pointer())
            item = _object_item(inst.object.original, inst.object, dg, rule, chosen, desc)
        if item is not None:
            yield item
    # What the viewport depsgraph left out but a render includes: hidden in the viewport.
    for ob in context.view_layer.objects:
        if ob.as_pointer() in seen or not rule.renders(ob):
            continue
        ob_eval = ob.evaluated_get(dg)
        item = _object_item(ob, ob_eval, dg, rule, chosen, desc, hidden=True)
        if item is not None:
            yield item
        if ob.instance_type == 'COLLECTION' and ob.instance_collection is not None:
            yield from _expand(ob.instance_collection, _matrix(ob, ob_eval, dg), ob.name,
                               dg, 0)


def lamps(context):
    """The lamps in the light transport (originals with their world matrices)."""
    return [i for i in transport(context, None, None) if i.ob.type == 'LIGHT']


def flag(ob, name, default=True):
    """An object's RadBake setting (Object ▸ RadBake), `default` where it has none."""
    props = getattr(ob, "radbake", None)
    return bool(getattr(props, name, default)) if props is not None else default


class _Rule:
    """Cycles' render visibility for one view layer (object flags, collection flags)."""

    def __init__(self, view_layer):
        self.in_render = set()
        self._members = {}
        self._walk(view_layer.layer_collection)

    def _walk(self, lc):
        # An excluded layer collection or a hide_render collection drops its whole subtree.
        if lc.exclude or lc.collection.hide_render:
            return
        self.in_render.update(o.as_pointer() for o in lc.collection.objects)
        for child in lc.children:
            self._walk(child)

    def renders(self, ob):
        return (not ob.hide_render and flag(ob, "light_transport")
                and ob.as_pointer() in self.in_render)

    def instanced(self, collection):
        """Objects an instance of the collection renders (nested instances included)."""
        key = collection.as_pointer()
        if key not in self._members:
            members = _members(collection)
            found = self._members[key] = {o.as_pointer() for o in members}
            # (entered before recursing, so a collection that instances itself stops)
            for o in members:
                if _instances_collection(o):
                    found |= self.instanced(o.instance_collection)
        return self._members[key]


def _members(collection):
    """Objects of a collection an instance of it renders: hide_render (the object's or a
    child collection's) and light_transport off leave them out, as Cycles does."""
    out = {}
    stack = [collection]
    while stack:
        c = stack.pop()
        for ob in c.objects:
            if not ob.hide_render and flag(ob, "light_transport"):
                out[ob.as_pointer()] = ob
        stack.extend(ch for ch in c.children if not ch.hide_render)
    return list(out.values())


def _instances_collection(ob):
    return ob.instance_type == 'COLLECTION' and ob.instance_collection is not None


def _chosen(context, settings, desc):
    """Pointers of the objects the scene's object choice names as bake targets."""
    if settings is None:
        return set()
    layer = context.view_layer.objects
    if settings.selection == 'SELECTED':
        obs = [o for o in layer if o.select_get()]
    elif settings.selection == 'COLLECTION' and settings.collection is not None:
        obs = list(settings.collection.all_objects)
    else:
        obs = list(layer)
    out = set()
    for ob in obs:
        if ob.type != 'MESH' or not ob.visible_get() or not flag(ob, "bake_target"):
            continue
        if not flag(ob, "light_transport"):
            desc.warnings.append(f"{ob.name}: 'Casts Shadows and Bounces Light' is off, so "
                                 f"RadBake ignores it and does not bake it")
            continue
        out.add(ob.as_pointer())
    return out


def _object_item(ob, ob_eval, dg, rule, chosen, desc, hidden=False):
    """A scene object (not an instance); None when it is not a surface or lamp that renders."""
    if not rule.renders(ob):
        return None
    if ob.type == 'LIGHT':
        return Item(ob, ob_eval, _matrix(ob, ob_eval, dg), ob.name)
    # A visible curve's surface comes as an instance record of it; a hidden one has none.
    if ob.type != 'MESH' and not (hidden and ob.type in GEOMETRY):
        return None
    if ob.is_instancer and not ob.show_instancer_for_render:
        return None          # a particle/vertex instancer Cycles shows only as its instances
    if hidden and not ob_eval.is_evaluated and len(ob.modifiers) and desc is not None:
        desc.warnings.append(f"{ob.name}: hidden in the viewport (monitor icon), so it casts "
                             f"shadows without its modifiers")
    return Item(ob, ob_eval, _matrix(ob, ob_eval, dg), ob.name,
                target=ob.type == 'MESH' and ob.as_pointer() in chosen)


def _instance_item(inst, rule):
    """An instance record: casts shadows and bounces light, never a target."""
    ob_eval = inst.object
    if ob_eval.type not in ('MESH', 'LIGHT') or inst.parent is None:
        return None          # EMPTYs (nested instancers) and CURVE records carry no surface
    parent, ob = inst.parent.original, ob_eval.original
    if not rule.renders(parent):
        return None
    if _instances_collection(parent) and ob.as_pointer() not in rule.instanced(
            parent.instance_collection):
        return None          # hide_render inside the instanced collection: Cycles skips it
    own_surface = ob == parent and parent.type != 'MESH'     # a curve's or text's mesh
    name = ob.name if own_surface else f"{parent.name}>{ob.name}"
    return Item(ob, ob_eval, np.array(inst.matrix_world, dtype=np.float64), name,
                instance=ob.type != 'LIGHT' and not own_surface)


def _expand(collection, matrix, label, dg, depth):
    """What an instance of the collection renders, for an instancer the viewport depsgraph
    left out (hidden).  Members are read as they are evaluated (or, outside the depsgraph,
    without modifiers); geometry-nodes and particle instances inside are lost."""
    if depth >= MAX_NESTING:
        return
    offset = np.eye(4)
    offset[:3, 3] = -np.asarray(collection.instance_offset, dtype=np.float64)
    base = matrix @ offset
    for ob in _members(collection):
        ob_eval = ob.evaluated_get(dg)
        m = base @ _matrix(ob, ob_eval, dg)
        if ob.type == 'LIGHT' or ob.type in GEOMETRY:
            yield Item(ob, ob_eval, m, f"{label}>{ob.name}", instance=ob.type != 'LIGHT')
        if _instances_collection(ob):
            yield from _expand(ob.instance_collection, m, f"{label}>{ob.name}", dg, depth + 1)


def _matrix(ob, ob_eval, dg):
    """World matrix: the evaluated one, or for an object outside the depsgraph (whose stored
    matrix_world is stale) its own transform over its parent's (constraints, drivers and
    bone/vertex parents are lost there)."""
    if ob_eval.is_evaluated:
        return np.array(ob_eval.matrix_world, dtype=np.float64)
    m = np.array(ob.matrix_basis, dtype=np.float64)
    if ob.parent is not None:
        parent = _matrix(ob.parent, ob.parent.evaluated_get(dg), dg)
        m = parent @ np.array(ob.matrix_parent_inverse, dtype=np.float64) @ m
    return m
