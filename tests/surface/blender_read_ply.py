# Run by Blender: blender -b --factory-startup --python blender_read_ply.py -- FILE.ply...
# Imports each PLY with Blender's own importer and prints one line per file:
#   SDS_BLENDER {"file": ..., "vertices": V, "faces": F, "edges": E, "colours": bool, "manifold": bool}
import json
import sys

import bmesh
import bpy

files = sys.argv[sys.argv.index("--") + 1:]
for path in files:
    bpy.ops.object.select_all(action="SELECT")
    bpy.ops.object.delete()
    bpy.ops.import_mesh.ply(filepath=path)
    obj = bpy.context.selected_objects[0]
    mesh = obj.data
    bm = bmesh.new()
    bm.from_mesh(mesh)
    manifold = all(e.is_manifold for e in bm.edges)
    bm.free()
    colours = len(mesh.vertex_colors) > 0 or len(getattr(mesh, "color_attributes", [])) > 0
    print("SDS_BLENDER " + json.dumps({"file": path, "vertices": len(mesh.vertices), "faces": len(mesh.polygons),
                                       "edges": len(mesh.edges), "colours": colours, "manifold": manifold}))
    sys.stdout.flush()
