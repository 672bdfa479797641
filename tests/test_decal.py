"""Decal projectors measured in renders from straight above: the decal only inside the box, opacity, angle fade,
several receivers, a moved projector, Scale Mode, Pivot, Tiling and Offset (the box's evaluated bounds against the
decal's pixels); the e-book's AddDecal placement, the click tool driven by a simulated event in a 3D View, and
removal leaving the receivers as they were."""

import math
from types import SimpleNamespace

import bpy
import numpy as np
import OpenImageIO as oiio
import pytest
from bpy_extras import view3d_utils
from mathutils import Matrix, Vector

import helpers

PX = 16  # pixels per metre: the view spans x, y in [-2, 2] over 64 x 64 pixels
RED = np.array([1.0, 0.0, 0.0])
GREEN = np.array([0.0, 1.0, 0.0])


@pytest.fixture(scope="module")
def red_png(tmp_path_factory):
    path = tmp_path_factory.mktemp("decal") / "red.png"
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(8, 8, 4, oiio.UINT8))
    out.write_image(np.tile(np.array([255, 0, 0, 255], np.uint8), (8, 8, 1)))
    out.close()
    return str(path)


@pytest.fixture(scope="module")
def red_green_png(tmp_path_factory):
    """32 x 32: the left half red, the right half green (opaque)."""
    path = tmp_path_factory.mktemp("decal") / "red_green.png"
    pixels = np.zeros((32, 32, 4), np.uint8)
    pixels[:, :16] = (255, 0, 0, 255)
    pixels[:, 16:] = (0, 255, 0, 255)
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(32, 32, 4, oiio.UINT8))
    out.write_image(pixels)
    out.close()
    return str(path)


@pytest.fixture
def decal_module(urp):
    import importlib

    return importlib.import_module(urp.__name__ + ".addon.impl.decal")


def _matte(name, color):
    """Principled, rough and without specular: lit straight down by a strength-pi sun it renders as its colour."""
    mat = helpers.compat.new_material(name)
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*color, 1.0)
    bsdf.inputs["Roughness"].default_value = 1.0
    bsdf.inputs["Specular IOR Level"].default_value = 0.0
    return mat


def _plate(scene, name, size, location, color, rotation=(0, 0, 0)):
    ob = helpers.mesh_object(scene, name, "plane", location=location, size=size)
    ob.rotation_euler = rotation
    ob.data.materials.append(_matte(name, color))
    return ob


@pytest.fixture
def floor(fresh):
    scene = fresh
    helpers.black_world(scene)
    _plate(scene, "Floor", 6.0, (0, 0, 0), (0.8, 0.8, 0.8))  # past the view's edges: no filtered border
    helpers.sun(scene, (0, 0, 0), strength=math.pi)
    helpers.ortho_camera(scene, (0, 0, 10), (0, 0, 0), 4.0)
    helpers.setup(scene, 64, 64)
    scene.render.film_transparent = False
    return scene


def _region(x0, x1, y0, y1):
    """Pixel mask (rows top first) of pixel centres inside the world rectangle."""
    c = (np.arange(64) + 0.5) / PX - 2
    gx, gy = np.meshgrid(c, -c)
    return (gx > x0) & (gx < x1) & (gy > y0) & (gy < y1)


def _down(location=(0, 0, 0.5)):
    from mathutils import Matrix

    return Matrix.Translation(location)  # identity rotation: projecting along -Z, straight down


def _params(registry, red_png, **values):
    return registry.get("decal").resolve({"image": red_png, "width": 2.0, "height": 1.0, **values})


def _shot(scene, name, engine="cycles"):
    """RGB, rows top first (+y up, as ``_region`` reads them): helpers.render gives them so."""
    return helpers.render(scene, engine, samples=4, name=name)[..., :3]


