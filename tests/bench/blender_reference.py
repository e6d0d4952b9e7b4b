"""Renders a draw list that `drape still --save-draw-list DIR` wrote with Blender's Cycles,
as a reference picture to set beside drape's (docs/rendering.md, "Side by side"). Not a
dependency of drape: run by tests/bench/blender_reference.sh where Debian's `blender` is
installed.

    blender -b --factory-startup -P tests/bench/blender_reference.py -- DIR OUT.png [SAMPLES]

The same meshes, camera, lights and albedos: drape's y-up metres become Blender's z-up
(x, -z, y); a directional light of colour c (which gives albedo x c x n.l in drape) is a
sun of irradiance pi c; the environment image (`environment.hdr`, turned and scaled as drape
has it) plus the constant ambient light is the world (without an image, the harmonics'
mean), the background colour for camera rays only; materials are Principled BSDFs with drape's
albedo (front and back) and, for the cloth model, its roughness, specular (F0) and sheen,
for Blinn-Phong a roughness from the exponent and the dielectric F0 of 0.04; lights that cast no shadow in drape cast none here; the
view transform is Standard (sRGB), or Filmic where drape uses its filmic curve (not the
same curve). Prints the render time.
"""
import json
import math
import os
import sys
import time

import bpy
from mathutils import Vector


def conv(v):
    return Vector((v[0], -v[2], v[1]))


