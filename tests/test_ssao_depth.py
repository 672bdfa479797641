"""The ssao recipe's Source Depth (Unity: Source Depth, Normal Quality Low / Medium / High): the view normals the
placed group rebuilds from the depth pass, against a numpy reconstruction of the same algorithm from the same
pass (docs/recipes.md, ssao), in both engines and both projections; at the box's silhouette Medium and High keep
the floor's normal where Low smears it across the edge; the occlusion on flat surfaces is the one the Normal pass
gives; and the Normal pass is not read.
"""

import bpy
import numpy as np
import OpenImageIO as oiio
import pytest

import helpers
from test_ssao import box_on_a_floor, crease, darkening

QUALITIES = ("low", "medium", "high")


def placed(scene):
    tree = helpers.compat.compositor_tree(scene)
    return tree, next(n for n in tree.nodes if n.bl_idname == "CompositorNodeGroup"
                      and n.node_tree.name.startswith("URP Ambient Occlusion"))


def normals_out(scene):
    """Route the placed group's View Normal (its inner SSAO group's output) to the composite: a node of that
    inner group beside it, fed the depth pass and the camera values the apply set."""
    tree, node = placed(scene)
    inner = next(n.node_tree for n in node.node_tree.nodes if n.bl_idname == "CompositorNodeGroup"
                 and n.node_tree.name.startswith("URP Screen Space Ambient Occlusion"))
    probe = tree.nodes.new("CompositorNodeGroup")
    probe.node_tree = inner
    for socket in probe.inputs:
        if socket.name in node.inputs and socket.name not in ("Depth", "Normal", "Blue Noise Texture"):
            value = node.inputs[socket.name].default_value
            socket.default_value = value if isinstance(value, (int, float, bool)) else tuple(value)
    layers = next(n for n in tree.nodes if n.bl_idname == "CompositorNodeRLayers")
    tree.links.new(helpers.compat.render_pass(layers, "Depth"), probe.inputs["Depth"])
    tree.links.new(probe.outputs["View Normal"], helpers.compat.compositor_output(tree).inputs[0])
    return probe


def view_plane(scene, width, height):
    cam = scene.camera.data
    persp = 0.0 if cam.type == "ORTHO" else 1.0
    full = cam.ortho_scale if cam.type == "ORTHO" else cam.sensor_width / cam.lens
    fitted = width if width >= height else height  # sensor fit Auto
    return persp, 0.5 * full * width / fitted, 0.5 * full * height / fitted, cam.shift_x * full, cam.shift_y * full


def rebuilt(depth, scene, quality):
    """URP's ReconstructNormal as docs/recipes.md writes it, in numpy from the depth pass (rows bottom first):
    per axis the next texel (Low; the one before at the frame's end), the side nearer in depth (Medium) or the
    side whose 2 d1 - d2 errs least (High), never beyond the frame, reads clamped; normalize(cross(dx, dy))."""
    depth = depth.astype(np.float64)
    height, width = depth.shape
    persp, sx, sy, cx, cy = view_plane(scene, width, height)
    px, py = np.meshgrid(np.arange(width), np.arange(height))

    def seen(ix, iy):
        d = depth[iy, ix]
        m = d * persp + (1 - persp)
        return np.stack([((ix + 0.5) / width * 2 * sx + cx - sx) * m,
                         ((iy + 0.5) / height * 2 * sy + cy - sy) * m, -d], -1)

    def side(axis):
        i, n = (px, width) if axis == 0 else (py, height)

        def at(k):
            j = np.clip(i + k, 0, n - 1)
            return depth[py, j] if axis == 0 else depth[j, px]

        if quality == "low":
            return np.where(i < n - 1, 1, -1)
        if quality == "medium":
            minus, plus = np.abs(at(-1) - depth), np.abs(at(1) - depth)
        else:
            minus, plus = np.abs(2 * at(-1) - at(-2) - depth), np.abs(2 * at(1) - at(2) - depth)
        minus, plus = np.where(i == 0, np.inf, minus), np.where(i == n - 1, np.inf, plus)
        return np.where(plus < minus, 1, -1)

    ox, oy = side(0), side(1)
    centre = seen(px, py)
    dx = (seen(px + ox, py) - centre) * ox[..., None]
    dy = (seen(px, py + oy) - centre) * oy[..., None]
    normal = np.cross(dx, dy)
    return normal / np.linalg.norm(normal, axis=-1, keepdims=True)


