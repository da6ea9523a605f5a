"""Names and markers of everything RadBake creates, so Clear Bake removes exactly that.  bpy-free."""

UV_LAYER = "RadBake"
IMAGE_PREFIX = "RadBake_"
IMAGE_MARKER = "radbake_object"       # custom property on our images: the baked object's name
IMAGE_FILE_MARKER = "radbake_file"    # absolute path of the EXR we wrote for it
IMAGE_DIR = "radbake"                 # //radbake/ next to the .blend
NODE_PREFIX = "RadBake "              # every node we add to a material is named so
FRAME_LABEL = "RadBake preview (Clear Bake removes it)"
PREV_OUTPUT_KEY = "radbake_previous_output"  # material property: output active before preview


def image_name(object_name):
    return IMAGE_PREFIX + object_name


def image_file_name(object_name):
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in object_name)
    return f"{IMAGE_PREFIX}{safe}.exr"