@pytest.mark.parametrize("engine", ["eevee", "cycles"])
def test_decal_only_inside_the_box(floor, decal_module, registry, red_png, engine):
    decal_module.add_decal(floor, _down(), _params(registry, red_png))
    image = _shot(floor, "decal_box", engine)
    inside, outside = _region(-0.9, 0.9, -0.4, 0.4), ~_region(-1.1, 1.1, -0.6, 0.6)
    assert np.abs(image[inside] - RED).max() < 0.03
    assert np.abs(image[outside] - 0.8).max() < 0.03  # just outside the box: the floor's own colour


def test_opacity_angle_fade_two_receivers_and_a_moved_projector(floor, decal_module, registry, red_png):
    scene = floor
    bpy.data.objects["Floor"].location.x = -1.5  # the floor is now two plates meeting at x = 0, both in the box
    bpy.data.objects["Floor"].scale.x = 0.5
    _plate(scene, "Right", 6.0, (1.5, 0, 0), (0.2, 0.2, 0.8)).scale.x = 0.5
    projector = decal_module.add_decal(scene, _down(), _params(registry, red_png, opacity=0.5))
    assert projector["urp_receivers"] == ["Floor", "Right"]
    image = _shot(scene, "decal_half")
    left, right = _region(-0.9, -0.1, -0.4, 0.4), _region(0.1, 0.9, -0.4, 0.4)
    assert np.abs(image[left] - (RED + 0.8) / 2).max() < 0.03  # halfway
    assert np.abs(image[right] - (RED + [0.2, 0.2, 0.8]) / 2).max() < 0.03  # the second receiver too

    projector.location.x += 1.0  # moving the projector moves the decal
    image = _shot(scene, "decal_moved")
    assert np.abs(image[_region(1.1, 1.9, -0.4, 0.4)] - (RED + [0.2, 0.2, 0.8]) / 2).max() < 0.03
    assert np.abs(image[_region(-1.9, -0.1, -0.4, 0.4)] - 0.8).max() < 0.03


def test_a_surface_turned_beyond_the_angle_fade_shows_no_decal(floor, decal_module, registry, red_png):
    scene = floor
    bpy.data.objects["Floor"].rotation_euler.x = math.radians(70)  # its normal 70° from the projector's back
    faded = decal_module.add_decal(scene, _down(), _params(registry, red_png, angle_fade_start=30.0,
                                                           angle_fade_end=60.0))
    image = _shot(scene, "decal_faded")
    plate = image.max(axis=-1) > 0.05
    assert plate.sum() > 200 and np.abs(image[..., 0] - image[..., 1]).max() < 0.03  # grey plate, no red on it
    decal_module.remove_decal(faded)
    decal_module.add_decal(scene, _down(), _params(registry, red_png))  # the default fades (180°) keep it
    image = _shot(scene, "decal_unfaded")
    assert (image[..., 0] - image[..., 1] > 0.1).sum() > 50


def test_removing_the_decal_leaves_the_receiver_as_it_was(floor, decal_module, builder, registry, red_png):
    mat = bpy.data.objects["Floor"].data.materials[0]
    before_tree = builder.fingerprint(mat.node_tree)
    before = _shot(floor, "decal_before")
    projector = decal_module.add_decal(floor, _down(), _params(registry, red_png))
    assert builder.fingerprint(mat.node_tree) != before_tree
    decal_module.remove_decal(projector)
    assert builder.fingerprint(mat.node_tree) == before_tree
    assert not (mat.node_tree.animation_data and mat.node_tree.animation_data.drivers)
    assert np.abs(_shot(floor, "decal_after") - before).max() < 1e-6
    assert not decal_module.projectors(floor)


def test_placement_is_the_ebooks_add_decal(decal_module):
    point, normal = Vector((1.0, 2.0, 0.5)), Vector((0.0, -0.6, 0.8))
    m = decal_module.placement(point, normal, math.radians(30))
    assert (m.translation - (point + 0.5 * normal)).length < 1e-6  # moved 0.5 along the normal
    assert (m.col[2].xyz - normal).length < 1e-6  # local -Z (the projection) faces -normal
    other = decal_module.placement(point, normal, math.radians(75))
    assert math.degrees(m.col[0].xyz.angle(other.col[0].xyz)) == pytest.approx(45, abs=1e-3)  # roll about it


