"""Node groups of the "Procedural noise" chapter's comparison (e-book, Types of procedural noise): Gradient
(Perlin), Simplex and Voronoi noise and fBm, each with Frequency, Amplitude, Octaves, Lacunarity and Gain, each in
3D and 2D (Blender's Noise Texture's Dimensions: 2D reads the vector's X and Y and ignores Z).

Octaves are summed at Lacunarity times the frequency and Gain times the amplitude of the octave before (Blender's
Roughness; the e-book's musgraveFbm multiplies its amplitude by Lacunarity^-dimension, which is this gain), and
the sum is divided by the amplitudes summed, back to the first octave's range, as Blender's normalised fractal
noise does.

Simplex noise is built from math nodes, as Stefan Gustavson's "Simplex noise demystified" (2005) describes Ken
Perlin's: skew to the simplex grid, find the simplex (a triangle, a tetrahedron), sum its corners' contributions
(r0² - |d|²)^4 (g · d), r0² = 0.5 in 2D and 0.6 in 3D, scaled by 70 (2D) and 32 (3D) to about -1..1. The corner
gradients are the paper's twelve, (±1, ±1, 0), (±1, 0, ±1), (0, ±1, ±1), picked by a hash of the corner's
integer coordinates made of the permutation polynomial (34x² + x) mod 289 (a permutation of 0..288), nested per
axis as the paper nests its permutation table, so every step is an integer below 2^24: exact in the float32
arithmetic shader nodes evaluate in.
"""

from .spec import GroupSpec, Node, Socket, math_node

DIMENSIONS = ("2D", "3D")  # Blender's Noise Texture's names; 3D is the default
SIMPLEX_OCTAVES = 4  # octaves the simplex noise can sum (shader nodes have no loops; each octave is a group node)
# The paper's skew and unskew factors: F = (sqrt(n + 1) - 1) / n, G = (n + 1 - sqrt(n + 1)) / (n (n + 1)).
F2, G2 = 0.5 * (3.0 ** 0.5 - 1.0), (3.0 - 3.0 ** 0.5) / 6.0
F3, G3 = 1.0 / 3.0, 1.0 / 6.0
HASH_MODULUS = 289  # 17²: (34x² + x) mod 289 permutes 0..288


def _inputs(octaves=1, frequency=5.0, max_octaves=16):
    return [
        Socket("Vector", "VECTOR", default=(0.0, 0.0, 0.0), hide_value=True,
               description="Where to sample the noise (e.g. Texture Coordinate > Object)"),
        Socket("Frequency", "FLOAT", default=frequency, min=0.0, max=1000.0,
               description="Features per unit (Shader Graph: Scale)"),
        Socket("Amplitude", "FLOAT", default=1.0, min=0.0, max=100.0, description="Multiplies the result"),
        Socket("Octaves", "INT", default=octaves, min=1, max=max_octaves,
               description="Layers of detail, each at Lacunarity times the frequency and Gain times the amplitude"
                           + ("" if max_octaves == 16 else f" (up to {max_octaves})")),
        Socket("Lacunarity", "FLOAT", default=2.0, min=1.0, max=8.0,
               description="Frequency ratio between octaves"),
        Socket("Gain", "FLOAT", default=0.5, min=0.0, max=1.0,
               description="Amplitude ratio between octaves (Blender's Roughness; the e-book's dimension d gives "
                           "Lacunarity^-d): lower, smoother; higher, rougher"),
    ]


def _suffix(dimensions):
    return "" if dimensions == "3D" else f" {dimensions}"


def _blender_fractal(name, description, texture, output, octaves, props):
    """A group around one of Blender's fractal textures (Noise or Voronoi), which take octaves as Detail and the
    gain as Roughness."""
    return GroupSpec(
        name=name,
        tree_type="ShaderNodeTree",
        version=2,
        description=description,
        inputs=_inputs(octaves),
        outputs=[Socket("Value", "FLOAT")],
        nodes={
            "detail": math_node("SUBTRACT", "Octaves - 1", Value_001=1.0),
            "noise": Node(texture, props=props),
            "amplitude": math_node("MULTIPLY", "× Amplitude"),
        },
        links=[
            ("in:Vector", "noise:Vector"),
            ("in:Frequency", "noise:Scale"),
            ("in:Octaves", "detail:Value"),
            ("detail:Value", "noise:Detail"),
            ("in:Lacunarity", "noise:Lacunarity"),
            ("in:Gain", "noise:Roughness"),
            (f"noise:{output}", "amplitude:Value"),
            ("in:Amplitude", "amplitude:Value_001"),
            ("amplitude:Value", "out:Value"),
        ],
    )


