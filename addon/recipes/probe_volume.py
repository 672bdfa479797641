"""Chapter "Adaptive Probe Volumes": EEVEE light probe volumes placed, baked and switched the APV way.

- **Placement in seconds.** Applying fits one global volume to the scene's (or the selection's) bounds at an
  APV probe spacing (1, 3, 9, 27 or 81 m): each axis gets ceil(size / spacing) + 1 probes, and the volume spans
  spacing × probes, so the probes (at its cell centres) span spacing × (probes - 1), covering the bounds.
  **Add Local Probe Volume** puts a denser one around the selection (the e-book's tent). **Adaptive Placement**
  adds nested local volumes where the geometry is dense (APV's bricks, e-book l. 1336: "Probes are at their
  densest where there is the most geometry"), down to Local Spacing.
- **Lighting scenarios.** Every volume exists once per scenario (Day, Night), same placement. Lights and
  worlds may belong to a scenario (the ``urp_scenario`` property on a light; the scene's
  ``urp_scenario_world_<ID>`` names a world); the rest light every scenario. The active scenario shows its
  volumes, lights and world; the others are hidden, their bakes kept.
- **Scenario blending.** Blend above 0 renders a second view layer that sees only Blend Target's volumes
  (each scenario's volumes in a collection of their own, the other's excluded there) and mixes it into the
  render by the factor in the compositor; EEVEE samples one volume per point, so two overlapping ones do not sum.
- **Rendering Layers.** Up to four masks, the child collections of one collection: per mask a view layer in
  which only the local volumes around its objects render and the other masks' objects are holdouts, laid
  under the main render by Alpha Over, so each mask's surfaces take light from its own probes only.
- **Bake** bakes every scenario's volumes under its own lighting, into copies, swapped in at the end: Esc
  keeps the previous bake. **Clear Baked Data** frees them.

What it does in Blender: addon/impl/probe_volume.py; its operators: addon/impl/probe_volume_tools.py.
"""

from __future__ import annotations

import math

from ..registry import Param, Recipe, register_recipe

CHAPTER = "Adaptive Probe Volumes"
KIND_KEY = "urp_probe_volume"  # on our volumes: GLOBAL or LOCAL
SCENARIO_KEY = "urp_scenario"  # on our volumes and on lights: the scenario they belong to
ACTIVE_KEY = "urp_active_scenario"  # on the scene
WORLD_KEY = "urp_scenario_world_"  # + scenario id, on the scene: the name of that scenario's world
ROLE_KEY = "urp_probe_role"  # on what scenario blending adds: SCENARIO_ROLE, BLEND_LAYER_ROLE, MIX_ROLE, LAYERS_ROLE
SCENARIO_ROLE, BLEND_LAYER_ROLE, MIX_ROLE, LAYERS_ROLE = "SCENARIO", "BLEND_LAYER", "MIX", "LAYERS"
BLEND_LAYER = "URP Probe Blend"  # the view layer that sees Blend Target's volumes
SCENARIO_COLLECTION = "URP Probe Volumes"  # + " [<scenario label>]": a scenario's volumes while blending
MASK_ROLE, MASK_LAYER_ROLE, OVER_ROLE = "MASK", "MASK_LAYER", "OVER"  # what Rendering Layers adds
MASK_KEY = "urp_probe_mask"  # on a mask's volume collection and view layer: the mask's collection ("" the rest)
MASK_LAYER = "URP Probe Mask"  # + " <mask name>": the view layer rendering a mask's objects
MAX_MASKS = 4  # Unity: up to four Rendering Layer masks for APV
SCENARIOS = (("DAY", "Day", "The day lighting: the sun and a bright sky (Unity: a Lighting Scenario asset)"),
             ("NIGHT", "Night", "The night lighting: lamps and a dark sky (Unity: a second Lighting Scenario)"))
