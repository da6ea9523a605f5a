"""What the exporter hands to the solver: plain numpy arrays and light records.  bpy-free.

Keeping the Blender side (meshes.py, materials.py, lights.py) apart from the radbake_core
side (to_core) lets tests build a SceneDesc from plain Python and lets the Blender side be
read without knowing the native API.
"""
import math
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np


@dataclass
class MeshDesc:
    """One radbake_core mesh: one object's triangles that share one material."""
    name: str
    positions: np.ndarray                  # (V,3) float64, world metres
    triangles: np.ndarray                  # (T,3) int32
    reflectance: Tuple[float, float, float] = (0.5, 0.5, 0.5)
    emission: Optional[Tuple[float, float, float]] = None   # Lambertian exitance W/m²
    normals: Optional[np.ndarray] = None   # (T,3,3) per-corner normals
    texcoords: Optional[np.ndarray] = None  # (T,3,2) UVs for the textures below
    albedo_texture: Optional[np.ndarray] = None  # (H,W,3) linear, row 0 = bottom
    tangents: Optional[np.ndarray] = None  # (T,3,4) MikkTSpace tangent + bitangent sign
    normal_map: Optional[np.ndarray] = None  # (H,W,3) in [0,1], OpenGL convention
    normal_map_strength: float = 1.0
    tile_size: int = 0                     # 0: the Settings' tile (see radbake_core add_mesh)
    texels_per_metre: float = 0.0          # this object's texel density (0: the Settings')
    # A spot's sphere lamp: (axis, spot_size, spot_blend, cosine falloff) masks its emission
    spot: Optional[Tuple[Tuple[float, float, float], float, float, bool]] = None
    spread: float = math.pi                # an area lamp's Spread, radians (pi: Lambertian)
    calculation_surface: bool = False      # receives light only (radbake_core add_mesh)


@dataclass
class LightDesc:
    """A lamp the core models directly (area lamps become emissive MeshDescs instead)."""
    kind: str                              # "point", "spot", "sun", "luminaire"
    name: str
    position: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    direction: Tuple[float, float, float] = (0.0, 0.0, -1.0)   # spot axis / sun travel
    value: Tuple[float, float, float] = (0.0, 0.0, 0.0)      # W/sr (point, spot), W/m² (sun)
    spot_size: float = 0.0                 # full cone angle, radians
    spot_blend: float = 0.0
    spot_cosine: bool = True               # Cycles <= 3.6: spot also scaled by cos to its axis
    photometry_path: str = ""              # luminaire: .ldt / .ies file
    orientation: Optional[np.ndarray] = None  # 3x3, columns nadir, C0, C90
    scale: float = 1.0
    color: Tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass
class ReceiverMap:
    """How one Blender object's loop triangles map to core meshes, for the importer."""
    object_name: str
    loop_count: int
    tri_loops: np.ndarray                  # (T,3) loop index of each corner (mesh order)
    tri_polys: np.ndarray                  # (T,) polygon index of each triangle
    # (T,3,3) the corners in the *mesh's own* coordinates and loop order: the lightmap's
    # chart layout is made from these alone, so every object that uses one mesh (linked
    # duplicates, mirrored or not) gets the same charts through the one shared UV layer.
    tri_corners: np.ndarray
    tri_part: np.ndarray                   # (T,) index into parts
    tri_local: np.ndarray                  # (T,) triangle index inside its part
    parts: List[int] = field(default_factory=list)   # MeshDesc indices of this object
    # The exported triangles have corners 1 and 2 swapped (mirroring transform): a chart
    # barycentric (u, v) is (v, u) on the core's triangle.
    flipped: bool = False
    # Texel density (issue 13): texels per metre on this object (0: fixed charts), and the
    # object's largest axis scale (metres per unit of tri_corners).
    texel_density: float = 0.0
    world_scale: float = 1.0