def gradient_noise(dimensions="3D") -> GroupSpec:
    """Gradient (Perlin) noise, 0..1 (Shader Graph: Gradient Noise)."""
    return _blender_fractal(f"URP Gradient Noise{_suffix(dimensions)}",
                            f"{dimensions} gradient (Perlin) noise, 0..1 (Shader Graph: Gradient Noise)",
                            "ShaderNodeTexNoise", "Fac", 1,
                            {"noise_dimensions": dimensions, "noise_type": "FBM", "normalize": True})


def fbm_noise(dimensions="3D") -> GroupSpec:
    """Fractal Brownian motion: six octaves of gradient noise by default."""
    return _blender_fractal(f"URP fBm Noise{_suffix(dimensions)}",
                            f"Fractal Brownian motion: octaves of {dimensions} gradient noise, 0..1",
                            "ShaderNodeTexNoise", "Fac", 6,
                            {"noise_dimensions": dimensions, "noise_type": "FBM", "normalize": True})


def voronoi_noise(dimensions="3D") -> GroupSpec:
    """Voronoi / Worley noise: distance to the nearest cell point (Shader Graph: Voronoi, Out)."""
    return _blender_fractal(f"URP Voronoi Noise{_suffix(dimensions)}",
                            f"{dimensions} Voronoi (Worley) noise: the distance to the nearest cell point",
                            "ShaderNodeTexVoronoi", "Distance", 1,
                            {"voronoi_dimensions": dimensions, "feature": "F1", "distance": "EUCLIDEAN",
                             "normalize": True})


# ------------------------------------------------------------------------------------------------ simplex


def _vmath(op, label="", **inputs) -> Node:
    """A Vector Math node; ``inputs`` by socket identifier (``Vector_001=(1, 1, 0)``)."""
    return Node("ShaderNodeVectorMath", label=label, props={"operation": op}, inputs=inputs)


def _modulo(nodes, links, key, source, modulus, vector=False) -> str:
    """``source`` mod ``modulus`` for an integer-valued ``source`` (negative too), as source - modulus ×
    floor((source + 0.5) / modulus): the quotient comes from a multiply by the rounded 1/modulus, whose error
    (a few ulps) stays far from the half a step that + 0.5 leaves to the nearest integer, so the result is the
    exact integer in 0..modulus - 1 with any float32 arithmetic (Cycles', a GPU's) while |source| < 2^20.
    Returns the result's socket reference."""
    scale = 1.0 / modulus
    if vector:
        nodes[f"{key}_q"] = _vmath("MULTIPLY_ADD", f"(x + ½) / {modulus}", Vector_001=(scale,) * 3,
                                   Vector_002=(0.5 * scale,) * 3)
        nodes[f"{key}_floor"] = _vmath("FLOOR", "quotient")
        nodes[key] = _vmath("MULTIPLY_ADD", f"x mod {modulus}", Vector_001=(-float(modulus),) * 3)
        links += [(source, f"{key}_q:Vector"), (f"{key}_q:Vector", f"{key}_floor:Vector"),
                  (f"{key}_floor:Vector", f"{key}:Vector"), (source, f"{key}:Vector_002")]
        return f"{key}:Vector"
    nodes[f"{key}_q"] = math_node("MULTIPLY_ADD", f"(x + ½) / {modulus}", Value_001=scale, Value_002=0.5 * scale)
    nodes[f"{key}_floor"] = math_node("FLOOR", "quotient")
    nodes[key] = math_node("MULTIPLY_ADD", f"x mod {modulus}", Value_001=-float(modulus))
    links += [(source, f"{key}_q:Value"), (f"{key}_q:Value", f"{key}_floor:Value"),
              (f"{key}_floor:Value", f"{key}:Value"), (source, f"{key}:Value_002")]
    return f"{key}:Value"


def _permute(nodes, links, key, source, vector=False) -> str:
    """(34x² + x) mod 289 of an integer 0 <= x <= 578, as ((34x + 1) mod 289) × x mod 289: no step exceeds
    289 × 578, exact in float32. ``vector``: of each component."""
    if vector:
        nodes[f"{key}_lin"] = _vmath("MULTIPLY_ADD", "34x + 1", Vector_001=(34.0,) * 3, Vector_002=(1.0,) * 3)
        nodes[f"{key}_sq"] = _vmath("MULTIPLY", "× x")
        links += [(source, f"{key}_lin:Vector")]
        first = _modulo(nodes, links, f"{key}_m1", f"{key}_lin:Vector", HASH_MODULUS, vector=True)
        links += [(first, f"{key}_sq:Vector"), (source, f"{key}_sq:Vector_001")]
        return _modulo(nodes, links, f"{key}_m2", f"{key}_sq:Vector", HASH_MODULUS, vector=True)
    nodes[f"{key}_lin"] = math_node("MULTIPLY_ADD", "34x + 1", Value_001=34.0, Value_002=1.0)
    links.append((source, f"{key}_lin:Value"))
    first = _modulo(nodes, links, f"{key}_m1", f"{key}_lin:Value", HASH_MODULUS)
    nodes[f"{key}_sq"] = math_node("MULTIPLY", "× x")
    links += [(first, f"{key}_sq:Value"), (source, f"{key}_sq:Value_001")]
    return _modulo(nodes, links, f"{key}_m2", f"{key}_sq:Value", HASH_MODULUS)