SPACINGS = tuple((f"{s}M", f"{s} m", f"A probe every {s} m (Unity: APV probe spacing {s} m)") for s in (1, 3, 9, 27, 81))
LEAK_REDUCTION = (
    ("NONE", "None", "EEVEE's own sampling bias"),
    ("VALIDITY_NORMAL", "Validity and Normal Based",
     "Probes that see back faces are left out and replaced by their valid neighbours, samples move along "
     "the normal and no probe behind a surface is used (Unity: Leak Reduction Mode, Validity and Normal Based)"),
)
DEBUG_VIEWS = (
    ("NONE", "None", "No debug view"),
    ("PROBES", "Probes", "The active scenario's probes, coloured by validity: green where a probe sees no back "
     "faces, red where it sees more than the Validity Threshold's share (Unity: Display Probes)"),
    ("SAMPLING", "Probe Sampling", "The probes the 3D cursor's point samples, bright by their trilinear "
     "weight, the rest dim (Unity: Debug Probe Sampling)"),
)
DEBUG_COLLECTION = "URP Probe Debug"
VOLUME_NAMES = {"GLOBAL": "URP Probe Volume", "LOCAL": "URP Local Probe Volume"}
TAG_KEY = "urp_volume_tag"  # on our volumes: "" for the global one, " <n>" for the n-th local one
ADAPTIVE_KEY = "urp_adaptive_spacing"  # on the local volumes Adaptive Placement made: their probe spacing (m)
ADAPTIVE_DENSITY = 1.5  # a cell subdivides where its surfaces' area passes this many of its faces (a flat floor: 1)
ADAPTIVE_MAX_BOXES = 6  # local volumes per level after the box merge (EEVEE renders at most 63 volumes)


# ------------------------------------------------------------------------------------------------ placement


def fit(low, high, spacing):
    """(centre, half extent, probes per axis) of a volume whose probes, spacing apart at its cell centres,
    cover the box from ``low`` to ``high``."""
    probes = [max(2, math.ceil((b - a) / spacing - 1e-6) + 1) for a, b in zip(low, high)]
    centre = [(a + b) / 2 for a, b in zip(low, high)]
    half = [spacing * n / 2 for n in probes]
    return centre, half, probes


def fit_walls(low, high, spacing):
    """(centre, half extent, probes per axis) of a volume for an enclosure whose walls' middles lie at ``low`` and
    ``high``: a probe on each wall's plane, at most ``spacing`` apart between them (the spacing shrinks so both
    planes get probes), and one more layer beyond each wall. EEVEE finds the boundary probes inside the walls
    invalid and fills them from the room's side (the APV's Probe Adjustment Volume, done by placement), so no
    probe outside lights the room; and every inner face lies more than a probe and a half inside the volume's
    bounds, past the band where EEVEE dithers between a volume and the one around it (its leak)."""
    inner = [max(2, math.ceil((b - a) / spacing - 1e-6) + 1) for a, b in zip(low, high)]
    step = [(b - a) / (n - 1) if b > a else spacing for a, b, n in zip(low, high, inner)]
    centre = [(a + b) / 2 for a, b in zip(low, high)]
    probes = [n + 2 for n in inner]
    return centre, [d * n / 2 for d, n in zip(step, probes)], probes


