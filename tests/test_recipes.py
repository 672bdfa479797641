"""Every recipe in the registry, found by itself: its demo renders to a non-flat image matching its reference in
each engine it lists, its groups build idempotently, and its saved demo renders the same without the add-on.
Its pictures pass the gallery's checks (scripts/build_demos.py: neither flat nor clipped, a subject meant to be
whole inside the frame) and its EEVEE and Cycles pictures agree, block by block (where an engine cannot,
build_demos.DIFFER says why and bounds the difference).

A new recipe gets these tests without editing this file. Each costs a group build, one 128 x 72 render per engine
in the add-on-free process and one Cycles render here (docs/performance.md has the suite's times).
Only the demos the selected tests need are built: `-k toon_simple` builds, renders and re-renders toon_simple's
alone (`-k toon_simple-cycles` one engine of it).

    UPDATE=1 scripts/suite.sh 5.3 tests/test_recipes.py               rewrites the reference images on purpose
    UPDATE=1 scripts/suite.sh 5.3 tests/test_recipes.py -k vignette   only vignette's

Nothing else writes one: a missing reference image fails its test, with the command that writes it.

The references in tests/reference/ are rendered on the current release (REFERENCE_VERSION). Where another
supported version really renders a demo differently (Cycles' sampling pattern changed after 4.5, EEVEE changed
between releases), its own image lies in tests/reference/<version>/ and tests/reference/README.md says why; the
tolerance is the same everywhere. On another version, UPDATE=1 writes an image of its own only where the
current release's does not match, and removes one that is no longer needed.
"""

import os
import pathlib

import bpy
import numpy as np
import OpenImageIO as oiio
import pytest

import build_demos
import helpers
from conftest import RECIPE_ENGINES, RECIPE_IDS

REFERENCE = pathlib.Path(__file__).parent / "reference"
REFERENCE_VERSION = "5.3"  # the release the shared references are rendered on (the README's test platform)
VERSION = "{}.{}".format(*bpy.app.version[:2])
SIZE = (128, 72)
# Samples of the demo renders. EEVEE's cost on llvmpipe (no GPU) is per sample, about 10x a whole Cycles render
# here: 2 samples (was 8) keep its anti-aliasing and soft shadows jittered once, and the checks read 8 x 8 blocks.
CYCLES_SAMPLES, EEVEE_SAMPLES = 16, 2
FAIL = 0.06  # per channel, display values
FAIL_PERCENT = 1.5


# The engine each demo also renders here, with the add-on, so that "renders the same without the add-on" is checked
# in it: Cycles where the recipe lists it (a whole Cycles demo render costs a fraction of an EEVEE one on llvmpipe).
WITNESS = "cycles"