CORNERS = 3  # corners a URP Simplex Corners node sums: one per component of a vector
NO_CORNER = (1.0, 1.0, 1.0)  # an offset beyond r0 (|d|² = 3): the unlinked corner adds 0


def simplex_corners() -> GroupSpec:
    """Three corners' contributions to simplex noise summed, max(r0² - |d|², 0)^4 (g · d) each, g the corner's
    gradient: each Vector Math node works on the three corners at once, one per component (corner 0 in X, 1 in
    Y, 2 in Z), the same float32 steps in the same order as one corner at a time."""
    nodes: dict = {}
    links: list = []
    for n in range(CORNERS):
        nodes[f"cell{n}"] = Node("ShaderNodeSeparateXYZ", label=f"Corner {n}")
        nodes[f"offset{n}"] = Node("ShaderNodeSeparateXYZ", label=f"Offset {n}")
        links += [(f"in:Cell {n}", f"cell{n}:Vector"), (f"in:Offset {n}", f"offset{n}:Vector")]
    for axis in "XYZ":  # the corners' x (y, z) coordinates and offsets as one vector
        nodes[f"c{axis}"] = Node("ShaderNodeCombineXYZ", label=f"Corners' {axis.lower()}")
        nodes[f"d{axis}"] = Node("ShaderNodeCombineXYZ", label=f"Offsets' {axis.lower()}")
        for n, lane in enumerate("XYZ"):
            links += [(f"cell{n}:{axis}", f"c{axis}:{lane}"), (f"offset{n}:{axis}", f"d{axis}:{lane}")]
    # The paper's gradient index perm[x + perm[y + perm[z]]] mod 12, with perm the polynomial's values.
    hz = _permute(nodes, links, "perm_z", "cZ:Vector", vector=True)
    nodes["add_y"] = _vmath("ADD", "perm(z) + y")
    links += [(hz, "add_y:Vector"), ("cY:Vector", "add_y:Vector_001")]
    hy = _permute(nodes, links, "perm_y", "add_y:Vector", vector=True)
    nodes["add_x"] = _vmath("ADD", "perm(perm(z) + y) + x")
    links += [(hy, "add_x:Vector"), ("cX:Vector", "add_x:Vector_001")]
    hx = _permute(nodes, links, "perm_x", "add_x:Vector", vector=True)
    index = _modulo(nodes, links, "index", hx, 12, vector=True)
    nodes.update({
        # The gradient: index 0..11 = 4q + r; q picks the zero component (z, y, x), r's bits the two signs.
        "quarter": _vmath("MULTIPLY", "index / 4", Vector_001=(0.25,) * 3),
        "q": _vmath("FLOOR", "q: which component is 0"),
        "r": _vmath("MULTIPLY_ADD", "r = index - 4q", Vector_001=(-4.0,) * 3),
        "half": _vmath("MULTIPLY", "r / 2", Vector_001=(0.5,) * 3),
        "bit1": _vmath("FLOOR", "r's second bit"),
        "bit0": _vmath("MULTIPLY_ADD", "r's first bit", Vector_001=(-2.0,) * 3),
        "sign_a": _vmath("MULTIPLY_ADD", "first sign", Vector_001=(-2.0,) * 3, Vector_002=(1.0,) * 3),
        "sign_b": _vmath("MULTIPLY_ADD", "second sign", Vector_001=(-2.0,) * 3, Vector_002=(1.0,) * 3),
        # q is 0, 1 or 2: floor(q / 2) is 1 where q = 2, min(q, 1) where q > 0.
        "q_half": _vmath("MULTIPLY", "q / 2", Vector_001=(0.5,) * 3),
        "y_first": _vmath("FLOOR", "y is first (q = 2)"),
        "x_on": _vmath("MULTIPLY_ADD", "x is not 0 (q < 2)", Vector_001=(-1.0,) * 3, Vector_002=(1.0,) * 3),
        "z_on": _vmath("MINIMUM", "z is not 0 (q > 0)", Vector_001=(1.0,) * 3),
        "y_second": _vmath("MULTIPLY_ADD", "y is second (q = 0)", Vector_001=(-1.0,) * 3, Vector_002=(1.0,) * 3),
        "gx": _vmath("MULTIPLY", "g.x"),
        "gy_first": _vmath("MULTIPLY", "g.y if first"),
        "gy": _vmath("MULTIPLY_ADD", "g.y"),
        "gz": _vmath("MULTIPLY", "g.z"),
        # g · d and |d|² summed x, then y, then z, as a Dot Product adds them.
        "gd_x": _vmath("MULTIPLY", "g.x d.x"),
        "gd_y": _vmath("MULTIPLY_ADD", "+ g.y d.y"),
        "g_dot_d": _vmath("MULTIPLY_ADD", "g · d"),
        "dd_x": _vmath("MULTIPLY", "d.x²"),
        "dd_y": _vmath("MULTIPLY_ADD", "+ d.y²"),
        "dd": _vmath("MULTIPLY_ADD", "|d|²"),
        "t": _vmath("SUBTRACT", "r0² - |d|²"),
        "t_pos": _vmath("MAXIMUM", "max(t, 0)", Vector_001=(0.0,) * 3),
        "t2": _vmath("MULTIPLY", "t²"),
        "t4": _vmath("MULTIPLY", "t⁴"),
        "value": _vmath("MULTIPLY", "t⁴ (g · d)"),
        "sum": _vmath("DOT_PRODUCT", "corners 0 + 1 + 2", Vector_001=(1.0,) * 3),
    })
    links += [
        (index, "quarter:Vector"), ("quarter:Vector", "q:Vector"),
        ("q:Vector", "r:Vector"), (index, "r:Vector_002"),
        ("r:Vector", "half:Vector"), ("half:Vector", "bit1:Vector"),
        ("bit1:Vector", "bit0:Vector"), ("r:Vector", "bit0:Vector_002"),
        ("bit0:Vector", "sign_a:Vector"), ("bit1:Vector", "sign_b:Vector"),
        ("q:Vector", "q_half:Vector"), ("q_half:Vector", "y_first:Vector"), ("y_first:Vector", "x_on:Vector"),
        ("q:Vector", "z_on:Vector"), ("z_on:Vector", "y_second:Vector"),
        ("sign_a:Vector", "gx:Vector"), ("x_on:Vector", "gx:Vector_001"),
        ("sign_a:Vector", "gy_first:Vector"), ("y_first:Vector", "gy_first:Vector_001"),
        ("sign_b:Vector", "gy:Vector"), ("y_second:Vector", "gy:Vector_001"), ("gy_first:Vector", "gy:Vector_002"),
        ("sign_b:Vector", "gz:Vector"), ("z_on:Vector", "gz:Vector_001"),
        ("gx:Vector", "gd_x:Vector"), ("dX:Vector", "gd_x:Vector_001"),
        ("gy:Vector", "gd_y:Vector"), ("dY:Vector", "gd_y:Vector_001"), ("gd_x:Vector", "gd_y:Vector_002"),
        ("gz:Vector", "g_dot_d:Vector"), ("dZ:Vector", "g_dot_d:Vector_001"), ("gd_y:Vector", "g_dot_d:Vector_002"),
        ("dX:Vector", "dd_x:Vector"), ("dX:Vector", "dd_x:Vector_001"),
        ("dY:Vector", "dd_y:Vector"), ("dY:Vector", "dd_y:Vector_001"), ("dd_x:Vector", "dd_y:Vector_002"),
        ("dZ:Vector", "dd:Vector"), ("dZ:Vector", "dd:Vector_001"), ("dd_y:Vector", "dd:Vector_002"),
        ("in:Radius Squared", "t:Vector"), ("dd:Vector", "t:Vector_001"), ("t:Vector", "t_pos:Vector"),
        ("t_pos:Vector", "t2:Vector"), ("t_pos:Vector", "t2:Vector_001"),
        ("t2:Vector", "t4:Vector"), ("t2:Vector", "t4:Vector_001"),
        ("t4:Vector", "value:Vector"), ("g_dot_d:Vector", "value:Vector_001"),
        ("value:Vector", "sum:Vector"), ("sum:Value", "out:Value"),
    ]
    cells = [Socket(f"Cell {n}", "VECTOR", default=(0.0, 0.0, 0.0), hide_value=True,
                    description=f"Corner {n}'s integer coordinates, each 0..289 (the cell's, mod 289, plus 0 or 1); "
                                "Z 0 in 2D") for n in range(CORNERS)]
    offsets = [Socket(f"Offset {n}", "VECTOR", default=NO_CORNER, hide_value=True,
                      description=f"The sample's position less corner {n}'s, unskewed; Z 0 in 2D. Unlinked, "
                                  "beyond r0: no corner") for n in range(CORNERS)]
    return GroupSpec(
        name="URP Simplex Corners",
        tree_type="ShaderNodeTree",
        version=1,
        description="Three simplex corners' contributions summed: max(r0² - |d|², 0)^4 times each one's hashed "
                    "gradient · d",
        inputs=[*cells, *offsets,
                Socket("Radius Squared", "FLOAT", default=0.6, min=0.0, max=1.0,
                       description="r0²: where a corner's contribution falls to 0 (0.5 in 2D, 0.6 in 3D)")],
        outputs=[Socket("Value", "FLOAT")],
        nodes=nodes,
        links=links,
    )


