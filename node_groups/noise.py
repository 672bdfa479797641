"""Node groups of the "Procedural noise" chapter's comparison: Shader Graph's Gradient, Simple and Voronoi noise
and fBm, each with Frequency, Amplitude, Octaves and Lacunarity.

Octaves are summed with half the amplitude each time (roughness 0.5) at Lacunarity times the frequency, and the
sum is normalised back to the first octave's range, as Blender's own fractal noise does.
"""

from .spec import GroupSpec, Node, Socket, math_node

SIMPLE_OCTAVES = 4  # octaves the value noise can sum (shader nodes have no loops): Unity's Simple Noise uses 3


def _inputs(octaves=1, frequency=5.0):
    return [
        Socket("Vector", "VECTOR", default=(0.0, 0.0, 0.0), hide_value=True,
               description="Where to sample the noise (e.g. Texture Coordinate > Object)"),
        Socket("Frequency", "FLOAT", default=frequency, min=0.0, max=1000.0,
               description="Features per unit (Shader Graph: Scale)"),
        Socket("Amplitude", "FLOAT", default=1.0, min=0.0, max=100.0, description="Multiplies the result"),
        Socket("Octaves", "INT", default=octaves, min=1, max=16,
               description="Layers of detail, each at Lacunarity times the frequency and half the amplitude"),
        Socket("Lacunarity", "FLOAT", default=2.0, min=1.0, max=8.0,
               description="Frequency ratio between octaves"),
    ]


def _blender_fractal(name, description, texture, output, octaves, props):
    """A group around one of Blender's fractal textures (Noise or Voronoi), which take octaves as Detail."""
    return GroupSpec(
        name=name,
        tree_type="ShaderNodeTree",
        version=1,
        description=description,
        inputs=_inputs(octaves),
        outputs=[Socket("Value", "FLOAT")],
        nodes={
            "detail": math_node("SUBTRACT", "Octaves - 1", Value_001=1.0),
            "noise": Node(texture, props=props, inputs={"Roughness": 0.5}),
            "amplitude": math_node("MULTIPLY", "× Amplitude"),
        },
        links=[
            ("in:Vector", "noise:Vector"),
            ("in:Frequency", "noise:Scale"),
            ("in:Octaves", "detail:Value"),
            ("detail:Value", "noise:Detail"),
            ("in:Lacunarity", "noise:Lacunarity"),
            (f"noise:{output}", "amplitude:Value"),
            ("in:Amplitude", "amplitude:Value_001"),
            ("amplitude:Value", "out:Value"),
        ],
    )


def gradient_noise() -> GroupSpec:
    """Gradient (Perlin) noise, 0..1 (Shader Graph: Gradient Noise)."""
    return _blender_fractal("URP Gradient Noise", "Gradient (Perlin) noise, 0..1 (Shader Graph: Gradient Noise)",
                            "ShaderNodeTexNoise", "Fac", 1,
                            {"noise_dimensions": "3D", "noise_type": "FBM", "normalize": True})


def fbm_noise() -> GroupSpec:
    """Fractal Brownian motion: six octaves of gradient noise by default."""
    spec = _blender_fractal("URP fBm Noise", "Fractal Brownian motion: octaves of gradient noise, 0..1",
                            "ShaderNodeTexNoise", "Fac", 6,
                            {"noise_dimensions": "3D", "noise_type": "FBM", "normalize": True})
    return spec


def voronoi_noise() -> GroupSpec:
    """Voronoi / Worley noise: distance to the nearest cell point (Shader Graph: Voronoi, Out)."""
    return _blender_fractal("URP Voronoi Noise", "Voronoi (Worley) noise: the distance to the nearest cell point",
                            "ShaderNodeTexVoronoi", "Distance", 1,
                            {"voronoi_dimensions": "3D", "feature": "F1", "distance": "EUCLIDEAN", "normalize": True})