def test_click_tool_places_a_decal_where_a_simulated_click_hits(floor, decal_module, registry, red_png):
    import importlib

    tools = importlib.import_module(decal_module.__name__.replace(".decal", ".decal_tools"))
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    rv3d = area.spaces.active.region_3d
    rv3d.view_perspective = "ORTHO"
    rv3d.view_rotation = (1, 0, 0, 0)  # looking straight down
    rv3d.view_location = (0, 0, 0)
    rv3d.view_distance = 6.0
    operator = SimpleNamespace(values={"image": red_png}, placed=0, report=lambda *a: None)
    with bpy.context.temp_override(window=window, area=area, region=region):
        rv3d.update()
        target = Vector((0.4, -0.3, 0.0))
        x, y = view3d_utils.location_3d_to_region_2d(region, rv3d, target)
        click = SimpleNamespace(type="LEFTMOUSE", value="PRESS", mouse_x=region.x + int(round(x)),
                                mouse_y=region.y + int(round(y)))
        assert tools.handle_event(operator, bpy.context, click) == {"RUNNING_MODAL"}
        assert tools.handle_event(operator, bpy.context, click) == {"RUNNING_MODAL"}  # repeated clicks add more
        done = tools.handle_event(operator, bpy.context, SimpleNamespace(type="ESC", value="PRESS"))
    assert done == {"FINISHED"} and operator.placed == 2
    placed = decal_module.projectors(floor)
    assert len(placed) == 2
    pixel = 1.0 / min(region.width, region.height) * 6.0  # the click's rounding, in metres
    for projector in placed:
        hit = projector.matrix_world.translation - 0.5 * Vector((0, 0, 1))
        assert (hit - target).length < 2 * pixel + 1e-3
        assert (projector.matrix_world.col[2].xyz - Vector((0, 0, 1))).length < 1e-5  # facing the floor


def test_a_normal_map_tilts_the_shading_inside_the_box_and_goes_away_with_the_decal(
        floor, decal_module, builder, registry, red_png, tmp_path):
    # A normal map tilting every normal 45° towards +x (the plane's tangent): lit straight down, the red decal
    # shades to cos 45° of its colour, and the floor outside the box is untouched.
    path = tmp_path / "tilt.png"
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(8, 8, 4, oiio.UINT8))
    tilt = np.array([0.5 + 0.5 * math.sin(math.pi / 4), 0.5, 0.5 + 0.5 * math.cos(math.pi / 4), 1.0])
    out.write_image(np.tile(np.round(tilt * 255).astype(np.uint8), (8, 8, 1)))
    out.close()
    mat = bpy.data.objects["Floor"].data.materials[0]
    before = builder.fingerprint(mat.node_tree)
    projector = decal_module.add_decal(floor, _down(), _params(registry, red_png, normal_map=str(path)))
    image = _shot(floor, "decal_normal")
    inside, outside = _region(-0.9, 0.9, -0.4, 0.4), ~_region(-1.1, 1.1, -0.6, 0.6)
    assert np.abs(image[inside] - RED * math.cos(math.pi / 4)).max() < 0.04
    assert np.abs(image[outside] - 0.8).max() < 0.03
    decal_module.remove_decal(projector)
    assert builder.fingerprint(mat.node_tree) == before