def _corners(nodes, links, corners, radius_squared, scale):
    """The corners of one simplex summed, three to a URP Simplex Corners node, and scaled: ``corners`` is
    [(cell ref, offset ref)]; a node's corners left over get no link (NO_CORNER)."""
    previous = None
    for n in range(0, len(corners), CORNERS):
        key = f"corners{n // CORNERS}"
        nodes[key] = Node("ShaderNodeGroup", label=f"Corners {n}..{min(n + CORNERS, len(corners)) - 1}",
                          group=simplex_corners, inputs={"Radius Squared": radius_squared})
        for lane, (cell, offset) in enumerate(corners[n:n + CORNERS]):
            links += [(cell, f"{key}:Cell {lane}"), (offset, f"{key}:Offset {lane}")]
        if previous is None:
            previous = f"{key}:Value"
            continue
        nodes[f"sum{n}"] = math_node("ADD", f"corners 0..{min(n + CORNERS, len(corners)) - 1}")
        links += [(previous, f"sum{n}:Value"), (f"{key}:Value", f"sum{n}:Value_001")]
        previous = f"sum{n}:Value"
    nodes["scaled"] = math_node("MULTIPLY", f"× {scale}", Value_001=float(scale))
    links += [(previous, "scaled:Value"), ("scaled:Value", "out:Value")]