def eroded(mask, reach):
    """Pixels whose every neighbour within ``reach`` texels is in ``mask``."""
    height, width = mask.shape
    padded = np.pad(mask, reach, mode="edge")
    out = np.ones(mask.shape, bool)
    for dy in range(2 * reach + 1):
        for dx in range(2 * reach + 1):
            out &= padded[dy:dy + height, dx:dx + width]
    return out


def near_geometry(depth, reach=2, far=50.0):
    """Pixels whose every depth within ``reach`` texels is geometry (no sky)."""
    return eroded(depth < far, reach)


def true_view_normal(layers, scene):
    axes = np.array(scene.camera.matrix_world)[:3, :3]
    return layers["Normal"][::-1].astype(np.float64) @ (axes / np.linalg.norm(axes, axis=0))


@pytest.fixture
def depth_scene(fresh, applying, registry):
    recipe = registry.get("ssao")

    def make(ortho=False, size=(64, 48)):
        box_on_a_floor(fresh, ortho)
        fresh.render.resolution_x, fresh.render.resolution_y = size
        return lambda **values: applying.apply_recipe(recipe, fresh, [], recipe.resolve(values))

    return make


def normals_per_quality(scene, apply, engine, name, folder):
    """Each Normal Quality's View Normal (rows bottom first) and the render they came from: one render (Low's),
    then Medium's and High's from that render's depth pass read back from a file, the compositor alone (no
    Render Layers node: no second render)."""
    apply(source="depth", normal_quality="low")
    normals_out(scene)
    layers = helpers.render_layers(scene, engine, name, samples=1)
    normals = {"low": layers["Composite"][::-1, :, :3].astype(np.float64)}
    path = str(folder / f"{name}_depth.exr")
    depth = np.repeat(layers["Depth"][..., None], 3, -1).astype(np.float32)
    out = oiio.ImageBuf(oiio.ImageSpec(depth.shape[1], depth.shape[0], 3, oiio.FLOAT))
    out.set_pixels(oiio.ROI(), depth)
    assert out.write(path)
    image = bpy.data.images.load(path)
    image.colorspace_settings.name = "Non-Color"
    for quality in QUALITIES[1:]:
        apply(source="depth", normal_quality=quality)
        probe = normals_out(scene)
        tree = probe.id_data
        for node in [n for n in tree.nodes if n.bl_idname == "CompositorNodeRLayers"]:
            tree.nodes.remove(node)
        source = tree.nodes.new("CompositorNodeImage")
        source.image = image
        split = tree.nodes.new("CompositorNodeSeparateColor")
        tree.links.new(source.outputs["Image"], split.inputs["Image"])
        tree.links.new(split.outputs["Red"], probe.inputs["Depth"])
        normals[quality] = helpers.render_layers(scene, engine, f"{name}_{quality}", samples=1)[
            "Composite"][::-1, :, :3].astype(np.float64)
    return normals, layers


@pytest.mark.parametrize("engine", ["cycles", "eevee"])
@pytest.mark.parametrize("ortho", [False, True], ids=["perspective", "orthographic"])
def test_rebuilt_normals_are_urps_reconstruction_of_the_depth_pass(depth_scene, tmp_path, engine, ortho):
    """Each Normal Quality's view normals, as the group puts them out, against the numpy reconstruction of the
    same algorithm from the same render's depth pass: within 1e-4 wherever no sky is within two texels."""
    scene = bpy.context.scene
    normals, layers = normals_per_quality(scene, depth_scene(ortho), engine, f"depth_normals_{ortho}", tmp_path)
    depth = layers["Depth"][::-1]
    ok = near_geometry(depth)
    assert ok.mean() > 0.5
    worst = {q: float(np.abs(normals[q] - rebuilt(depth, scene, q))[ok].max()) for q in QUALITIES}
    print(f"\n{engine}, {'ortho' if ortho else 'persp'}: max |group - numpy| "
          + ", ".join(f"{q} {v:.1e}" for q, v in worst.items()))
    assert max(worst.values()) < 1e-4


def test_downsampled_each_block_takes_its_first_pixels_normal(depth_scene):
    """Downsample with Source Depth: each 2 x 2 block's normal is its first pixel's, rebuilt from that pixel's
    full-resolution neighbours (the numpy reconstruction at that pixel), within 1e-4."""
    scene = bpy.context.scene
    depth_scene()(source="depth", normal_quality="high", downsample=True)
    normals_out(scene)
    layers = helpers.render_layers(scene, "cycles", "depth_normals_half", samples=1)
    got = layers["Composite"][::-1, :, :3].astype(np.float64)
    depth = layers["Depth"][::-1]
    expected = np.repeat(np.repeat(rebuilt(depth, scene, "high")[::2, ::2], 2, 0), 2, 1)  # 64 x 48: whole blocks
    ok = near_geometry(depth, reach=3)
    diff = np.abs(got - expected)[ok].max()
    print(f"\ndownsampled, high: max |group - numpy at the block's first pixel| {diff:.1e}")
    assert diff < 1e-4