def test_deleting_a_projector_by_hand_takes_its_decal_away(floor, decal_module, builder, registry, red_png):
    mat = bpy.data.objects["Floor"].data.materials[0]
    before_tree = builder.fingerprint(mat.node_tree)
    before = _shot(floor, "decal_plain")
    projector = decal_module.add_decal(floor, _down(), _params(registry, red_png))
    bpy.context.view_layer.update()
    bpy.data.objects.remove(projector)  # as the Delete key does
    bpy.context.view_layer.update()  # the add-on's depsgraph handler prunes what it left
    assert builder.fingerprint(mat.node_tree) == before_tree
    assert np.abs(_shot(floor, "decal_deleted") - before).max() < 1e-6


def _fingerprint():
    """Every datablock of the file that a decal would add to or change, by name, and the floor's material nodes."""
    kinds = ("objects", "meshes", "materials", "images", "node_groups")
    names = {kind: sorted(d.name for d in getattr(bpy.data, kind)) for kind in kinds}
    nodes = {m.name: sorted(n.name for n in m.node_tree.nodes) for m in bpy.data.materials if m.node_tree}
    return names, nodes


@pytest.mark.parametrize("call, fault", [
    (lambda m, s: m.place_decal(s, (math.nan, 0, 0), (0, 0, 1)), r"point must be three finite numbers"),
    (lambda m, s: m.place_decal(s, (0, 0, 0), (0, 0, math.inf)), r"normal must be three finite numbers"),
    (lambda m, s: m.place_decal(s, (0, 0, 0), (0, 0, 0)), r"normal must point somewhere"),
    (lambda m, s: m.place_decal(s, (0, 0, 0), (1e-12, 0, 0)), r"normal must point somewhere"),
    (lambda m, s: m.place_decal(s, (0, 0), (0, 0, 1)), r"point must be three finite numbers"),
    (lambda m, s: m.place_decal(s, "here", (0, 0, 1)), r"point must be three numbers"),
    (lambda m, s: m.place_decal(s, (0, 0, 0), (0, 0, 1), roll=math.nan), r"roll must be a finite number"),
    (lambda m, s: m.place_decal(s, (0, 0, 0), (0, 0, 1), roll="left"), r"roll must be a number"),
    (lambda m, s: m.place_decal(s, (0, 0, 0), (0, 0, 1), params=[1]), r"params must be a dict"),
    (lambda m, s: m.place_decal(s, (0, 0, 0), (0, 0, 1), params={"width": math.nan}), r"width must be a finite"),
    (lambda m, s: m.place_decal(s, (0, 0, 0), (0, 0, 1), params={"size": 1}), r"unknown parameter 'size'"),
    (lambda m, s: m.place_decal(None, (0, 0, 0), (0, 0, 1)), r"scene must be a bpy.types.Scene"),
    (lambda m, s: m.add_decal(s, Matrix.Diagonal((1, 1, 0, 1)), m.DECAL.resolve()), r"zero scale"),
    (lambda m, s: m.add_decal(s, Matrix.Translation((math.nan, 0, 0)), m.DECAL.resolve()), r"finite numbers"),
])
def test_bad_arguments_to_the_script_functions_are_refused_and_nothing_changes(floor, decal_module, call, fault):
    """place_decal and add_decal as a script calls them: a NaN point, a zero normal, a flat matrix and bad values
    are refused with one line naming the argument before the scene changes."""
    before = _fingerprint()
    with pytest.raises((ValueError, KeyError), match=fault) as refused:
        call(decal_module, bpy.context.scene)
    assert "\n" not in str(refused.value)
    assert _fingerprint() == before
    assert decal_module.projectors() == []


def test_the_sidebar_apply_warns_when_the_decal_will_not_show(floor, capfd):
    """Apply with nothing selected puts the decal at the 3D cursor; where no surface receives it there, the
    operator finishes with a warning in the status bar (the CLI's last "warning:" line), and says nothing more
    where the decal shows."""
    for ob in floor.objects:
        ob.select_set(False)
    floor.cursor.location = (50.0, 0.0, 0.0)
    assert bpy.ops.urp.apply_decal() == {"FINISHED"}
    out = capfd.readouterr()
    assert "is on no visible surface" in out.out + out.err
    floor.cursor.location = (0.0, 0.0, 0.5)
    assert bpy.ops.urp.apply_decal() == {"FINISHED"}
    out = capfd.readouterr()
    text = out.out + out.err
    assert "1 material(s) receive it" in text and "visible surface" not in text and "outside" not in text


