"""Registration, panel, presets and CLI arguments of the installed add-on (no solve)."""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import expect  # noqa: E402

rb_addon = harness.addon()


def test_registered():
    for idname in ("RADBAKE_OT_bake", "RADBAKE_OT_clear", "RADBAKE_PT_render",
                   "RADBAKE_PT_light"):
        expect(hasattr(bpy.types, idname), f"{idname} not registered")
    expect(hasattr(bpy.types.Scene, "radbake") and hasattr(bpy.types.Light, "radbake"),
           "settings not registered")
    expect(bpy.context.scene.radbake.preset == "balanced", "default preset")


def test_core_status_in_words():
    from radbake import core_loader
    ok, message = core_loader.status()
    expect(isinstance(message, str) and len(message) > 10, "status says why")
    if not ok:
        expect("radbake_core" in message, message)
    else:
        import radbake.radbake_core  # noqa: F401  (the zip ships the module beside the add-on)


def test_presets():
    from radbake import presets
    fast = presets.solver_settings("fast")
    expect(fast["tile_size"] == 16 and fast["time_limit_s"] is None, str(fast))
    custom = presets.solver_settings("custom", tile_size=8, shoot_level=2,
                                     target_convergence=0.5, time_limit_s=3)
    expect(custom == dict(tile_size=8, shoot_level=2, target_convergence=0.5,
                          time_limit_s=3.0), str(custom))
    for bad in (dict(preset="nope"), dict(preset="custom", tile_size=12),
                dict(preset="custom", tile_size=8, shoot_level=5)):
        try:
            presets.solver_settings(**bad)
        except ValueError:
            continue
        raise AssertionError(f"{bad} accepted")


def test_cli_arguments():
    from radbake import cli_args
    a = cli_args.parse(["blender", "-b", "x.blend", "--", "--output", "out",
                        "--preset", "fast"])
    expect(a.output == "out" and a.preset == "fast" and a.blends == [], str(a))
    for bad in (["--", "--preset", "ultra"], ["--", "missing.blend"], ["--", "notes.txt"]):
        try:
            cli_args.parse(bad)
        except cli_args.CliError:
            continue
        raise AssertionError(f"{bad} accepted")
    expect(cli_args.render_path("o/p.png", "/a/cornell_box.blend", True) == "o/p_cornell_box.png",
           "render path")


def test_units_module():
    import math
    from radbake.export import units
    expect(abs(units.point_intensity(4 * math.pi)[0] - 1.0) < 1e-12, "point")
    expect(abs(units.area_exitance(4.0, 1.0)[0] - math.pi) < 1e-12, "area")
    expect(abs(units.emission_exitance(1.0)[0] - math.pi) < 1e-12, "emission")


def test_manifest_and_bl_info():
    import tomllib
    path = os.path.join(os.path.dirname(rb_addon.__file__), "blender_manifest.toml")
    with open(path, "rb") as f:
        manifest = tomllib.load(f)
    expect(manifest["id"] == "radbake" and manifest["type"] == "add-on", str(manifest))
    expect(tuple(int(x) for x in manifest["version"].split(".")) == rb_addon.bl_info["version"],
           "manifest and bl_info versions differ")
    # Blender 4.2+'s `extension validate` (blender_ext.py, strict): terse texts are stripped,
    # at most 64 characters and end alphanumeric (or with a closing bracket); the 0.1.0
    # tagline (67) and files reason (73) failed it while this test only compared ids.
    terse = {"tagline": manifest["tagline"]}
    terse.update({f"permissions.{k}": v for k, v in manifest.get("permissions", {}).items()})
    for key, text in terse.items():
        expect(text == text.strip() and 0 < len(text) <= 64, f"{key}: {len(text)} characters")
        expect(text[-1].isalnum() or text[-1] in ")]}", f"{key} ends with punctuation: {text!r}")
    addon_tags = {"3D View", "Add Curve", "Add Mesh", "Animation", "Bake", "Camera", "Compositing",
                  "Development", "Game Engine", "Geometry Nodes", "Grease Pencil", "Import-Export",
                  "Lighting", "Material", "Modeling", "Mesh", "Node", "Object", "Paint", "Physics",
                  "Pipeline", "Render", "Rigging", "Scene", "Sculpt", "Sequencer", "System",
                  "Text Editor", "Tracking", "User Interface", "UV"}
    expect(set(manifest["tags"]) <= addon_tags, f"unknown tags {set(manifest['tags']) - addon_tags}")


harness.run(globals())