class Demos:
    """Demos built on demand, once per recipe (cached by id): built here and saved, then rendered in a fresh process
    without the add-on in every engine the tests ask for (the pictures a farm or a colleague gets from the saved
    file, which the references, the picture checks and the engine agreement read), and rendered here, with the
    add-on, in one engine only (``WITNESS``) to check that the two agree: what a file needs of the add-on (its node
    groups, drivers, packed images, handlers) is the same for both engines, and each engine's own look is checked
    against the references. Rendering every engine in both processes cost 20 EEVEE renders more.

    The add-on-free process is one for every demo (EEVEE compiles its shaders once there), started before the first
    build: each file goes to it as soon as it is saved, so it renders one while this process builds the next. Without
    a re-render test selected (`-k toon_simple-eevee`) no such process starts and every engine renders here."""

    def __init__(self, registry, applying, out):
        self.registry, self.applying, self.out = registry, applying, out
        self.rendered = {}  # (recipe id, engine) -> image rendered here, with the add-on
        self.blends = {}  # recipe id -> saved .blend
        self.runs = {}  # recipe id -> the add-on-free process that re-rendered its saved file
        self.engines = {}  # recipe id -> the engines its tests ask for
        self.away = {}  # recipe id -> the engines the add-on-free process renders and this one does not
        self.pending = None  # (helpers.Reopener, recipe ids handed to it) while it takes files

    def start(self):
        """Start the add-on-free process that re-renders each saved file handed to it."""
        self.pending = helpers.Reopener(self.out), []

    def hand_over(self, recipe_id):
        """Give the process a saved demo to render (one that has died fails that demo's test when finished)."""
        reopener, batch = self.pending
        batch.append(recipe_id)
        reopener.add(self.blends[recipe_id], self.engines[recipe_id])

    def finish(self):
        """Wait for the process to render what it was handed; its result becomes those recipes' run."""
        if self.pending is None:
            return
        reopener, batch = self.pending
        self.pending = None
        self.runs.update(dict.fromkeys(batch, reopener.finish()))

    def build(self, recipe_id):
        if recipe_id in self.blends:
            return
        recipe = self.registry.get(recipe_id)
        engines = [e for e in recipe.engines if e in self.engines.get(recipe_id, recipe.engines)]
        self.engines[recipe_id] = engines
        bpy.ops.wm.read_homefile(use_empty=True)
        scene = bpy.context.scene
        blend = self.out / f"{recipe.id}.blend"
        bpy.ops.wm.save_as_mainfile(filepath=str(blend))  # saved first, as the gallery does: bakes go next to it
        self.applying.build_demo(recipe, scene, recipe.resolve())
        scene.render.resolution_x, scene.render.resolution_y = SIZE
        scene.render.resolution_percentage = 100
        scene.cycles.samples = CYCLES_SAMPLES
        scene.cycles.use_denoising = False
        scene.cycles.seed = 0
        scene.eevee.taa_render_samples = EEVEE_SAMPLES
        for ob in scene.objects:  # EEVEE's shadows at the tests' size, as helpers.render's (helpers.SHADOW_LIMIT)
            if ob.type == "LIGHT" and hasattr(ob.data, "shadow_maximum_resolution"):
                ob.data.shadow_maximum_resolution = max(ob.data.shadow_maximum_resolution, helpers.SHADOW_LIMIT)
        scene.render.image_settings.file_format = "PNG"
        scene.render.use_file_extension = False
        bpy.ops.wm.save_as_mainfile(filepath=str(blend))  # as it will render: handed over before rendering here
        blend.with_suffix(".blend1").unlink(missing_ok=True)  # the first save's backup
        self.blends[recipe.id] = blend
        here = engines
        if self.pending is not None:
            self.hand_over(recipe.id)
            here = [WITNESS] if WITNESS in engines else engines[:1]
            self.away[recipe.id] = [e for e in engines if e not in here]
        for engine in here:
            scene.render.engine = helpers.ENGINES[engine]
            scene.render.filepath = str(self.out / f"{recipe.id}_{engine}.png")
            bpy.ops.render.render(write_still=True)
            self.rendered[recipe.id, engine] = pathlib.Path(scene.render.filepath)
        bpy.ops.wm.read_homefile(use_empty=True)

    def image(self, recipe_id, engine):
        """The demo's picture in ``engine``: rendered here, or by the add-on-free process (waited for)."""
        if engine in self.away.get(recipe_id, ()):
            run, image = self.reopened(recipe_id, engine)
            if not image.exists():
                pytest.fail(f"the add-on-free process rendered no {engine} picture of {recipe_id} (exit status "
                            f"{run.returncode}):\n{run.stdout[-3000:]}", pytrace=False)
            return image
        if (recipe_id, engine) not in self.rendered:  # a test the fixture did not see coming: build it now
            self.engines[recipe_id] = [*self.engines.get(recipe_id, []), engine]
            self.blends.pop(recipe_id, None)
            self.runs.pop(recipe_id, None)
            self.away.pop(recipe_id, None)
            self.build(recipe_id)
        return self.rendered[recipe_id, engine]

    def reopened(self, recipe_id, engine):
        """(the add-on-free process, its image of the saved demo): waits for the process the files went to, or
        re-renders in a new one every saved demo that none rendered yet (a demo built after it finished)."""
        if recipe_id not in self.blends:
            self.image(recipe_id, engine)
        if recipe_id not in self.runs:
            self.finish()
        if recipe_id not in self.runs:
            self.start()
            for i in [i for i in self.blends if i not in self.runs]:
                self.hand_over(i)
            self.finish()
        return self.runs[recipe_id], self.out / f"reopened_{recipe_id}_{engine}.png"


@pytest.fixture(scope="session")
def demos(request, urp, registry, applying, tmp_path_factory):
    """The demos of the recipes (and engines) that the selected tests ask for, and only those: `-k toon_simple`
    builds and renders toon_simple's alone. Built here, before the first test that uses them, as before, while the
    add-on-free process re-renders each saved file (started first when a selected test re-renders one)."""
    cache = Demos(registry, applying, tmp_path_factory.mktemp("demos"))
    reopening = False
    for item in request.session.items:
        params = getattr(getattr(item, "callspec", None), "params", {})
        if "demos" in getattr(item, "fixturenames", ()) and "recipe_id" in params:
            engines = cache.engines.setdefault(params["recipe_id"], [])
            wanted = [params["engine"]] if "engine" in params else registry.get(params["recipe_id"]).engines
            engines += [e for e in wanted if e not in engines]
            reopening = reopening or item.originalname == "test_saved_demo_renders_the_same_without_the_addon"
    if reopening:
        cache.start()
    try:
        for recipe_id in list(cache.engines):
            cache.build(recipe_id)
    except BaseException:
        cache.finish()
        raise
    yield cache
    cache.finish()


def update_command(recipe_id, engine, version=REFERENCE_VERSION):
    """The command that rewrites one reference on `version`: `-k <recipe>-<engine>` (the tests' id) selects that
    image's tests alone, where a bare recipe id may match another recipe too (flocking: flocking_skinned)."""
    return f"UPDATE=1 scripts/suite.sh {version} tests/test_recipes.py -k {recipe_id}-{engine}"


def _compare(a, b, fail=FAIL):
    return oiio.ImageBufAlgo.compare(oiio.ImageBuf(str(a)), oiio.ImageBuf(str(b)), fail, fail)