def _red(image):
    """Pixels (rows top first) the red decal covers: red, not the grey floor."""
    return (image[..., 0] - image[..., 1] > 0.4) & (image[..., 0] - image[..., 2] > 0.4)


def _box_bounds(projector):
    """The world x, y extent of the projector's evaluated wire box (its modifiers applied): ((x0, x1), (y0, y1))."""
    bpy.context.view_layer.update()
    evaluated = projector.evaluated_get(bpy.context.evaluated_depsgraph_get())
    corners = [evaluated.matrix_world @ Vector(c) for c in evaluated.bound_box]
    return tuple((min(c[a] for c in corners), max(c[a] for c in corners)) for a in range(2))


def _covers(image, x0, x1, y0, y1, margin=1.5 / PX):
    """The red covers the rectangle (less a pixel and a half at its edges) and nothing past it (that margin out)."""
    red = _red(image)
    inside = _region(x0 + margin, x1 - margin, y0 + margin, y1 - margin)
    return bool(red[inside].all()) and not red[~_region(x0 - margin, x1 + margin, y0 - margin, y1 + margin)].any()


@pytest.mark.parametrize("scale_mode, grows", [("SCALE_INVARIANT", (1.0, 1.0)), ("INHERIT", (2.0, 3.0))])
def test_scale_mode_decides_whether_the_projectors_scale_sizes_the_decal_and_its_box(
        floor, decal_module, registry, red_png, scale_mode, grows):
    """Unity's Scale Modes: a projector scaled (2, 3, 1.5), by its own scale and a parent's, covers what it covered
    unscaled under Scale Invariant, and under Inherit from Hierarchy twice the width and three times the height,
    with the Pivot's x offset scaled too; the wire box's evaluated bounds are where the decal is, before and
    after. The scale is set after the decal is added: the drivers and the box modifier follow it."""
    projector = decal_module.add_decal(floor, _down(), _params(registry, red_png, width=1.0, height=0.5,
                                                               pivot=(0.25, 0.0, 0.5), scale_mode=scale_mode))
    assert _covers(_shot(floor, f"decal_{scale_mode}_unscaled"), -0.25, 0.75, -0.25, 0.25)
    assert _box_bounds(projector) == (pytest.approx((-0.25, 0.75), abs=1e-5), pytest.approx((-0.25, 0.25), abs=1e-5))
    parent = bpy.data.objects.new("Parent", None)
    floor.collection.objects.link(parent)
    parent.scale = (1.0, 1.5, 1.0)
    projector.parent = parent  # the parent at the origin: the projector stays where it is
    projector.scale = (2.0, 2.0, 1.5)
    sx, sy = grows
    x0, x1, y0, y1 = 0.25 * sx - 0.5 * sx, 0.25 * sx + 0.5 * sx, -0.25 * sy, 0.25 * sy
    assert _covers(_shot(floor, f"decal_{scale_mode}_scaled"), x0, x1, y0, y1)
    assert _box_bounds(projector) == (pytest.approx((x0, x1), abs=1e-5), pytest.approx((y0, y1), abs=1e-5))
    drivers = bpy.data.objects["Floor"].data.materials[0].node_tree.animation_data.drivers
    assert drivers and all(fc.driver.is_simple_expression for fc in drivers)  # renders without the add-on


