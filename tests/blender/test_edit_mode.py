"""A bake started while an object is in Edit Mode (issue 13's user, tabbing in and out):
the edits are what is baked, the lightmap's UV layer survives the end of Edit Mode, and the
object is put back into Edit Mode. Before, the export read the mesh as last saved (an edit
that added faces made it "changed during the bake") and writing the UV layer into a mesh in
Edit Mode failed half-way ("Array length mismatch"), leaving some objects written."""
import os
import sys

import bmesh
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()


def test_bake_in_edit_mode_bakes_the_edits_and_keeps_edit_mode():
    harness.floor_box_ball(ball_segments=12)
    s = harness.hard_lamp_and_save(300.0, (0.0, 0.0, 2.0), "edit_mode.blend")
    for layout in ('CHARTS', 'SMART_UV'):
        s.lightmap_layout = layout
        ball = bpy.data.objects["ball"]
        harness.select_only(ball)
        bpy.context.view_layer.objects.active = ball
        bpy.ops.object.mode_set(mode='EDIT')
        bm = bmesh.from_edit_mesh(ball.data)            # an edit not yet in the mesh: more faces
        bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=1, use_grid_fill=True)
        bmesh.update_edit_mesh(ball.data)
        faces = len(bm.faces)
        expect(bpy.ops.radbake.bake() == {'FINISHED'}, f"{layout}: bake finished")
        report = s.last_report
        expect(ball.mode == 'EDIT', f"{layout}: the ball is back in Edit Mode")
        bpy.ops.object.mode_set(mode='OBJECT')
        expect(len(ball.data.polygons) == faces, f"{layout}: the edit is kept ({len(ball.data.polygons)} faces)")
        expect("changed or removed" not in report and "topology" not in report, f"{layout}: {report}")
        expect("RadBake" in ball.data.uv_layers, f"{layout}: the UV layer survives the end of Edit Mode")
        uv = probe.loop_uvs(ball)
        values = probe.polygon_values(ball)
        lit = float(np.mean(probe.luminance(values)))
        print(f"EDITMODE {layout}: {faces} faces baked, UVs in [{uv.min():.3f}, {uv.max():.3f}], mean {lit:.3g} W/m²")
        expect(len(uv) == len(ball.data.loops) and 0.0 <= uv.min() and uv.max() <= 1.0 and np.ptp(uv) > 0.1,
               f"{layout}: the new faces have lightmap UVs")
        expect(lit > 0.0, f"{layout}: the edited ball reads light")


if __name__ == "__main__":
    harness.run(globals())
