"""URP's SSAO in the compositor (the ssao recipe's default methods) measured on a scene that is not its demo: a
box on a floor with a step on top, lit by a grey sky and a sun. The crease where the box meets the floor must
darken, the open floor not, both engines must agree (the same passes, the same group), and no band may darken
along the frame's edges, whatever the camera.
"""

import math

import bpy
import numpy as np
import pytest

import helpers

SIZE = (96, 64)
BOX = (0.0, 0.0, 1.6, 1.2, 0.8)  # centre x, y, size x, y, height


def box_on_a_floor(scene, ortho=False):
    """A 1.6 x 1.2 x 0.8 box on a 12 m floor, a 0.8 x 0.6 x 0.4 step on it, a grey sky and a low sun."""
    helpers.black_world(scene)
    world = scene.world.node_tree.nodes["Background"]
    world.inputs["Color"].default_value = (0.5, 0.5, 0.5, 1.0)
    world.inputs["Strength"].default_value = 1.0  # ambient light for the occlusion to take away
    helpers.mesh_object(scene, "Floor", "plane", size=12, color=(0.6, 0.6, 0.6))
    x, y, sx, sy, h = BOX
    box = helpers.mesh_object(scene, "Box", "cube", location=(x, y, h / 2), size=1.0, color=(0.7, 0.7, 0.7))
    box.scale = (sx, sy, h)
    step = helpers.mesh_object(scene, "Step", "cube", location=(x, y, h + 0.2), size=1.0, color=(0.7, 0.7, 0.7))
    step.scale = (sx / 2, sy / 2, 0.4)
    helpers.sun(scene, (math.radians(50), 0, math.radians(140)), strength=2.0)
    if ortho:
        cam = helpers.ortho_camera(scene, (3.4, -4.6, 3.6), (math.radians(60), 0, math.radians(36)), 5.0)
    else:
        cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
        cam.location = (3.4, -4.6, 3.6)
        cam.rotation_euler = (math.radians(60), 0, math.radians(36))
        scene.collection.objects.link(cam)
        scene.camera = cam
    helpers.setup(scene, *SIZE)
    scene.render.film_transparent = False
    layer = scene.view_layers[0]
    layer.use_pass_z = layer.use_pass_normal = layer.use_pass_position = True
    return cam


def regions(layers):
    """Floor pixels in a band along the box's base outside it (the crease), and open floor far from it."""
    pos, normal = layers["Position"], layers["Normal"]
    floor = (normal[..., 2] > 0.99) & (np.abs(pos[..., 2]) < 0.01)
    x, y, sx, sy, _ = BOX
    outside = np.maximum(np.abs(pos[..., 0] - x) - sx / 2, np.abs(pos[..., 1] - y) - sy / 2)
    return floor & (outside > 0.0) & (outside < 0.12), floor & (outside > 1.2)


def luma(rgb):
    return rgb[..., :3] @ [0.2126, 0.7152, 0.0722]


def darkening(layers):
    return 1 - luma(layers["Composite"]) / np.maximum(luma(layers["Combined"]), 1e-6)


@pytest.fixture
def ssao(fresh, applying, registry):
    recipe = registry.get("ssao")

    built = []

    def render(engine, name, ortho=False, samples=8, quality=None, **values):
        if quality is not None:  # the recipe's Samples (``samples`` is the render's)
            values["samples"] = quality
        if not built:  # the scene once, the recipe at each call
            built.append(box_on_a_floor(fresh, ortho))
        applying.apply_recipe(recipe, fresh, [], recipe.resolve(values))
        layers = helpers.render_layers(fresh, engine, name, samples=samples)
        return layers, darkening(layers)

    return render


def crease(layers, dark):
    band, open_floor = regions(layers)
    assert band.sum() > 20 and open_floor.sum() > 200
    return dark[band].mean(), dark[open_floor].mean()


