"""Names and markers of everything RadBake creates, so Clear Bake removes exactly that.  bpy-free."""

UV_LAYER = "RadBake"
IMAGE_PREFIX = "RadBake_"
IMAGE_MARKER = "radbake_object"       # custom property on our images: the baked object's name
PAGE_MARKER = "radbake_page_objects"   # on a page shared by several objects: their names, one per line
UV_MAP_MARKER = "radbake_uv_map"      # the UV map the image is laid out on (RadBake's or the user's)
IMAGE_QUANTITY = "radbake_quantity"   # what the image holds (lightmap_quantity.py)
IMAGE_FILE_MARKER = "radbake_file"    # '//radbake/<blend>/<file>' we wrote for it ('' packed)
NODE_PREFIX = "RadBake "              # every node we add to a material is named so
FRAME_LABEL = "RadBake preview (Clear Bake removes it)"
PREV_OUTPUT_KEY = "radbake_previous_output"  # material property: output active before preview
LUX_NODES = ("LuxImage", "LuxAdd", "LuxDivide", "LuxRamp")  # lux_preview.py's, after NODE_PREFIX


def image_name(object_name):
    return IMAGE_PREFIX + object_name