PROBE_VOLUME = register_recipe(
    Recipe(
        "probe_volume",
        "Probe Volume",
        f"{CHAPTER} > Using APVs in a scene",
        "A global light probe volume fitted to the scene at an APV probe spacing, denser local volumes, the "
        "APV fixes on EEVEE's settings, Day and Night scenarios baked side by side (Unity: Adaptive Probe "
        "Volumes with Lighting Scenarios)",
        ("eevee", "cycles"),
        technique=("EEVEE light probe volumes fitted to the scene, local volumes in a "
                   "room's walls, a baked set per scenario"),
        impl="probe_volume",
        tools="probe_volume_tools",
        extra_params=(
            Param("spacing", "Probe Spacing", "ENUM", "3M", choices=SPACINGS,
                  description="Distance between probes of the global volume (Unity: Min/Max Probe Spacing)"),
            Param("recalculate", "Recalculate Positions", "BOOL", False,
                  description="Fit the global volume again even if it exists (drops its bake); off, existing "
                  "volumes stay where they are, so switching scenario or settings keeps the bake (Unity: "
                  "Probe Positions, Don't Recalculate)"),
            Param("fit", "Fit To", "ENUM", "SCENE",
                  choices=(("SCENE", "Scene", "The bounds of every renderable mesh in the scene"),
                           ("SELECTION", "Selection", "The bounds of the selected meshes")),
                  description="What the global volume covers"),
            Param("local_spacing", "Local Spacing", "ENUM", "1M", choices=SPACINGS[:3],
                  description="Probe spacing of Add Local Probe Volume (Unity: a Local APV with Override Probe "
                  "Spacing, e.g. 1-9 m around the tent)"),
            Param("adaptive", "Adaptive Placement", "BOOL", False,
                  description="Also place denser local volumes where the geometry is dense, nested from Probe "
                  "Spacing down to Local Spacing, each level 3 times finer; refitted at every apply, removed by "
                  "Clear (Unity: APV's brick subdivision, probes densest where the most geometry is)"),
            Param("scenario", "Scenario", "ENUM", "DAY", choices=SCENARIOS,
                  description="The lighting scenario shown; switching needs no bake (Unity: the active "
                  "Lighting Scenario)"),
            Param("blend", "Scenario Blend", "FLOAT", 0.0, min=0.0, max=1.0, subtype="FACTOR",
                  description="Renders the baked probes between Scenario (0) and Blend Target (1), with "
                  "Scenario's lights and world; 0 adds nothing (Unity: Scenario Blending Factor)"),
            Param("blend_to", "Blend Target", "ENUM", "NIGHT", choices=SCENARIOS,
                  description="The scenario Scenario Blend blends towards (Unity: Scenario Blend Target)"),
            Param("rendering_layers", "Rendering Layers", "COLLECTION", "",
                  description="A collection whose child collections (at most four) are masks: each one's objects "
                  "take light only from the local probe volumes around them, everything else only from the rest "
                  "(Unity: APV Rendering Layer Masks)"),
            Param("debug", "Debug View", "ENUM", "NONE", choices=DEBUG_VIEWS,
                  description="Shows the probes in the viewport (EEVEE's Display Data) and, for renders, small "
                  "emissive spheres at the probe positions (Unity: Rendering Debugger > Probe Volumes)"),
            Param("validity_threshold", "Validity Threshold", "FLOAT", 0.75, min=0.0, max=1.0, subtype="FACTOR",
                  description="Probes seeing more back faces than this share are invalid and replaced by their "
                  "neighbours (Unity: Dilation Validity Threshold 0.75; EEVEE: Validity Threshold)"),
            Param("dilation", "Dilation", "BOOL", True,
                  description="Fill invalid probes from valid neighbours (Unity: Enable Dilation)"),
            Param("dilation_threshold", "Dilation Threshold", "FLOAT", 0.5, min=0.0, max=1.0, subtype="FACTOR",
                  description="Probes below this validity take their neighbours' light (EEVEE: Dilation "
                  "Threshold)"),
            Param("dilation_radius", "Dilation Distance", "FLOAT", 1.0, min=0.0, max=5.0,
                  description="How far, in probes, dilation looks for valid neighbours (Unity: Search Radius)"),
            Param("virtual_offset", "Virtual Offset", "FLOAT", 0.05, min=0.0, max=1.0, subtype="DISTANCE",
                  description="Moves probes caught inside geometry out of it, by this much past the surface "
                  "(Unity: Virtual Offset; EEVEE: Surface Offset, and twice it as Search Distance)"),
            Param("normal_bias", "Normal Bias", "FLOAT", 0.3, min=0.0, max=1.0,
                  description="Moves the sampling point along the surface normal (Unity: Normal Bias)"),
            Param("view_bias", "View Bias", "FLOAT", 0.0, min=0.0, max=1.0,
                  description="Moves the sampling point towards the camera (Unity: View Bias)"),
            Param("leak_reduction", "Leak Reduction", "ENUM", "VALIDITY_NORMAL", choices=LEAK_REDUCTION,
                  description="Against light leaking through walls (Unity: Leak Reduction Mode)"),
            Param("sky_occlusion", "Sky Occlusion", "BOOL", True,
                  description="Bake how much of the sky each probe sees and light with the world as it is when "
                  "rendered, so a changed sky needs no new bake (Unity: Sky Occlusion; EEVEE: Capture World off). "
                  "Off: the sky's light is baked into the probes (Capture World on)"),
            Param("samples", "Bake Samples", "INT", 128, min=1, max=16384,
                  description="Rays per probe when baking: more is smoother and slower"),
            Param("bake_selected", "Only Selected", "BOOL", False,
                  description="Bake only the selected probe volumes (in every scenario)"),
        ),
        target="SCENE",
    )
)
