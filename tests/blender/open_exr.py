# Opens an OpenEXR file in Blender's compositor and reads every pass through it:
#
#   blender -b --factory-startup --python open_exr.py -- FILE.exr OUT_DIR [LAYER ...]
#
# prints "type TYPE" (MULTILAYER for nytr's files); then, for the default layer and every LAYER
# named (Blender's layers are the channel-name prefixes before the pass: "light" of light.key.R),
# "missing LAYER" if Blender has no such layer, else for each pass of the compositor's Image node
# "pass LAYER/PASS MEAN" with the mean of its pixels, composited into OUT_DIR (so the pixels are
# really read); then "ok". Blender itself prints "multilayer read: ..." for channels it drops.
# tests/blender/blender_exr_test.sh checks what this prints.
import os
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
path, out_dir, layers = args[0], args[1], args[2:]
scene = bpy.context.scene
scene.use_nodes = True
tree = scene.node_tree
for n in list(tree.nodes):
    tree.nodes.remove(n)
image = bpy.data.images.load(path)
node = tree.nodes.new("CompositorNodeImage")
node.image = image
composite = tree.nodes.new("CompositorNodeComposite")
composite.use_alpha = False
scene.render.resolution_x, scene.render.resolution_y = image.size[0], image.size[1]
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.image_settings.color_management = "OVERRIDE"
scene.view_settings.view_transform = "Raw" if "Raw" in [i.identifier for i in scene.view_settings.bl_rna.properties["view_transform"].enum_items] else "Standard"
scene.render.engine = "BLENDER_WORKBENCH"  # the quickest: the 3D scene itself is not what is looked at
scene.render.use_compositing = True
scene.render.use_sequencer = False
print("type", image.type)


def read_passes(layer):
    for i, out in enumerate(node.outputs):
        if not out.enabled:
            continue
        for link in list(tree.links):
            tree.links.remove(link)
        tree.links.new(out, composite.inputs[0])
        target = os.path.join(out_dir, "pass%d.exr" % i)
        scene.render.filepath = target
        bpy.ops.render.render(write_still=True, use_viewport=False)
        result = bpy.data.images.load(target, check_existing=False)
        px = list(result.pixels)
        mean = sum(px[0::4]) / max(1, len(px) // 4)
        print("pass %s/%s %.6g" % (layer, out.name, mean))
        bpy.data.images.remove(result)


read_passes("-")
for layer in layers:
    try:
        node.layer = layer
    except TypeError:
        print("missing", layer)
        continue
    read_passes(layer)
print("ok")