def main(folder, out, samples):
    with open(os.path.join(folder, "scene.json")) as f:
        s = json.load(f)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.render.threads_mode = "FIXED"
    scene.render.threads = os.cpu_count() or 2
    scene.render.resolution_x = s["width_px"]
    scene.render.resolution_y = s["height_px"]
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.view_settings.view_transform = "Filmic" if s["filmic"] else "Standard"
    scene.view_settings.exposure = s["exposure_ev"]

    # the world: ambient light for shading, the background colour for camera rays
    world = bpy.data.worlds.new("drape")
    scene.world = world
    world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    nodes.clear()
    ambient, backdrop = nodes.new("ShaderNodeBackground"), nodes.new("ShaderNodeBackground")
    backdrop.inputs["Color"].default_value = (*s["background_linear"], 1)
    lighting = ambient.outputs[0]
    env = s.get("environment")
    if env:
        # the environment image itself, turned as drape turns it: drape's pixel column u
        # lights azimuth p = 2 pi (u - 0.5) + rotation from +z towards +x (Blender's -y
        # towards +x); Cycles' u = 0.5 - atan2(y, x) / 2 pi, so the lookup direction is the
        # world direction mirrored in y, then turned by the rotation less 90 degrees
        # (checked: a bright patch at drape's +x lights a sphere's +x side)
        ambient.inputs["Color"].default_value = (*s["ambient_linear"], 1)
        coords, mapping = nodes.new("ShaderNodeTexCoord"), nodes.new("ShaderNodeMapping")
        mapping.vector_type = "POINT"
        mapping.inputs["Scale"].default_value = (1, -1, 1)
        mapping.inputs["Rotation"].default_value = (0, 0, math.radians(env["rotation_deg"] - 90))
        image = nodes.new("ShaderNodeTexEnvironment")
        image.image = bpy.data.images.load(os.path.join(folder, env["file"]))
        light = nodes.new("ShaderNodeBackground")
        light.inputs["Strength"].default_value = env["intensity"]
        links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
        links.new(mapping.outputs["Vector"], image.inputs["Vector"])
        links.new(image.outputs["Color"], light.inputs["Color"])
        both = nodes.new("ShaderNodeAddShader")
        links.new(ambient.outputs[0], both.inputs[0])
        links.new(light.outputs[0], both.inputs[1])
        lighting = both.outputs[0]
    else:
        # no image: the harmonics' mean (their constant term) with the ambient light, uniform
        mean = [a + 0.282095 * c for a, c in zip(s["ambient_linear"], s["environment_sh"][0])]
        ambient.inputs["Color"].default_value = (*mean, 1)
    path, mix, output = nodes.new("ShaderNodeLightPath"), nodes.new("ShaderNodeMixShader"), nodes.new("ShaderNodeOutputWorld")
    links.new(path.outputs["Is Camera Ray"], mix.inputs[0])
    links.new(lighting, mix.inputs[1])
    links.new(backdrop.outputs[0], mix.inputs[2])
    links.new(mix.outputs[0], output.inputs["Surface"])

    # materials: front and back albedo by the face's side
    materials = []
    for i, m in enumerate(s["materials"]):
        mat = bpy.data.materials.new("m%d" % i)
        mat.use_nodes = True
        nt = mat.node_tree
        bsdf = nt.nodes["Principled BSDF"]
        geometry, colour = nt.nodes.new("ShaderNodeNewGeometry"), nt.nodes.new("ShaderNodeMixRGB")
        colour.inputs[1].default_value = (*m["front_linear"], 1)
        colour.inputs[2].default_value = (*m["back_linear"], 1)
        nt.links.new(geometry.outputs["Backfacing"], colour.inputs[0])
        nt.links.new(colour.outputs[0], bsdf.inputs["Base Color"])
        if m["shading"] == "cloth":
            bsdf.inputs["Roughness"].default_value = m["roughness"]
            bsdf.inputs["Specular"].default_value = min(1.0, m["specular"] / 0.08)  # F0 = 0.08 x specular
            bsdf.inputs["Sheen"].default_value = m["sheen"]
            bsdf.inputs["Sheen Tint"].default_value = 1.0
        else:
            # a Blinn-Phong exponent s is a Beckmann width sqrt(2 / (s + 2)) = roughness^2;
            # its unnormalised weight has no Fresnel counterpart: the dielectric default F0 0.04
            # (none where drape draws no highlight: the floor)
            bsdf.inputs["Roughness"].default_value = (2.0 / (m["shininess"] + 2.0)) ** 0.25
            bsdf.inputs["Specular"].default_value = 0.5 if m["specular"] > 0 else 0.0
        if m["unlit"]:
            nt.links.new(colour.outputs[0], bsdf.inputs["Emission"])
        materials.append(mat)

    for mesh in s["meshes"]:
        bpy.ops.wm.obj_import(filepath=os.path.join(folder, mesh["file"]), forward_axis="NEGATIVE_Z", up_axis="Y")
        obj = bpy.context.selected_objects[0]
        obj.data.materials.clear()
        obj.data.materials.append(materials[mesh["material"]])
        for poly in obj.data.polygons:
            poly.use_smooth = True
        obj.visible_shadow = mesh["casts_shadow"]
        if mesh["subdivision_levels"] > 0:
            sub = obj.modifiers.new("subdivision", "SUBSURF")  # Catmull-Clark, not Loop
            sub.levels = sub.render_levels = mesh["subdivision_levels"]

    for i, l in enumerate(s["lights"]):
        light = bpy.data.lights.new("l%d" % i, "SUN")
        c = l["color_linear"]
        peak = max(c) if max(c) > 0 else 1.0
        light.color = (c[0] / peak, c[1] / peak, c[2] / peak)
        light.energy = math.pi * peak
        light.angle = math.radians(max(l["angular_diameter_deg"], 0.25))
        light.cycles.cast_shadow = l["casts_shadow"]
        obj = bpy.data.objects.new("l%d" % i, light)
        scene.collection.objects.link(obj)
        obj.rotation_euler = conv(l["direction"]).to_track_quat("-Z", "Y").to_euler()

    cam = s["camera"]
    data = bpy.data.cameras.new("camera")
    data.sensor_fit = "VERTICAL"
    if cam["orthographic"]:
        data.type = "ORTHO"
        data.ortho_scale = 2 * cam["ortho_half_height_m"] * max(1.0, s["width_px"] / s["height_px"])
    else:
        data.angle_y = math.radians(cam["fov_y_deg"])
    camera = bpy.data.objects.new("camera", data)
    scene.collection.objects.link(camera)
    camera.location = conv(cam["position_m"])
    forward = conv(cam["target_m"]) - conv(cam["position_m"])
    camera.rotation_euler = forward.to_track_quat("-Z", "Y").to_euler()
    scene.camera = camera

    scene.render.filepath = out
    start = time.time()
    bpy.ops.render.render(write_still=True)
    print("blender_reference: %s rendered in %.2f s (%d samples, %d threads)" %
          (out, time.time() - start, samples, scene.render.threads))


if __name__ == "__main__":
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(args) < 2:
        sys.exit("usage: blender -b --factory-startup -P blender_reference.py -- DIR OUT.png [SAMPLES]")
    main(args[0], os.path.abspath(args[1]), int(args[2]) if len(args) > 2 else 64)