def _octave_spec(name, description, nodes, links) -> GroupSpec:
    return GroupSpec(
        name=name,
        tree_type="ShaderNodeTree",
        version=2,  # 2: three corners to a URP Simplex Corners node (1: a URP Simplex Corner node each)
        description=description,
        inputs=[Socket("Vector", "VECTOR", default=(0.0, 0.0, 0.0), hide_value=True,
                       description="Where to sample the noise, in noise units")],
        outputs=[Socket("Value", "FLOAT")],
        nodes=nodes,
        links=links,
    )


def simplex_octave_2d() -> GroupSpec:
    """One octave of 2D simplex noise (the paper's noise(xin, yin)), about -1..1: the vector's Z is ignored."""
    nodes = {
        "flat": _vmath("MULTIPLY", "(x, y, 0)", Vector_001=(1.0, 1.0, 0.0)),
        "xy": Node("ShaderNodeSeparateXYZ", label="x, y"),
        "x_plus_y": math_node("ADD", "x + y"),
        "skew": math_node("MULTIPLY", "s = (x + y) F2", Value_001=F2),
        "skew_v": Node("ShaderNodeCombineXYZ", label="(s, s, 0)"),
        "skewed": _vmath("ADD", "(x + s, y + s)"),
        "cell": _vmath("FLOOR", "(i, j)"),
        "ij": Node("ShaderNodeSeparateXYZ", label="i, j"),
        "i_plus_j": math_node("ADD", "i + j"),
        "unskew": math_node("MULTIPLY", "t = (i + j) G2", Value_001=G2),
        "unskew_v": Node("ShaderNodeCombineXYZ", label="(t, t, 0)"),
        "origin": _vmath("SUBTRACT", "cell origin (i - t, j - t)"),
        "d0": _vmath("SUBTRACT", "d0 = (x, y) - origin"),
        "d0_xy": Node("ShaderNodeSeparateXYZ", label="x0, y0"),
        "i1": math_node("GREATER_THAN", "i1 = x0 > y0"),
        "j1": math_node("SUBTRACT", "j1 = 1 - i1", Value=1.0),
        "step": Node("ShaderNodeCombineXYZ", label="(i1, j1, 0): the middle corner"),
        "d1_step": _vmath("SUBTRACT", "d0 - (i1, j1)"),
        "d1": _vmath("ADD", "d1 = d0 - (i1, j1) + G2", Vector_001=(G2, G2, 0.0)),
        "d2": _vmath("ADD", "d2 = d0 - 1 + 2 G2", Vector_001=(2.0 * G2 - 1.0, 2.0 * G2 - 1.0, 0.0)),
        "cell1": _vmath("ADD", "middle corner"),
        "cell2": _vmath("ADD", "far corner", Vector_001=(1.0, 1.0, 0.0)),
    }
    links = [
        ("in:Vector", "flat:Vector"), ("flat:Vector", "xy:Vector"),
        ("xy:X", "x_plus_y:Value"), ("xy:Y", "x_plus_y:Value_001"), ("x_plus_y:Value", "skew:Value"),
        ("skew:Value", "skew_v:X"), ("skew:Value", "skew_v:Y"),
        ("flat:Vector", "skewed:Vector"), ("skew_v:Vector", "skewed:Vector_001"), ("skewed:Vector", "cell:Vector"),
        ("cell:Vector", "ij:Vector"), ("ij:X", "i_plus_j:Value"), ("ij:Y", "i_plus_j:Value_001"),
        ("i_plus_j:Value", "unskew:Value"), ("unskew:Value", "unskew_v:X"), ("unskew:Value", "unskew_v:Y"),
        ("cell:Vector", "origin:Vector"), ("unskew_v:Vector", "origin:Vector_001"),
        ("flat:Vector", "d0:Vector"), ("origin:Vector", "d0:Vector_001"),
        ("d0:Vector", "d0_xy:Vector"), ("d0_xy:X", "i1:Value"), ("d0_xy:Y", "i1:Value_001"),
        ("i1:Value", "j1:Value_001"), ("i1:Value", "step:X"), ("j1:Value", "step:Y"),
        ("d0:Vector", "d1_step:Vector"), ("step:Vector", "d1_step:Vector_001"), ("d1_step:Vector", "d1:Vector"),
        ("d0:Vector", "d2:Vector"),
    ]
    cell = _modulo(nodes, links, "cell_mod", "cell:Vector", HASH_MODULUS, vector=True)
    links += [(cell, "cell1:Vector"), ("step:Vector", "cell1:Vector_001"), (cell, "cell2:Vector")]
    _corners(nodes, links, [(cell, "d0:Vector"), ("cell1:Vector", "d1:Vector"), ("cell2:Vector", "d2:Vector")],
             0.5, 70)
    return _octave_spec("URP Simplex Octave 2D", "One octave of 2D simplex noise (Gustavson 2005), about -1..1",
                        nodes, links)


