"""Installs and enables an add-on zip exactly as a user would (Preferences ▸ Add-ons ▸ Install).

blender -b --factory-startup --python install_addon.py -- ZIP
Run with BLENDER_USER_SCRIPTS / BLENDER_USER_CONFIG pointing at temporary folders; saves
the preferences there so later `blender -b` runs start with the add-on enabled.
"""
import sys

import bpy

zip_path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
bpy.ops.preferences.addon_enable(module="radbake")
bpy.ops.wm.save_userpref()
import radbake  # noqa: E402
print(f"install_addon: radbake enabled from {radbake.__file__}")