def reference(layers, scene, post, radius=0.13, samples=4, intensity=4.02, falloff=100.02, blue=None,
              downsample=False):
    """The group's occlusion before its blur, worked out in numpy from the same passes (rows bottom first).
    Downsampled, as URP at half resolution: the half-resolution texels (an H/2 x W/2 array), each a 2 x 2 block
    of pixels with its first pixel's depth, normal and ray and the texel's own noise; the samples read the
    full-resolution depth."""
    cam = scene.camera.data
    depth = layers["Depth"][::-1].astype(np.float64)
    normal = layers["Normal"][::-1].astype(np.float64)
    height, width = depth.shape
    persp = 0.0 if cam.type == "ORTHO" else 1.0
    full = cam.ortho_scale if cam.type == "ORTHO" else cam.sensor_width / cam.lens
    fitted = width if width >= height else height  # sensor fit Auto
    sx, sy = 0.5 * full * width / fitted, 0.5 * full * height / fitted
    cx, cy = cam.shift_x * full, cam.shift_y * full
    px, py = np.meshgrid(np.arange(width) + 0.0, np.arange(height) + 0.0)
    k = 2 if downsample else 1
    qx, qy = (np.meshgrid(np.arange(-(-width // 2)) + 0.0, np.arange(-(-height // 2)) + 0.0) if downsample
              else (px, py))  # the (half-resolution) texel: its noise
    bx, by = qx * k, qy * k  # its first full-resolution pixel: its depth, normal and ray
    depth_b, normal_b = depth[by.astype(int), bx.astype(int)], normal[by.astype(int), bx.astype(int)]

    def seen(ix, iy, d):  # the view-space point a texel's depth shows
        m = d * persp + (1 - persp)
        return np.stack([((ix + 0.5) / width * 2 * sx + cx - sx) * m, ((iy + 0.5) / height * 2 * sy + cy - sy) * m,
                         -d], -1)

    origin = seen(bx, by, depth_b)
    axes = np.array(scene.camera.matrix_world)[:3, :3]
    # The Normal pass's normal made unit length first, as the group does (Cycles' is filtered over the pixel, shorter
    # where it blends two surfaces; URP's normals texture decodes to unit normals)
    length = np.linalg.norm(normal_b, axis=-1, keepdims=True)
    n = np.where(length > 0, normal_b / np.where(length > 0, length, 1), 0) @ (axes / np.linalg.norm(axes, axis=0))
    total = np.zeros_like(depth_b)
    for s in range(samples):
        c = post.sample_constants(s)
        noise = np.mod(np.mod(qx * post.IGN[0] + qy * post.IGN[1] + c["ign"], 1) * post.IGN[2], 1)
        if blue is not None:
            size = post.BLUE_NOISE_SIZE
            noise = blue[np.mod(qy + c["blue"][1], size).astype(int), np.mod(qx + c["blue"][0], size).astype(int)]
        u = np.mod(noise + c["h0"], 1) * 2 - 1
        theta = 2 * np.pi * (noise + c["h1"])
        r = np.sqrt(np.maximum(1 - u * u, 0))
        kernel = np.stack([r * np.cos(theta), r * np.sin(theta), u], -1)
        kernel *= np.where((kernel * n).sum(-1) > 0, 1.0, -1.0)[..., None] * radius * math.sqrt((s + 1) / samples)
        point = origin + kernel
        w = -point[..., 2] * persp + (1 - persp)
        ix = np.floor(np.clip(point[..., 0] / w / (2 * sx) + (sx - cx) / (2 * sx), 0, 1 - 0.5 / width) * width)
        iy = np.floor(np.clip(point[..., 1] / w / (2 * sy) + (sy - cy) / (2 * sy), 0, 1 - 0.5 / height) * height)
        there = depth[iy.astype(int), ix.astype(int)]
        v = seen(ix, iy, there) - origin
        a = np.maximum((v * n).sum(-1) - post.SSAO_BETA * depth_b, 0) / ((v * v).sum(-1) + post.SSAO_EPSILON)
        total += a * (np.abs(point[..., 2] + there) < radius)
    fade = np.clip(1 - depth_b / falloff, 0, 1)
    return np.clip(total * radius * intensity / samples * fade, 0, 1) ** post.SSAO_CONTRAST


def upsample(half, height, width):
    """A half-resolution texture at full resolution as a bilinear, clamped sampler reads it at each pixel's centre
    (URP's lit pass sampling its half-resolution AO texture)."""
    def axis(n, m):  # each full pixel's position among the m texels: the two texels and the weight of the second
        t = (np.arange(n) + 0.5) / n * m - 0.5
        low = np.floor(t)
        return np.clip(low, 0, m - 1).astype(int), np.clip(low + 1, 0, m - 1).astype(int), t - low

    y0, y1, fy = axis(height, half.shape[0])
    x0, x1, fx = axis(width, half.shape[1])
    rows = half[y0] * (1 - fy)[:, None] + half[y1] * fy[:, None]
    return rows[:, x0] * (1 - fx) + rows[:, x1] * fx


def half_texels(scene, name, output="ssao:Occlusion", blur_size=0):
    """The placed Downsample group's half-resolution buffer itself (its inner group's Occlusion, or the blurred
    occlusion before it is brought back), routed to the group's Occlusion output: the composite holds it in its
    middle, a texel per pixel (the compositor centres a smaller buffer on the frame). Returns the texels (rows
    bottom first) and the composite outside them."""
    tree = helpers.compat.compositor_tree(scene)
    node = next(n for n in tree.nodes if n.bl_idname == "CompositorNodeGroup")
    node.inputs["Blur Size"].default_value = blur_size
    group = node.node_tree
    inner = next(n for n in group.nodes if n.bl_idname == "CompositorNodeGroup")
    source = inner.outputs["Occlusion"] if output == "ssao:Occlusion" else next(
        n for n in group.nodes if n.label == output).outputs[0]
    out = next(n for n in group.nodes if n.bl_idname == "NodeGroupOutput")
    group.links.new(source, out.inputs["Occlusion"])
    tree.links.new(node.outputs["Occlusion"], helpers.compat.compositor_output(tree).inputs[0])
    composite = helpers.render_layers(scene, "cycles", name, samples=8)["Composite"][..., 0][::-1]
    height, width = composite.shape
    rows, cols = slice(height // 4, height // 4 + height // 2), slice(width // 4, width // 4 + width // 2)
    outside = composite.copy()
    outside[rows, cols] = 0
    return composite[rows, cols], outside


def occlusion_only(scene, name, engine="cycles", samples=8):
    """Render the group's Occlusion output, unblurred, as the composite."""
    tree = helpers.compat.compositor_tree(scene)
    node = next(n for n in tree.nodes if n.bl_idname == "CompositorNodeGroup")
    node.inputs["Blur Size"].default_value = 0
    tree.links.new(node.outputs["Occlusion"], helpers.compat.compositor_output(tree).inputs[0])
    layers = helpers.render_layers(scene, engine, name, samples=samples)
    return layers, layers["Composite"][..., 0][::-1]


def urp_blur(image, taps):
    """URP's Gaussian or Kawase blur (Blur Quality Medium, Low) as SSAO.hlsl does it: bilinear reads, clamped to
    the frame, at ± offset texels each side, weighted, along x then along y. Written from the taps, not from the
    group's per-texel weights."""
    image = image.astype(np.float64)
    for axis in (1, 0):
        n = image.shape[axis]
        out = np.zeros_like(image)
        for offset, weight in taps:
            for signed in (offset, -offset):
                pos = np.arange(n) + signed
                low = np.floor(pos).astype(int)
                frac = (pos - low).reshape([-1 if a == axis else 1 for a in range(2)])
                a = np.take(image, np.clip(low, 0, n - 1), axis)
                b = np.take(image, np.clip(low + 1, 0, n - 1), axis)
                out += weight * ((1 - frac) * a + frac * b)
        image = out
    return image


@pytest.mark.parametrize("quality, downsample", [("low", False), ("medium", False), ("medium", True),
                                                 ("low", True)],
                         ids=["low", "medium", "medium-downsample", "low-downsample"])
def test_medium_and_low_blur_the_occlusion_as_urps_gaussian_and_kawase(fresh, applying, registry, urp, quality,
                                                                         downsample):
    """Blur Quality Medium and Low: the occlusion the group puts out is the unblurred occlusion (the same
    render, no blur) through URP's Gaussian or Kawase blur as the numpy reference works it out, within 1e-4.
    Downsampled, URP blurs its half-resolution texture and its lit pass samples it bilinearly: the reference blurs
    the group's half-resolution texels (taps a texel apart) and brings them to full resolution bilinearly."""
    import importlib

    post = importlib.import_module(urp.__name__ + ".node_groups.ssao")
    box_on_a_floor(fresh)
    recipe = registry.get("ssao")
    applying.apply_recipe(recipe, fresh, [], recipe.resolve({"downsample": downsample}))
    layers, raw = occlusion_only(fresh, f"blur_raw_{quality}")
    if downsample:
        texels, _outside = half_texels(fresh, f"blur_texels_{quality}")
    applying.apply_recipe(recipe, fresh, [], recipe.resolve({"blur_quality": quality, "downsample": downsample}))
    node = next(n for n in helpers.compat.compositor_tree(fresh).nodes if n.bl_idname == "CompositorNodeGroup")
    # the placed group holds this blur alone (its name, cut at 63 characters on 4.5, says which)
    assert not any(n.bl_idname == "CompositorNodeBilateralblur" for n in node.node_tree.nodes)
    _layers, blurred = occlusion_only(fresh, f"blur_{quality}")
    if downsample:
        near = layers["Depth"][::-1] < 100.02  # nothing beyond Falloff Distance, at full resolution
        expected = upsample(urp_blur(texels, post.BLUR_TAPS[quality.upper()]), *raw.shape) * near
        assert np.abs(upsample(texels, *raw.shape) * near - raw).max() < 1e-4  # the unblurred, brought back
    else:
        expected = urp_blur(raw, post.BLUR_TAPS[quality.upper()])
    diff = np.abs(blurred - expected)
    print(f"\n{quality} blur vs numpy: max {diff.max():.2e}; it moved the occlusion by up to "
          f"{np.abs(blurred - raw).max():.3f}")
    assert diff.max() < 1e-4
    assert np.abs(blurred - raw).max() > 0.05  # it blurs


@pytest.mark.parametrize("method", ["interleaved_gradient", "blue_noise"])
def test_urp_ssao_darkens_the_crease_not_the_open_floor_as_the_algorithm_says(ssao, urp, method):
    import importlib

    post = importlib.import_module(urp.__name__ + ".node_groups.ssao")
    layers, dark = ssao("cycles", f"crease_{method}", method=method)
    near, far = crease(layers, dark)
    print(f"\ncycles, {method}: darkening at the crease {near:.3f}, open floor {far:.3f}")
    assert near > far + 0.1
    assert far < 0.02

    scene = bpy.context.scene
    blue = None
    if method == "blue_noise":
        image = bpy.data.images["URP Blue Noise"]
        size = image.size[0]
        blue = np.array(image.pixels[:], np.float32).reshape(size, size, 4)[..., 0]
        assert size == post.BLUE_NOISE_SIZE
        spectrum = np.abs(np.fft.fft2(blue - blue.mean()))
        k = np.hypot(*np.meshgrid(np.fft.fftfreq(size), np.fft.fftfreq(size))) * size
        low = spectrum[(k > 0) & (k <= size / 8)].mean() / spectrum[k > 0].mean()
        print(f"blue noise: lowest eighth of the frequencies at {low:.2f} of the mean amplitude")
        assert low < 0.3  # blue: little at low frequencies (white noise: about 1)
        assert sorted(np.round(blue.ravel() * 255).astype(int)) == sorted(np.round(
            (np.arange(size * size) + 0.5) / size ** 2 * 255).astype(int))  # every rank once
    layers, occ = occlusion_only(scene, f"occlusion_{method}")
    expected = reference(layers, scene, post, blue=blue)
    print(f"occlusion vs numpy: max {np.abs(occ - expected).max():.2e}, mean {np.abs(occ - expected).mean():.2e}")
    assert np.abs(occ - expected).max() < 2e-3


def test_downsampled_the_occlusion_is_urps_at_half_resolution(ssao, urp):
    """Downsample: the placed group computes the occlusion on a half-resolution buffer for real (the buffer is a
    quarter of the frame: the composite holds it in its middle and nothing around it), each texel URP's as the
    numpy reference works it out within 1e-4; the depth-guided blur runs on that buffer too; and the frame's
    occlusion is that buffer brought back bilinearly (within 1e-4). The crease still darkens, the open floor not."""
    import importlib

    post = importlib.import_module(urp.__name__ + ".node_groups.ssao")
    full_near, _ = crease(*ssao("cycles", "full"))
    layers, dark = ssao("cycles", "half", downsample=True)
    near, far = crease(layers, dark)
    print(f"\ncycles, downsampled: darkening at the crease {near:.3f} (full resolution {full_near:.3f}), open floor "
          f"{far:.3f}")
    assert near > far + 0.04 and far < 0.02
    scene = bpy.context.scene
    layers, occ = occlusion_only(scene, "half_occlusion")
    texels, outside = half_texels(scene, "half_texels")
    expected = reference(layers, scene, post, downsample=True)
    height, width = occ.shape
    assert texels.shape == expected.shape == (height // 2, width // 2)
    in_range = np.abs(texels - expected) < 1e-4
    print(f"half-resolution texels vs numpy: max {np.abs(texels - expected).max():.2e}, within 1e-4 "
          f"{in_range.mean():.2%}; around them {np.abs(outside).max():.1e}")
    assert np.abs(outside).max() == 0 and texels.max() > 0.2  # a buffer of a quarter of the frame's pixels
    assert np.abs(texels - expected).max() < 1e-4
    near_mask = layers["Depth"][::-1] < 100.02
    brought_back = upsample(expected, height, width) * near_mask
    full = reference(layers, scene, post)
    print(f"frame's occlusion vs numpy brought back bilinearly: max {np.abs(occ - brought_back).max():.2e}; vs full "
          f"resolution: max {np.abs(occ - full).max():.3f}")
    assert np.abs(occ - brought_back).max() < 1e-4
    assert np.abs(occ - full).max() > 0.05  # not the full-resolution occlusion
    blurred, outside = half_texels(scene, "half_blurred", "Blurred", blur_size=4)  # the depth-guided blur's output
    assert np.abs(outside).max() == 0 and np.abs(blurred - texels).max() > 0.05  # blurred, on the half buffer


def test_a_changed_sky_is_split_as_applying_again_splits_it(fresh, applying, registry, urp):
    """The light split's Ambient follows the world (drivers, simple expressions): after the sky changes colour and
    strength, the render with no new apply is the render after applying again; Clear takes the drivers."""
    box_on_a_floor(fresh)
    recipe = registry.get("ssao")
    applying.apply_recipe(recipe, fresh, [], recipe.resolve({}))
    sky = fresh.world.node_tree.nodes["Background"]
    sky.inputs["Color"].default_value, sky.inputs["Strength"].default_value = (0.9, 0.5, 0.3, 1.0), 2.5
    driven = helpers.render_layers(fresh, "cycles", "sky_driven", samples=4)["Composite"]
    tree = helpers.compat.compositor_tree(fresh)
    node = next(n for n in tree.nodes if n.bl_idname == "CompositorNodeGroup")
    assert tuple(node.inputs["Ambient"].default_value)[:3] == pytest.approx((2.25, 1.25, 0.75), abs=1e-6)
    applying.apply_recipe(recipe, fresh, [], recipe.resolve({}))
    again = helpers.render_layers(fresh, "cycles", "sky_again", samples=4)["Composite"]
    assert np.abs(driven - again).max() < 1e-6
    assert bpy.ops.urp.clear(recipe="ssao") == {"FINISHED"}
    assert not (tree.animation_data and tree.animation_data.drivers)


def test_both_engines_give_the_same_urp_ssao(ssao):
    """The same group on each engine's passes, so the same darkening in EEVEE as in Cycles. EEVEE at 1 sample
    (about 1 s a sample here): its depth pass the pixel centre's, as Cycles' (tests/test_ssao_engines.py checks
    each option at 8)."""
    cycles, dark_c = ssao("cycles", "agree")
    eevee, dark_e = ssao("eevee", "agree", samples=1)
    (near_c, far_c), (near_e, far_e) = crease(cycles, dark_c), crease(eevee, dark_e)
    band, open_floor = regions(cycles)
    same = band & regions(eevee)[0]
    print(f"\ncrease darkening: cycles {near_c:.3f}, eevee {near_e:.3f}; open floor: cycles {far_c:.3f}, eevee "
          f"{far_e:.3f}; |eevee - cycles| in the band {np.abs(dark_e - dark_c)[same].mean():.3f}")
    assert near_e > far_e + 0.1
    assert abs(near_e - near_c) < 0.06  # the engines split direct and indirect light differently
    assert abs(far_e - far_c) < 0.02
    scene = bpy.context.scene
    cycles, occ_c = occlusion_only(scene, "agree_occlusion", "cycles")
    eevee, occ_e = occlusion_only(scene, "agree_occlusion", "eevee", samples=1)
    band = regions(cycles)[0][::-1] & regions(eevee)[0][::-1]
    diff = np.abs(occ_e - occ_c)
    print(f"occlusion at the crease: cycles {occ_c[band].mean():.3f}, eevee {occ_e[band].mean():.3f}; "
          f"|eevee - cycles| mean {diff.mean():.4f}, in the band {diff[band].mean():.4f}, "
          f"pixels over 0.05 apart {(diff > 0.05).mean():.2%}")
    # The same group on each engine's own passes: they differ only where a pixel covers an edge (Cycles filters
    # its depth and normal over the pixel, EEVEE does not in the same way).
    assert abs(occ_e[band].mean() - occ_c[band].mean()) < 0.04
    assert diff.mean() < 0.01


@pytest.mark.parametrize("ortho", [False, True], ids=["perspective", "orthographic"])
def test_no_band_along_the_frames_edges(ssao, ortho):
    layers, dark = ssao("cycles", f"edges_{ortho}", ortho=ortho)
    _band, open_floor = regions(layers)
    edge = np.zeros(dark.shape, bool)
    edge[:3], edge[-3:], edge[:, :3], edge[:, -3:] = True, True, True, True
    at_edge, inside = dark[edge & open_floor], dark[~edge & open_floor]
    print(f"\n{'ortho' if ortho else 'persp'}: open floor at the edges {at_edge.mean():.4f} (max {at_edge.max():.4f}),"
          f" inside {inside.mean():.4f}; top rows {dark[:3].mean():.4f}")
    assert at_edge.size > 50
    assert at_edge.max() < 0.03
    assert abs(at_edge.mean() - inside.mean()) < 0.01


def test_method_engine_uses_the_engines_ao_pass(ssao):
    layers, dark = ssao("cycles", "engine", method="engine", samples=16)
    near, far = crease(layers, dark)
    ao = layers["Ambient Occlusion"][..., 0] if layers["Ambient Occlusion"].ndim == 3 else layers["Ambient Occlusion"]
    band, open_floor = regions(layers)
    print(f"\ncycles, method engine: darkening at the crease {near:.3f}, open floor {far:.3f}; the AO pass's "
          f"occlusion there {1 - ao[band].mean():.3f}, {1 - ao[open_floor].mean():.3f}")
    assert near > far + 0.1
    assert 1 - ao[band].mean() > 0.05  # the pass it reads is the engine's own


def test_refuses_a_panoramic_camera_and_changes_nothing(fresh, applying, registry):
    box_on_a_floor(fresh)
    fresh.render.engine = "CYCLES"
    fresh.camera.data.type = "PANO"
    recipe = registry.get("ssao")
    with pytest.raises(registry.RecipeError, match="perspective or orthographic"):
        applying.apply_recipe(recipe, fresh, [], recipe.resolve({}))
    assert helpers.compat.compositor_tree(fresh) is None
    fresh.camera = None
    with pytest.raises(registry.RecipeError, match="has none"):
        applying.apply_recipe(recipe, fresh, [], recipe.resolve({}))
    applying.apply_recipe(recipe, fresh, [], recipe.resolve({"method": "engine"}))  # needs no camera


def test_follows_the_camera_after_the_apply(ssao, applying, registry):
    """Drivers keep the group on the scene's camera: a longer lens after the apply gives the occlusion a fresh
    apply with that lens gives."""
    scene = bpy.context.scene
    layers, dark = ssao("cycles", "follow_before")
    scene.camera.data.lens = 70.0
    moved = helpers.render_layers(scene, "cycles", "follow_after", samples=8)
    recipe = registry.get("ssao")
    applying.apply_recipe(recipe, scene, [], recipe.resolve({}))
    again = helpers.render_layers(scene, "cycles", "follow_again", samples=8)
    assert np.abs(darkening(moved) - darkening(again)).max() < 1e-4
    assert np.abs(darkening(moved) - dark).max() > 0.05


def test_clear_takes_the_drivers_too_but_not_the_users(ssao):
    """Clear removes the group's drivers, and a driver of the user's on a node that is gone (broken, but theirs)
    stays."""
    ssao("cycles", "clear_before")
    scene = bpy.context.scene
    tree = helpers.compat.compositor_tree(scene)
    assert len(tree.animation_data.drivers) == 20  # 7 camera values, perspective or not, 3 axes x 3; Ambient's RGB
    mine = tree.nodes.new("CompositorNodeRGB" if hasattr(bpy.types, "CompositorNodeRGB") else "ShaderNodeRGB")
    curve = tree.driver_add(f'nodes["{mine.name}"].outputs[0].default_value', 0)
    variable = curve.driver.variables.new()
    variable.name, variable.targets[0].id_type, variable.targets[0].id = "v", "SCENE", scene
    variable.targets[0].data_path = "frame_current"
    curve.data_path = 'nodes["My Tint"].outputs[0].default_value'  # the user's driver points at nothing
    tree.nodes.remove(mine)
    bpy.ops.urp.clear(recipe="ssao")
    assert not any(n.bl_idname == "CompositorNodeGroup" for n in tree.nodes)
    assert [fc.data_path for fc in tree.animation_data.drivers] == ['nodes["My Tint"].outputs[0].default_value']


@pytest.mark.parametrize("values", [{}, {"quality": "high"}, {"method": "blue_noise", "quality": "medium"},
                                    {"method": "engine"}, {"blur_quality": "medium"}],
                         ids=["default", "high", "blue_noise-medium", "engine", "blur_medium"])
def test_the_placed_group_builds_only_the_chosen_options_and_renders_as_the_general_group(ssao, urp, values):
    """The apply places URP Ambient Occlusion built for its values alone (the chosen samples, one method, one
    resolution: the compositor evaluates every linked node, so the general group pays for all 12 samples, both
    noises and the engine's path at every pixel): the same image as the general group's, within 1e-4, from
    fewer nodes. Downsample is not among them: the placed group computes it at half resolution, the general group
    emulates it at full resolution (docs/recipes.md, ssao; the half-resolution path is checked against numpy in
    ``test_downsampled_the_occlusion_is_urps_at_half_resolution`` and the blur tests)."""
    import importlib

    post = importlib.import_module(urp.__name__ + ".node_groups.ssao")
    builder = importlib.import_module(urp.__name__ + ".node_groups.builder")
    layers, _dark = ssao("cycles", "variant", **values)
    scene = bpy.context.scene
    node = next(n for n in helpers.compat.compositor_tree(scene).nodes if n.bl_idname == "CompositorNodeGroup")
    placed = node.node_tree
    assert placed.name.startswith("URP Ambient Occlusion (") and placed.name != "URP Ambient Occlusion"
    node.node_tree = builder.build(post.ambient_occlusion())  # the general group, the same inputs kept
    general = helpers.render_layers(scene, "cycles", "variant_general", samples=8)

    def count(group):
        return sum(count(n.node_tree) if n.bl_idname == "CompositorNodeGroup" else 1 for n in group.nodes)

    diff = np.abs(general["Composite"][..., :3] - layers["Composite"][..., :3]).max()
    print(f"\n{placed.name}: {count(placed)} nodes (general group {count(node.node_tree)}); max |difference| "
          f"{diff:.2e}")
    assert diff < 1e-4
    assert count(placed) < count(node.node_tree) - 90  # at least the blue noise's or the engine's nodes