def simplex_octave_3d() -> GroupSpec:
    """One octave of 3D simplex noise (the paper's noise(xin, yin, zin)), about -1..1."""
    nodes = {
        "sum": _vmath("DOT_PRODUCT", "x + y + z", Vector_001=(1.0, 1.0, 1.0)),
        "skew": math_node("MULTIPLY", "s = (x + y + z) F3", Value_001=F3),
        "skew_v": Node("ShaderNodeCombineXYZ", label="(s, s, s)"),
        "skewed": _vmath("ADD", "(x, y, z) + s"),
        "cell": _vmath("FLOOR", "(i, j, k)"),
        "cell_sum": _vmath("DOT_PRODUCT", "i + j + k", Vector_001=(1.0, 1.0, 1.0)),
        "unskew": math_node("MULTIPLY", "t = (i + j + k) G3", Value_001=G3),
        "unskew_v": Node("ShaderNodeCombineXYZ", label="(t, t, t)"),
        "origin": _vmath("SUBTRACT", "cell origin (i, j, k) - t"),
        "d0": _vmath("SUBTRACT", "d0 = (x, y, z) - origin"),
        "d0_xyz": Node("ShaderNodeSeparateXYZ", label="x0, y0, z0"),
        # The paper's ranking of x0, y0, z0 (its six branches), ties going to the earlier axis: x beats y when
        # x0 >= y0, y beats z when y0 >= z0, x beats z when x0 >= z0. The largest beats both others (the
        # product of its two results), the two largest beat at least one (their maximum).
        "y_over_x": math_node("LESS_THAN", "x0 < y0"),
        "z_over_y": math_node("LESS_THAN", "y0 < z0"),
        "z_over_x": math_node("LESS_THAN", "x0 < z0"),
        "x_over_y": math_node("SUBTRACT", "x0 >= y0", Value=1.0),
        "y_over_z": math_node("SUBTRACT", "y0 >= z0", Value=1.0),
        "x_over_z": math_node("SUBTRACT", "x0 >= z0", Value=1.0),
        "beats_first": Node("ShaderNodeCombineXYZ", label="x over y, y over x, z over x"),
        "beats_second": Node("ShaderNodeCombineXYZ", label="x over z, y over z, z over y"),
        "step1": _vmath("MULTIPLY", "(i1, j1, k1): the largest"),
        "step2": _vmath("MAXIMUM", "(i2, j2, k2): the two largest"),
        "d1_step": _vmath("SUBTRACT", "d0 - (i1, j1, k1)"),
        "d1": _vmath("ADD", "d1 = d0 - (i1, j1, k1) + G3", Vector_001=(G3,) * 3),
        "d2_step": _vmath("SUBTRACT", "d0 - (i2, j2, k2)"),
        "d2": _vmath("ADD", "d2 = d0 - (i2, j2, k2) + 2 G3", Vector_001=(2.0 * G3,) * 3),
        "d3": _vmath("ADD", "d3 = d0 - 1 + 3 G3", Vector_001=(3.0 * G3 - 1.0,) * 3),
        "cell1": _vmath("ADD", "second corner"),
        "cell2": _vmath("ADD", "third corner"),
        "cell3": _vmath("ADD", "far corner", Vector_001=(1.0, 1.0, 1.0)),
    }
    links = [
        ("in:Vector", "sum:Vector"), ("sum:Value", "skew:Value"),
        ("skew:Value", "skew_v:X"), ("skew:Value", "skew_v:Y"), ("skew:Value", "skew_v:Z"),
        ("in:Vector", "skewed:Vector"), ("skew_v:Vector", "skewed:Vector_001"), ("skewed:Vector", "cell:Vector"),
        ("cell:Vector", "cell_sum:Vector"), ("cell_sum:Value", "unskew:Value"),
        ("unskew:Value", "unskew_v:X"), ("unskew:Value", "unskew_v:Y"), ("unskew:Value", "unskew_v:Z"),
        ("cell:Vector", "origin:Vector"), ("unskew_v:Vector", "origin:Vector_001"),
        ("in:Vector", "d0:Vector"), ("origin:Vector", "d0:Vector_001"), ("d0:Vector", "d0_xyz:Vector"),
        ("d0_xyz:X", "y_over_x:Value"), ("d0_xyz:Y", "y_over_x:Value_001"),
        ("d0_xyz:Y", "z_over_y:Value"), ("d0_xyz:Z", "z_over_y:Value_001"),
        ("d0_xyz:X", "z_over_x:Value"), ("d0_xyz:Z", "z_over_x:Value_001"),
        ("y_over_x:Value", "x_over_y:Value_001"), ("z_over_y:Value", "y_over_z:Value_001"),
        ("z_over_x:Value", "x_over_z:Value_001"),
        ("x_over_y:Value", "beats_first:X"), ("y_over_x:Value", "beats_first:Y"), ("z_over_x:Value", "beats_first:Z"),
        ("x_over_z:Value", "beats_second:X"), ("y_over_z:Value", "beats_second:Y"),
        ("z_over_y:Value", "beats_second:Z"),
        ("beats_first:Vector", "step1:Vector"), ("beats_second:Vector", "step1:Vector_001"),
        ("beats_first:Vector", "step2:Vector"), ("beats_second:Vector", "step2:Vector_001"),
        ("d0:Vector", "d1_step:Vector"), ("step1:Vector", "d1_step:Vector_001"), ("d1_step:Vector", "d1:Vector"),
        ("d0:Vector", "d2_step:Vector"), ("step2:Vector", "d2_step:Vector_001"), ("d2_step:Vector", "d2:Vector"),
        ("d0:Vector", "d3:Vector"),
    ]
    cell = _modulo(nodes, links, "cell_mod", "cell:Vector", HASH_MODULUS, vector=True)
    links += [(cell, "cell1:Vector"), ("step1:Vector", "cell1:Vector_001"),
              (cell, "cell2:Vector"), ("step2:Vector", "cell2:Vector_001"), (cell, "cell3:Vector")]
    _corners(nodes, links, [(cell, "d0:Vector"), ("cell1:Vector", "d1:Vector"), ("cell2:Vector", "d2:Vector"),
                            ("cell3:Vector", "d3:Vector")], 0.6, 32)
    return _octave_spec("URP Simplex Octave", "One octave of 3D simplex noise (Gustavson 2005), about -1..1",
                        nodes, links)