def _matches(image, reference) -> bool:
    return _compare(image, reference).nfail <= FAIL_PERCENT / 100 * SIZE[0] * SIZE[1]


@pytest.mark.parametrize("recipe_id, engine", RECIPE_ENGINES)
def test_demo_renders_and_matches_reference(demos, recipe_id, engine):
    image = demos.image(recipe_id, engine)
    pixels = helpers.read(image)[..., :3]
    assert pixels.std() > 0.02 and np.unique(np.round(pixels, 2).reshape(-1, 3), axis=0).shape[0] > 8, \
        "the demo renders a flat image"
    name = f"{recipe_id}_{engine}.png"
    shared, own = REFERENCE / name, REFERENCE / VERSION / name
    reference = own if own.exists() and VERSION != REFERENCE_VERSION else shared
    if os.environ.get("UPDATE") == "1":
        if VERSION == REFERENCE_VERSION or not shared.exists():
            oiio.ImageBuf(str(image)).write(str(shared))
            pytest.skip(f"wrote {shared.name}")
        if _matches(image, shared):
            own.unlink(missing_ok=True)
            pytest.skip(f"{name} matches the {REFERENCE_VERSION} reference on {VERSION}: no image of its own")
        own.parent.mkdir(exist_ok=True)
        oiio.ImageBuf(str(image)).write(str(own))
        pytest.skip(f"wrote {VERSION}/{name}: say why in tests/reference/README.md")
    if not shared.exists():
        pytest.fail(f"missing reference tests/reference/{name}: write it with "
                    f"`{update_command(recipe_id, engine)}`, look at it, and commit it", pytrace=False)
    result = _compare(image, reference)
    assert _matches(image, reference), (
        f"{result.nfail} pixels differ by more than {FAIL} (max {result.maxerror:.3f}); "
        f"if the change is intended, run `{update_command(recipe_id, engine, VERSION)}`"
    )


@pytest.mark.parametrize("recipe_id", RECIPE_IDS)
def test_saved_demo_renders_the_same_without_the_addon(demos, registry, recipe_id):
    """The saved demo, reopened in a process without the add-on, renders every engine the recipe lists, and in the
    witness engine (rendered here too, with the add-on) the same picture."""
    engines = registry.get(recipe_id).engines
    engine = WITNESS if WITNESS in engines else engines[0]
    here = demos.image(recipe_id, engine)
    run, reopened = demos.reopened(recipe_id, engine)
    line = next((line for line in run.stdout.splitlines()
                 if line.startswith(f"RENDERED {demos.blends[recipe_id]} ")), "")
    assert run.returncode == 0 and line.split()[2].split(",") == demos.engines[recipe_id], \
        run.stdout[-2000:] + run.stderr[-2000:]
    result = _compare(reopened, here, 0.02)
    # Blender's render tests: per-pixel threshold, and at most 1 % of the pixels over it.
    assert result.nfail <= 0.01 * SIZE[0] * SIZE[1], (result.nfail, result.maxerror)


@pytest.mark.parametrize("recipe_id", RECIPE_IDS)
def test_groups_build_once_and_again_change_nothing(fresh, registry, builder, recipe_id):
    specs = registry.get(recipe_id).groups()
    first = builder.build_all(specs)
    state = [(g.as_pointer(), builder.fingerprint(g), len(g.nodes)) for g in first]
    names = sorted(bpy.data.node_groups.keys())
    second = builder.build_all(specs)
    assert [(g.as_pointer(), builder.fingerprint(g), len(g.nodes)) for g in second] == state
    assert sorted(bpy.data.node_groups.keys()) == names
    assert all(builder.status(g, s) == "current" for g, s in zip(second, specs))
    [builder.build(s, force=True) for s in specs]  # a forced rebuild reuses the datablocks too
    assert sorted(bpy.data.node_groups.keys()) == names


@pytest.mark.parametrize("recipe_id, engine", RECIPE_ENGINES)
def test_demo_is_neither_flat_nor_clipped_and_keeps_its_subject_whole(demos, recipe_id, engine):
    rgb = build_demos.pixels(demos.image(recipe_id, engine))
    assert build_demos.problems(rgb, recipe_id) == []


BOTH = [r for r in RECIPE_IDS if {"eevee", "cycles"} <= {e for i, e in RECIPE_ENGINES if i == r}]


@pytest.mark.parametrize("recipe_id", BOTH)
def test_engines_agree_on_the_demo(demos, recipe_id):
    """EEVEE's and Cycles' pictures of the demo, 16 x 9 blocks of 8 x 8 pixels: the mean |difference| of the blocks'
    colours and the largest within build_demos.AGREE; where an engine cannot agree (build_demos.DIFFER, with the
    reason), within that demo's own looser bound."""
    eevee, cycles = (build_demos.pixels(demos.image(recipe_id, e)) for e in ("eevee", "cycles"))
    difference = build_demos.engine_difference(eevee, cycles)
    print(f"{recipe_id}: EEVEE/Cycles mean |difference| {difference[0]:.3f}, largest {difference[1]:.3f}")
    assert build_demos.engines_agree(difference, recipe_id), (difference, build_demos.DIFFER.get(recipe_id))