def test_pivot_moves_the_decal_and_the_box(floor, decal_module, registry, red_png):
    """Pivot is the box's centre from the projector's origin in Unity's axes (+Z forward, Blender's -Z): x and y
    move the decal and the wire box alike; z moves the box along the projection."""
    projector = decal_module.add_decal(floor, _down(), _params(registry, red_png, pivot=(0.75, -0.5, 0.25)))
    assert _covers(_shot(floor, "decal_pivot"), -0.25, 1.75, -1.0, 0.0)
    assert _box_bounds(projector) == (pytest.approx((-0.25, 1.75), abs=1e-5), pytest.approx((-1.0, 0.0), abs=1e-5))
    bpy.context.view_layer.update()
    evaluated = projector.evaluated_get(bpy.context.evaluated_depsgraph_get())
    zs = [(evaluated.matrix_world @ Vector(c)).z for c in evaluated.bound_box]
    assert (min(zs), max(zs)) == (pytest.approx(0.5 - 0.25 - 0.5), pytest.approx(0.5 - 0.25 + 0.5))


@pytest.mark.parametrize("tiling, offset, colours", [
    ((1.0, 1.0, 0.0), (0.0, 0.0, 0.0), (RED, RED, GREEN, GREEN)),  # the defaults: the image once across the box
    ((2.0, 1.0, 0.0), (0.0, 0.0, 0.0), (RED, GREEN, RED, GREEN)),  # twice
    ((2.0, 1.0, 0.0), (0.5, 0.0, 0.0), (GREEN, RED, GREEN, RED)),  # twice, moved half an image
])
def test_tiling_repeats_the_image_and_offset_moves_it(floor, decal_module, registry, red_green_png, tiling, offset,
                                                      colours):
    """The box is 2 m wide: the image (red left, green right) in four quarters of it, x from -1 to 1."""
    decal_module.add_decal(floor, _down(), _params(registry, red_green_png, tiling=tiling, offset=offset))
    image = _shot(floor, "decal_tiling")
    margin = 0.15  # off the colours' edges: a texel's filtering and a pixel
    for quarter, colour in enumerate(colours):
        x0 = -1.0 + 0.5 * quarter
        pixels = image[_region(x0 + margin, x0 + 0.5 - margin, -0.4, 0.4)]
        assert np.abs(pixels - colour).max() < 0.03, (quarter, pixels.mean(axis=0))


def test_the_new_parameters_are_in_the_registry_with_unitys_defaults(registry):
    decal = registry.get("decal")
    mode = decal.param("scale_mode")
    assert mode.type == "ENUM" and mode.default == "SCALE_INVARIANT"
    assert [c[:2] for c in mode.choices] == [("SCALE_INVARIANT", "Scale Invariant"),
                                             ("INHERIT", "Inherit from Hierarchy")]
    assert [(decal.param(p).default, decal.param(p).socket) for p in ("pivot", "tiling", "offset")] == [
        ((0.0, 0.0, 0.5), "Pivot"), ((1.0, 1.0, 0.0), "Tiling"), ((0.0, 0.0, 0.0), "Offset")]
    assert all(decal.param(p).description for p in ("scale_mode", "pivot", "tiling", "offset"))


@pytest.mark.parametrize("scale_mode, reached", [("SCALE_INVARIANT", []), ("INHERIT", ["Side"])])
def test_receivers_are_the_meshes_the_box_of_its_scale_mode_meets(floor, decal_module, registry, red_png,
                                                                 scale_mode, reached):
    """A projector placed with scale 2 on x: a plate 1.5 m to the side is outside the 2 m wide box under Scale
    Invariant, inside the 4 m one under Inherit from Hierarchy."""
    bpy.data.objects["Floor"].location.z = -5.0  # out of every box here
    _plate(floor, "Side", 0.5, (1.5, 0, 0), (0.2, 0.2, 0.8))
    bpy.context.view_layer.update()
    matrix = _down() @ Matrix.Diagonal((2.0, 1.0, 1.0, 1.0))
    projector = decal_module.add_decal(floor, matrix, _params(registry, red_png, scale_mode=scale_mode))
    assert list(projector["urp_receivers"]) == reached