def value_noise_octave() -> GroupSpec:
    """One octave of value noise: random values at the integer lattice, smoothstep-interpolated (Shader Graph's
    Simple Noise builds on the same)."""
    nodes = {
        "cell": Node("ShaderNodeVectorMath", label="floor", props={"operation": "FLOOR"}),
        "frac": Node("ShaderNodeVectorMath", label="fract", props={"operation": "FRACTION"}),
        "edge": Node("ShaderNodeVectorMath", label="3 - 2f", props={"operation": "MULTIPLY_ADD"},
                     inputs={"Vector_001": (-2.0, -2.0, -2.0), "Vector_002": (3.0, 3.0, 3.0)}),
        "ff": Node("ShaderNodeVectorMath", label="f²", props={"operation": "MULTIPLY"}),
        "smooth": Node("ShaderNodeVectorMath", label="f² (3 - 2f)", props={"operation": "MULTIPLY"}),
        "t": Node("ShaderNodeSeparateXYZ", label="Blend"),
        "bottom": Node("ShaderNodeMix", label="Bottom edge", props={"data_type": "FLOAT"}),
        "top": Node("ShaderNodeMix", label="Top edge", props={"data_type": "FLOAT"}),
        "value": Node("ShaderNodeMix", label="Between edges", props={"data_type": "FLOAT"}),
    }
    links = [
        ("in:Vector", "cell:Vector"),
        ("in:Vector", "frac:Vector"),
        ("frac:Vector", "edge:Vector"),
        ("frac:Vector", "ff:Vector"),
        ("frac:Vector", "ff:Vector_001"),
        ("ff:Vector", "smooth:Vector"),
        ("edge:Vector", "smooth:Vector_001"),
        ("smooth:Vector", "t:Vector"),
        ("t:X", "bottom:Factor_Float"),
        ("t:X", "top:Factor_Float"),
        ("t:Y", "value:Factor_Float"),
        ("bottom:Result_Float", "value:A_Float"),
        ("top:Result_Float", "value:B_Float"),
        ("value:Result_Float", "out:Value"),
    ]
    for key, offset, target in (("c00", (0, 0, 0), "bottom:A_Float"), ("c10", (1, 0, 0), "bottom:B_Float"),
                                ("c01", (0, 1, 0), "top:A_Float"), ("c11", (1, 1, 0), "top:B_Float")):
        nodes[f"{key}_at"] = Node("ShaderNodeVectorMath", label=f"cell + {offset[:2]}", props={"operation": "ADD"},
                                  inputs={"Vector_001": tuple(float(v) for v in offset)})
        nodes[key] = Node("ShaderNodeTexWhiteNoise", label=f"Random at {offset[:2]}",
                          props={"noise_dimensions": "3D"})
        links += [("cell:Vector", f"{key}_at:Vector"), (f"{key}_at:Vector", f"{key}:Vector"),
                  (f"{key}:Value", target)]
    return GroupSpec(
        name="URP Value Noise Octave",
        tree_type="ShaderNodeTree",
        version=1,
        description="One octave of value noise on the XY plane, 0..1",
        inputs=[Socket("Vector", "VECTOR", default=(0.0, 0.0, 0.0), hide_value=True)],
        outputs=[Socket("Value", "FLOAT")],
        nodes=nodes,
        links=links,
    )


def simple_noise() -> GroupSpec:
    """Value noise with up to SIMPLE_OCTAVES octaves (Shader Graph: Simple Noise): octave k at Frequency ×
    Lacunarity^k with weight 0.5^k while k < Octaves, the sum divided by the weights used."""
    nodes = {"amplitude": math_node("MULTIPLY", "× Amplitude"), "total": math_node("DIVIDE", "Normalise")}
    links = [("in:Amplitude", "amplitude:Value_001"), ("total:Value", "amplitude:Value"),
             ("amplitude:Value", "out:Value")]
    previous_sum = previous_weight = None
    for k in range(SIMPLE_OCTAVES):
        nodes[f"freq{k}"] = math_node("MULTIPLY", f"Frequency × Lacunarity^{k}")
        nodes[f"lac{k}"] = math_node("POWER", f"Lacunarity^{k}", Value_001=float(k))
        nodes[f"p{k}"] = Node("ShaderNodeVectorMath", label=f"Octave {k} position", props={"operation": "SCALE"})
        nodes[f"oct{k}"] = Node("ShaderNodeGroup", label=f"Octave {k}", group=value_noise_octave)
        nodes[f"on{k}"] = math_node("GREATER_THAN", f"Octaves > {k}", Value_001=float(k))
        nodes[f"w{k}"] = math_node("MULTIPLY", f"weight 0.5^{k}", Value_001=0.5**k)
        nodes[f"wv{k}"] = math_node("MULTIPLY", f"value × weight {k}")
        links += [("in:Lacunarity", f"lac{k}:Value"), ("in:Frequency", f"freq{k}:Value"),
                  (f"lac{k}:Value", f"freq{k}:Value_001"), ("in:Vector", f"p{k}:Vector"),
                  (f"freq{k}:Value", f"p{k}:Scale"), (f"p{k}:Vector", f"oct{k}:Vector"),
                  ("in:Octaves", f"on{k}:Value"), (f"on{k}:Value", f"w{k}:Value"),
                  (f"oct{k}:Value", f"wv{k}:Value"), (f"w{k}:Value", f"wv{k}:Value_001")]
        if previous_sum is None:
            previous_sum, previous_weight = f"wv{k}:Value", f"w{k}:Value"
        else:
            nodes[f"sum{k}"] = math_node("ADD", f"sum to {k}")
            nodes[f"wsum{k}"] = math_node("ADD", f"weights to {k}")
            links += [(previous_sum, f"sum{k}:Value"), (f"wv{k}:Value", f"sum{k}:Value_001"),
                      (previous_weight, f"wsum{k}:Value"), (f"w{k}:Value", f"wsum{k}:Value_001")]
            previous_sum, previous_weight = f"sum{k}:Value", f"wsum{k}:Value"
    links += [(previous_sum, "total:Value"), (previous_weight, "total:Value_001")]
    return GroupSpec(
        name="URP Simple Noise",
        tree_type="ShaderNodeTree",
        version=1,
        description=f"Value noise, 0..1, up to {SIMPLE_OCTAVES} octaves (Shader Graph: Simple Noise)",
        inputs=_inputs(3)[:3] + [Socket("Octaves", "INT", default=3, min=1, max=SIMPLE_OCTAVES,
                                        description=f"Layers of detail, up to {SIMPLE_OCTAVES}"),
                                 _inputs()[4]],
        outputs=[Socket("Value", "FLOAT")],
        nodes=nodes,
        links=links,
    )


KINDS = {  # the recipe's choice -> (label, spec factory)
    "GRADIENT": ("Gradient", gradient_noise),
    "SIMPLE": ("Simple (value)", simple_noise),
    "VORONOI": ("Voronoi", voronoi_noise),
    "FBM": ("fBm", fbm_noise),
}