@dataclass
class SceneDesc:
    meshes: List[MeshDesc] = field(default_factory=list)
    lights: List[LightDesc] = field(default_factory=list)
    receivers: List[ReceiverMap] = field(default_factory=list)
    warnings: List[str] = field(default_factory=list)
    defaulted_materials: List[str] = field(default_factory=list)
    lamp_count: int = 0      # the user's lamp objects exported (area lamps become meshes)
    lamp_notes: List[str] = field(default_factory=list)   # how lamps were modelled, for the report
    sky: Optional[Tuple[float, float, float]] = None     # the world's radiance, W/m²/sr
    # In the light transport without a lightmap: instances (collection, geometry-nodes,
    # particle), and the names of objects that are not bake targets.
    instance_count: int = 0
    transport_only: List[str] = field(default_factory=list)
    texel_density: float = 0.0   # the scene's texels per metre (0: fixed tiles and charts)

    def triangle_count(self):
        return sum(len(m.triangles) for m in self.meshes)

    def has_emitters(self):
        return bool(self.lights) or self.sky is not None or any(m.emission is not None and max(m.emission) > 0.0
                                        for m in self.meshes)


def to_core(rb, desc):
    """Build a radbake_core.Scene; returns (scene, mesh ids in desc.meshes order).

    Photometric files are loaded here, so a bad file raises rb.PhotometryError before any
    solver exists and before the Blender scene is touched.
    """
    scene = rb.Scene()
    mids = [_add_mesh(scene, m) for m in desc.meshes]
    for light in desc.lights:
        _add_light(rb, scene, light)
    if desc.sky is not None:
        from .world import SKY_DIRECTIONS
        scene.set_sky(tuple(desc.sky), directions=SKY_DIRECTIONS)
    return scene, mids


def _add_mesh(scene, m):
    kwargs = dict(reflectance=np.asarray(m.reflectance, dtype=np.float64), name=m.name)
    if m.emission is not None:
        kwargs["emission"] = np.asarray(m.emission, dtype=np.float64)
    if m.normals is not None:
        kwargs["normals"] = m.normals
    if m.texcoords is not None and (m.albedo_texture is not None or m.normal_map is not None):
        kwargs["texcoords"] = m.texcoords
        if m.albedo_texture is not None:
            kwargs["albedo_texture"] = m.albedo_texture
        if m.normal_map is not None and m.tangents is not None:
            kwargs["tangents"] = m.tangents
            kwargs["normal_map"] = m.normal_map
            kwargs["normal_map_strength"] = float(m.normal_map_strength)
    if m.tile_size:
        kwargs["tile_size"] = int(m.tile_size)
    elif m.texels_per_metre > 0.0:
        kwargs["texels_per_metre"] = float(m.texels_per_metre)
    if m.calculation_surface:
        kwargs["calculation_surface"] = True
    if m.spread < math.pi:
        kwargs["spread"] = float(m.spread)
    if m.spot is not None:
        axis, size, blend, cosine = m.spot
        kwargs.update(spot_axis=np.asarray(axis, dtype=np.float64), spot_size=float(size),
                      spot_blend=float(blend), spot_cosine_falloff=bool(cosine))
    return scene.add_mesh(m.positions, m.triangles, **kwargs)


def _add_light(rb, scene, light):
    if light.kind == "point":
        scene.add_point_light(light.position, np.asarray(light.value), name=light.name)
    elif light.kind == "spot":
        scene.add_spot_light(light.position, light.direction, np.asarray(light.value),
                             light.spot_size, light.spot_blend, name=light.name,
                             cosine_falloff=light.spot_cosine)
    elif light.kind == "sun":
        scene.add_directional_light(light.direction, np.asarray(light.value), name=light.name)
    elif light.kind == "luminaire":
        phot = rb.load_photometry(light.photometry_path)
        scene.add_luminaire(light.position, phot, orientation=light.orientation,
                            scale=light.scale, color=light.color, name=light.name)
    else:
        raise ValueError(f"light {light.name!r}: unknown kind {light.kind!r}")


class ExportError(Exception):
    """The scene cannot be exported as it is (the message says what to change)."""