def simplex_noise(dimensions="3D") -> GroupSpec:
    """Simplex noise, 0..1, up to SIMPLEX_OCTAVES octaves: octave k at Frequency × Lacunarity^k with weight
    Gain^k while k < Octaves, the sum divided by the weights used, then 0.5 + 0.5 × that, × Amplitude."""
    octave = simplex_octave_3d if dimensions == "3D" else simplex_octave_2d
    nodes = {"total": math_node("DIVIDE", "÷ weights"),
             "unsigned": math_node("MULTIPLY_ADD", "0.5 + 0.5 ×", Value_001=0.5, Value_002=0.5),
             "amplitude": math_node("MULTIPLY", "× Amplitude")}
    links = [("total:Value", "unsigned:Value"), ("unsigned:Value", "amplitude:Value"),
             ("in:Amplitude", "amplitude:Value_001"), ("amplitude:Value", "out:Value")]
    frequency, weight, total, weights = "in:Frequency", None, None, None
    for k in range(SIMPLEX_OCTAVES):
        if k:  # as Blender's fractal noise: the frequency × Lacunarity and the amplitude × Gain per octave
            nodes[f"freq{k}"] = math_node("MULTIPLY", f"Frequency × Lacunarity^{k}")
            links += [(frequency, f"freq{k}:Value"), ("in:Lacunarity", f"freq{k}:Value_001")]
            frequency = f"freq{k}:Value"
            if weight is None:
                weight = "in:Gain"
            else:
                nodes[f"gain{k}"] = math_node("MULTIPLY", f"Gain^{k}")
                links += [(weight, f"gain{k}:Value"), ("in:Gain", f"gain{k}:Value_001")]
                weight = f"gain{k}:Value"
        nodes[f"p{k}"] = _vmath("SCALE", f"Octave {k} position")
        nodes[f"oct{k}"] = Node("ShaderNodeGroup", label=f"Octave {k}", group=octave)
        links += [("in:Vector", f"p{k}:Vector"), (frequency, f"p{k}:Scale"), (f"p{k}:Vector", f"oct{k}:Vector")]
        if not k:
            total = f"oct{k}:Value"
            continue
        nodes[f"on{k}"] = math_node("GREATER_THAN", f"Octaves > {k}", Value_001=float(k))
        nodes[f"w{k}"] = math_node("MULTIPLY", f"weight of octave {k}")
        nodes[f"wv{k}"] = math_node("MULTIPLY", f"octave {k} × weight")
        nodes[f"sum{k}"] = math_node("ADD", f"sum to octave {k}")
        nodes[f"wsum{k}"] = math_node("ADD", f"weights to octave {k}", **({} if weights else {"Value": 1.0}))
        links += [("in:Octaves", f"on{k}:Value"), (f"on{k}:Value", f"w{k}:Value"), (weight, f"w{k}:Value_001"),
                  (f"oct{k}:Value", f"wv{k}:Value"), (f"w{k}:Value", f"wv{k}:Value_001"),
                  (total, f"sum{k}:Value"), (f"wv{k}:Value", f"sum{k}:Value_001"),
                  (f"w{k}:Value", f"wsum{k}:Value_001")]
        if weights:
            links.append((weights, f"wsum{k}:Value"))
        total, weights = f"sum{k}:Value", f"wsum{k}:Value"
    links += [(total, "total:Value"), (weights, "total:Value_001")]
    return GroupSpec(
        name=f"URP Simplex Noise{_suffix(dimensions)}",
        tree_type="ShaderNodeTree",
        version=1,
        description=f"{dimensions} simplex noise (Gustavson 2005), 0..1, up to {SIMPLEX_OCTAVES} octaves",
        inputs=_inputs(1, max_octaves=SIMPLEX_OCTAVES),
        outputs=[Socket("Value", "FLOAT")],
        nodes=nodes,
        links=links,
    )


def _each(factory, kind, dimensions):
    def spec() -> GroupSpec:
        made = factory(dimensions)
        made.used_when = {"noise": (kind,), "dimensions": (dimensions,)}  # the recipe's Noise and Dimensions
        return made
    spec.__name__ = f"{factory.__name__}_{dimensions.lower()}"
    return spec


KINDS = {  # the recipe's choice -> (label, {dimensions: spec factory})
    "GRADIENT": ("Gradient", {d: _each(gradient_noise, "GRADIENT", d) for d in DIMENSIONS}),
    "SIMPLEX": ("Simplex", {d: _each(simplex_noise, "SIMPLEX", d) for d in DIMENSIONS}),
    "VORONOI": ("Voronoi", {d: _each(voronoi_noise, "VORONOI", d) for d in DIMENSIONS}),
    "FBM": ("fBm", {d: _each(fbm_noise, "FBM", d) for d in DIMENSIONS}),
}
# Every group the recipe builds, the 3D gradient noise first (its inputs are the recipe's parameters).
SPECS = tuple(KINDS[k][1][d] for d in ("3D", "2D") for k in KINDS)