def test_medium_and_high_keep_the_floors_normal_at_the_silhouette_where_low_smears(depth_scene, tmp_path):
    """Floor pixels just behind the box's silhouette (the next texel right or up is the box, nearer by more than
    0.25 m): Low's forward difference reaches onto the box and tilts the normal; Medium and High pick the
    floor's side and give the floor's normal (the Normal pass's), High at nine texels in ten (its extrapolation
    reads two texels out, which can lie across another edge). At the crease (the floor meeting the box's
    faces, no jump in depth) Medium may pick the box's side; High's extrapolation keeps the floor's."""
    scene = bpy.context.scene
    normals, layers = normals_per_quality(scene, depth_scene(), "cycles", "depth_edge", tmp_path)
    truth = true_view_normal(layers, scene)
    error = {q: np.degrees(np.arccos(np.clip((normals[q] * truth).sum(-1), -1, 1))) for q in QUALITIES}
    depth = layers["Depth"][::-1].astype(np.float64)
    floor = (layers["Normal"][::-1, :, 2] > 0.999) & near_geometry(depth)
    right = np.concatenate([depth[:, 1:], depth[:, -1:]], 1)
    up = np.concatenate([depth[1:], depth[-1:]], 0)
    behind = floor & (np.maximum(depth - right, depth - up) > 0.25)
    crease = floor & ~behind & (error["low"] > 10)

    def stats(q, where):
        return f"{q} mean {error[q][where].mean():.2f}°, max {error[q][where].max():.2f}°"

    print(f"\nbehind the silhouette ({behind.sum()} floor pixels): " + "; ".join(stats(q, behind) for q in QUALITIES)
          + f"\nat the crease, where Low errs ({crease.sum()}): " + "; ".join(stats(q, crease) for q in QUALITIES))
    assert behind.sum() >= 10
    assert np.median(error["low"][behind]) > 10  # Low smears
    assert error["medium"][behind].max() < 0.5
    # High too, but for a texel whose side two texels away already lies across another edge
    assert np.median(error["high"][behind]) < 0.5 and (error["high"][behind] < 0.5).mean() >= 0.9
    assert error["high"][crease].mean() < error["medium"][crease].mean()


def test_occlusion_from_depth_is_the_normal_passs_on_flat_surfaces_and_reads_no_normal_pass(depth_scene):
    """Source Depth (Medium, the sample project's) darkens the crease as Depth Normals does and leaves the open
    floor alone; its occlusion on flat floor away from edges is the same within a small tolerance. Its group has no
    link from the Normal pass: with the pass turned off it renders the same image."""
    apply = depth_scene(size=(96, 64))
    scene = bpy.context.scene
    apply()
    normal = helpers.render_layers(scene, "cycles", "depth_vs_normals_dn", samples=8)
    apply(source="depth")
    tree, node = placed(scene)
    assert not node.inputs["Normal"].is_linked
    depth = helpers.render_layers(scene, "cycles", "depth_vs_normals_d", samples=8)
    (near_n, far_n), (near_d, far_d) = crease(normal, darkening(normal)), crease(depth, darkening(depth))
    dark_n, dark_d = darkening(normal), darkening(depth)
    flat = eroded((normal["Normal"][..., 2] > 0.999) & (normal["Depth"] < 50), 3)  # floor 3 texels from any edge
    diff = np.abs(dark_d - dark_n)[flat]
    print(f"\ncrease darkening: normal pass {near_n:.3f}, from depth {near_d:.3f}; open floor {far_n:.4f}, "
          f"{far_d:.4f}; flat floor ({flat.sum()} pixels) |difference| mean {diff.mean():.4f}, 99th percentile "
          f"{np.percentile(diff, 99):.4f}")
    assert abs(near_d - near_n) < 0.03 and far_d < 0.02
    assert diff.mean() < 0.002
    for layer in scene.view_layers:
        layer.use_pass_normal = False
    without = helpers.render_layers(scene, "cycles", "depth_no_normal_pass", samples=8)
    assert "Normal" not in without
    assert np.abs(without["Composite"] - depth["Composite"]).max() < 1e-5
