"""Compositor groups of the ambient occlusion recipe: URP's SSAO from the depth and normal passes and the camera
(one group per sample, the unrolled sum), and the renderer feature that blurs it and applies it to the light."""

import math

from .compositing import lookup, mix
from .spec import GroupSpec, Node, Socket, math_node


AO_PASSES = {  # group input -> Render Layers output (the same names in EEVEE and Cycles)
    "Occlusion": "Ambient Occlusion",
    "Depth": "Depth",
    "Normal": "Normal",
    "Diffuse Direct": "Diffuse Direct",
    "Diffuse Color": "Diffuse Color",
    "Glossy Direct": "Glossy Direct",
    "Glossy Color": "Glossy Color",
    "Emission": "Emission",
}
# Cycles' indirect light (EEVEE's Diffuse and Glossy Light, linked as Diffuse and Glossy Direct, hold it already):
# linked by the apply where the Render Layers node has the output (addon/impl/ssao.py).
INDIRECT_PASSES = {"Diffuse Indirect": "Diffuse Indirect", "Glossy Indirect": "Glossy Indirect"}


def _pass(name, kind="COLOR", description=""):
    default = {"COLOR": (0.0, 0.0, 0.0, 1.0), "VECTOR": (0.0, 0.0, 0.0), "FLOAT": 0.0}[kind]
    return Socket(name, kind, default=default, hide_value=True, description=description or f"The {name} pass")


# The camera as the apply hands it to the group (drivers keep these inputs on the scene's camera).
CAMERA_INPUTS = ("Orthographic", "Focal Length", "Sensor Width", "Sensor Height", "Sensor Fit",
                 "Orthographic Scale", "Shift X", "Shift Y", "Camera X Axis", "Camera Y Axis", "Camera Z Axis")
MAX_SAMPLES = 12  # URP's High; the compositor has no loops, so every sample up to this one is a set of nodes
# (the general group builds them all; ``variant`` only the chosen count)
BLUE_NOISE_SIZE = 64  # texels of the tileable blue-noise texture (addon/impl/ssao.py makes it)
# URP's obscurance estimator: β keeps a surface from occluding itself, ε keeps the division finite, and the
# result is raised to the contrast power.
SSAO_BETA = 0.002
SSAO_EPSILON = 0.0001
SSAO_CONTRAST = 0.6
# Interleaved gradient noise (Jimenez 2014): frac(52.9829189 frac(0.06711056 x + 0.00583715 y)), moved per sample
# by 5.588238 pixels along both axes.
IGN = (0.06711056, 0.00583715, 52.9829189, 5.588238)
_GOLDEN = 0.6180339887498949
_PLASTIC = (0.7548776662466927, 0.5698402909980532)


def sample_constants(s: int) -> dict:
    """Per-sample constants of the kernel: the two offsets of the noise (a low-discrepancy sequence, so the
    unrotated kernel covers the sphere evenly), the IGN shift and the blue-noise texel offset."""
    return {"h0": (0.5 + s * _GOLDEN) % 1.0, "h1": (0.5 + s * _PLASTIC[0]) % 1.0,
            "ign": s * IGN[3] * (IGN[0] + IGN[1]),
            "blue": (float(round(s * _PLASTIC[0] * BLUE_NOISE_SIZE) % BLUE_NOISE_SIZE),
                     float(round(s * _PLASTIC[1] * BLUE_NOISE_SIZE) % BLUE_NOISE_SIZE))}


def _vmath(op, label="", frame="", **inputs):
    return Node("ShaderNodeVectorMath", label=label, frame=frame, props={"operation": op}, inputs=inputs)


# What each pixel of URP's SSAO reads at full resolution, or with Downsample from its 2 x 2 block's first texel: a
# Mix node each (name, label, Float or Vector, the full-resolution source, the block's), factor = Downsample.
BLOCK_CHOICES = (("depth", "Depth", "Float", "in:Depth", "block_zr:Red"),
                 ("world_normal", "Normal", "Vector", "in:Normal", "block_nv:Vector"),
                 ("uv", "0..1 coordinate", "Vector", "coords:Normalized", "block_uv:Vector"),
                 ("pixel", "Pixel (noise)", "Vector", "coords:Pixel", "block_i:Vector"))


def _xyz(label="", frame="", **inputs):
    return Node("ShaderNodeCombineXYZ", label=label, frame=frame, inputs=inputs)


NOISE_LABELS = {"": "", "INTERLEAVED_GRADIENT": "Interleaved Gradient", "BLUE_NOISE": "Blue Noise"}


def ssao_sample(noise: str = "") -> GroupSpec:
    """One sample of URP's SSAO (``screen_space_ao`` chains one per sample): the kernel point for this pixel's
    noise, projected, the depth read there, the point it shows reconstructed, and its obscurance
    max(v·n - β depth, 0) / (v·v + ε) added to the running Sum when within Radius and when the sample is among
    the first Samples. A group, so that the samples are a few nodes of one group, not 500 nodes.

    ``noise``: "" reads both noises and picks one by the Blue Noise input (the group every recipe build lists);
    INTERLEAVED_GRADIENT or BLUE_NOISE builds only that one (what the recipe's apply uses: the compositor has
    no branches, so an unused noise still costs its nodes at every pixel). Each step is as few per-pixel nodes
    as the arithmetic allows (docs/performance.md, SSAO): fused multiply-adds, the sample's weight folded into
    the bias, the running sum carried through the samples."""
    f = ""
    nodes = {
        # The kernel point on the sphere, in the normal's hemisphere, moved in by √((s + 1) / N) × Radius:
        # u = frac(noise + h0) 2 - 1, θ = 2π (noise + h1). (wrap(2 noise + 2 h0 - 1) into -1..1 would save a node
        # but rounds differently: a pixel of a million flips its sample.)
        "u_a": math_node("ADD", "", f),
        "u_b": math_node("FRACT", "", f),
        "u": math_node("MULTIPLY_ADD", "u", f, Value_001=2.0, Value_002=-1.0),
        "h1": math_node("MULTIPLY", "2π h1", f, Value_001=2 * math.pi),
        "theta": math_node("MULTIPLY_ADD", "θ", f, Value_001=2 * math.pi),
        "cos": math_node("COSINE", "", f),
        "sin": math_node("SINE", "", f),
        "uu": math_node("MULTIPLY", "", f),
        "rr": math_node("SUBTRACT", "", f, Value=1.0),
        "r": math_node("SQRT", "√(1 - u²)", f),
        "x": math_node("MULTIPLY", "", f),
        "y": math_node("MULTIPLY", "", f),
        "dir": _xyz("On the sphere", f),
        "hemi": _vmath("FACEFORWARD", "Into the normal's hemisphere", f),
        "reach_a": math_node("DIVIDE", "(s + 1) / N", f),
        "reach_b": math_node("SQRT", "", f),
        "reach": math_node("MULTIPLY", "× Radius", f),
        "reach_v": _xyz("", f),
        "point": _vmath("MULTIPLY_ADD", "Sample point", f),
        # Projected, read, reconstructed.
        "split": Node("ShaderNodeSeparateXYZ", frame=f),
        "neg_persp": math_node("MULTIPLY", "-perspective", f, Value_001=-1.0),
        "ortho": math_node("SUBTRACT", "Orthographic", f, Value=1.0),
        "w": math_node("MULTIPLY_ADD", "Depth (perspective) or 1", f),
        "ww": _xyz("", f, Z=1.0),
        "ndc": _vmath("DIVIDE", "", f),
        "uv_a": _vmath("MULTIPLY_ADD", "To 0..1", f),
        "uv_b": _vmath("MAXIMUM", "", f, Vector_001=(0.0, 0.0, 0.0)),
        "uv_c": _vmath("MINIMUM", "Clamp to the frame", f),
        "uv_s": _vmath("SNAP", "Texel", f),
        "uv": _vmath("ADD", "Its centre", f),
        "read": Node("CompositorNodeMapUV", label="Depth there", frame=f, inputs={"Interpolation": "Nearest"}),
        "read_z": Node("CompositorNodeSeparateColor", frame=f, hide_unused=True),
        "gap": math_node("ADD", "Sample depth - depth read", f),
        "inside": math_node("COMPARE", "Within Radius", f, Value_001=0.0),
        "ray": _vmath("MULTIPLY_ADD", "Ray there", f),
        "m": math_node("MULTIPLY_ADD", "", f),
        "mm": _xyz("", f),
        "v": _vmath("MULTIPLY_ADD", "v = point seen there - position", f),
        # Obscurance; a sample past Samples gets v·n × 0 - β depth ≤ 0: nothing.
        "index": math_node("SUBTRACT", "s + ½", f, Value_001=0.5),
        "on": math_node("LESS_THAN", "s < Samples", f),
        "vn": _vmath("DOT_PRODUCT", "v · n", f),
        "vn_b": math_node("MULTIPLY_ADD", "(v · n) on - β depth", f),
        "a1": math_node("MAXIMUM", "", f, Value_001=0.0),
        "vv": _vmath("DOT_PRODUCT", "v · v", f),
        "a2": math_node("ADD", "+ ε", f, Value_001=SSAO_EPSILON),
        "ao": math_node("DIVIDE", "", f),
        "sum": math_node("MULTIPLY_ADD", "Sum + obscurance × within Radius", f),
    }
    links = [
        ("noise:Value", "u_a:Value"), ("in:H0", "u_a:Value#2"), ("u_a:Value", "u_b:Value"), ("u_b:Value", "u:Value"),
        ("in:H1", "h1:Value"), ("noise:Value", "theta:Value"), ("h1:Value", "theta:Value#3"),
        ("theta:Value", "cos:Value"), ("theta:Value", "sin:Value"),
        ("u:Value", "uu:Value"), ("u:Value", "uu:Value#2"), ("uu:Value", "rr:Value#2"), ("rr:Value", "r:Value"),
        ("r:Value", "x:Value"), ("cos:Value", "x:Value#2"), ("r:Value", "y:Value"), ("sin:Value", "y:Value#2"),
        ("x:Value", "dir:X"), ("y:Value", "dir:Y"), ("u:Value", "dir:Z"),
        ("dir:Vector", "hemi:Vector"), ("dir:Vector", "hemi:Vector#2"), ("in:Away", "hemi:Vector#3"),
        ("in:Sample Number", "reach_a:Value"), ("in:Samples", "reach_a:Value#2"), ("reach_a:Value", "reach_b:Value"),
        ("reach_b:Value", "reach:Value"), ("in:Radius", "reach:Value#2"),
        ("reach:Value", "reach_v:X"), ("reach:Value", "reach_v:Y"), ("reach:Value", "reach_v:Z"),
        ("hemi:Vector", "point:Vector"), ("reach_v:Vector", "point:Vector#2"), ("in:Position", "point:Vector#3"),
        ("point:Vector", "split:Vector"),
        ("in:Perspective", "neg_persp:Value"), ("in:Perspective", "ortho:Value#2"),
        ("split:Z", "w:Value"), ("neg_persp:Value", "w:Value#2"), ("ortho:Value", "w:Value#3"),
        ("w:Value", "ww:X"), ("w:Value", "ww:Y"),
        ("point:Vector", "ndc:Vector"), ("ww:Vector", "ndc:Vector#2"),
        ("ndc:Vector", "uv_a:Vector"), ("in:Projection Scale", "uv_a:Vector#2"),
        ("in:Projection Offset", "uv_a:Vector#3"),
        ("uv_a:Vector", "uv_b:Vector"), ("uv_b:Vector", "uv_c:Vector"), ("in:Last Texel", "uv_c:Vector#2"),
        ("uv_c:Vector", "uv_s:Vector"), ("in:Texel", "uv_s:Vector#2"),
        ("uv_s:Vector", "uv:Vector"), ("in:Half Texel", "uv:Vector#2"),
        ("in:Depth", "read:Image"), ("uv:Vector", "read:UV"), ("read:Image", "read_z:Image"),
        ("split:Z", "gap:Value"), ("read_z:Red", "gap:Value#2"),
        ("gap:Value", "inside:Value"), ("in:Radius", "inside:Value#3"),
        ("uv:Vector", "ray:Vector"), ("in:Ray Scale", "ray:Vector#2"), ("in:Ray Offset", "ray:Vector#3"),
        ("read_z:Red", "m:Value"), ("in:Perspective", "m:Value#2"), ("ortho:Value", "m:Value#3"),
        ("m:Value", "mm:X"), ("m:Value", "mm:Y"), ("read_z:Red", "mm:Z"),
        ("ray:Vector", "v:Vector"), ("mm:Vector", "v:Vector#2"), ("in:Negative Position", "v:Vector#3"),
        ("in:Sample Number", "index:Value"), ("index:Value", "on:Value"), ("in:Samples", "on:Value#2"),
        ("v:Vector", "vn:Vector"), ("in:View Normal", "vn:Vector#2"),
        ("vn:Value", "vn_b:Value"), ("on:Value", "vn_b:Value#2"), ("in:Negative Bias", "vn_b:Value#3"),
        ("vn_b:Value", "a1:Value"),
        ("v:Vector", "vv:Vector"), ("v:Vector", "vv:Vector#2"), ("vv:Value", "a2:Value"),
        ("a1:Value", "ao:Value"), ("a2:Value", "ao:Value#2"),
        ("ao:Value", "sum:Value"), ("inside:Value", "sum:Value#2"), ("in:Sum", "sum:Value#3"),
        ("sum:Value", "out:Sum"),
    ]
    gradient = {  # interleaved gradient noise, moved by this sample's shift
        "ign_a": math_node("ADD", "Gradient noise", f),
        "ign_b": math_node("FRACT", "", f),
        "ign_c": math_node("MULTIPLY", "", f, Value_001=IGN[2]),
        "ign": math_node("FRACT", "", f),
    }
    gradient_links = [("in:Gradient Base", "ign_a:Value"), ("in:Gradient Shift", "ign_a:Value#2"),
                      ("ign_a:Value", "ign_b:Value"), ("ign_b:Value", "ign_c:Value"), ("ign_c:Value", "ign:Value")]
    blue = {  # the blue-noise texture at this sample's offset
        "blue_uv": _vmath("ADD", "Texel", f),
        "blue_tile": _vmath("MODULO", "Tile", f, Vector_001=(float(BLUE_NOISE_SIZE),) * 3),
        "blue_n": _vmath("MULTIPLY", "Normalised (z stays 1: Map UV multiplies alpha by it)", f,
                         Vector_001=(1.0 / BLUE_NOISE_SIZE, 1.0 / BLUE_NOISE_SIZE, 1.0)),
        "blue": Node("CompositorNodeMapUV", label="Blue noise", frame=f, inputs={"Interpolation": "Nearest"}),
        "blue_r": Node("CompositorNodeSeparateColor", frame=f, hide_unused=True),
    }
    blue_links = [("in:Pixel", "blue_uv:Vector"), ("in:Blue Offset", "blue_uv:Vector#2"),
                  ("blue_uv:Vector", "blue_tile:Vector"), ("blue_tile:Vector", "blue_n:Vector"),
                  ("in:Blue Noise Texture", "blue:Image"), ("blue_n:Vector", "blue:UV"), ("blue:Image", "blue_r:Image")]
    if noise == "INTERLEAVED_GRADIENT":
        nodes |= gradient
        links = gradient_links + [(a.replace("noise:Value", "ign:Value"), b) for a, b in links]
    elif noise == "BLUE_NOISE":
        nodes |= blue
        links = blue_links + [(a.replace("noise:Value", "blue_r:Red"), b) for a, b in links]
    else:
        nodes |= gradient | blue | {
            "noise": Node("ShaderNodeMix", label="Noise of the method", frame=f, props={"data_type": "FLOAT"})}
        links = gradient_links + blue_links + [
            ("in:Blue Noise", "noise:Factor_Float"), ("ign:Value", "noise:A_Float"), ("blue_r:Red", "noise:B_Float"),
            *[(a.replace("noise:Value", "noise:Result_Float"), b) for a, b in links]]

    def vec(name, description):
        return Socket(name, "VECTOR", default=(0.0, 0.0, 0.0), description=description)

    def flt(name, description):
        return Socket(name, "FLOAT", default=0.0, description=description)

    uses_gradient, uses_blue = noise != "BLUE_NOISE", noise != "INTERLEAVED_GRADIENT"
    inputs = [
        _pass("Depth", "FLOAT"),
        flt("Sum", "The obscurance of the samples before this one"),
        vec("Position", "This pixel in view space"),
        vec("Negative Position", "-position"),
        vec("View Normal", "This pixel's normal in view space"),
        vec("Away", "-normal"),
        flt("Negative Bias", "-β × this pixel's depth"),
        *([vec("Pixel", "This pixel's coordinates (0..N - 1)")] if uses_blue else []),
        *([flt("Gradient Base", "0.06711056 x + 0.00583715 y of this pixel")] if uses_gradient else []),
        *([Socket("Blue Noise", "BOOL", default=False, description="Rotate by the blue-noise texture")]
          if not noise else []),
        *([Socket("Blue Noise Texture", "COLOR", default=(0.0, 0.0, 0.0, 1.0), hide_value=True,
                  description="The tileable blue-noise texture")] if uses_blue else []),
        flt("Radius", "Unity: Radius"),
        flt("Samples", "How many samples count"),
        flt("Perspective", "1 for a perspective camera, 0 for an orthographic one"),
        vec("Ray Scale", "(2 Sx, 2 Sy, 0): a 0..1 coordinate to the view plane"),
        vec("Ray Offset", "(Cx - Sx, Cy - Sy, -1)"),
        vec("Projection Scale", "The view plane back to 0..1: scale"),
        vec("Projection Offset", "The view plane back to 0..1: offset"),
        vec("Texel", "(1 / width, 1 / height, 1)"),
        vec("Half Texel", "Half of it"),
        vec("Last Texel", "The last texel's centre"),
        flt("Sample Number", "s + 1"),
        flt("H0", "This sample's offset of u"),
        flt("H1", "This sample's offset of θ"),
        *([flt("Gradient Shift", "This sample's shift of the gradient noise")] if uses_gradient else []),
        *([vec("Blue Offset", "This sample's texel offset in the blue-noise texture, + ½ (to the centre)")]
          if uses_blue else []),
    ]
    return GroupSpec(
        name="URP SSAO Sample" + (f", {NOISE_LABELS[noise]}" if noise else ""),
        tree_type="CompositorNodeTree",
        version=3,
        description="One sample of URP's SSAO: the obscurance of this pixel so far" + (
            f" ({NOISE_LABELS[noise]} only)" if noise else ""),
        inputs=inputs,
        outputs=[Socket("Sum", "FLOAT")],
        nodes=nodes,
        links=links,
    )


_FACTORIES: dict = {}


def _factory(make, *args):
    """One factory per group and arguments (the builder's memo keys on the factory)."""
    return _FACTORIES.setdefault((make, args), lambda: make(*args))


def _sample_factory(noise: str):
    return _factory(ssao_sample, noise)


def variant(samples: int, method: str, downsample: bool, blur: str = "HIGH", source: str = "DEPTH_NORMALS",
            normal_quality: str = "MEDIUM", after_opaque: bool = False) -> GroupSpec:
    """The group the recipe's apply places: URP Ambient Occlusion built for these values only (``samples``
    samples, one method's nodes, one resolution, the one blur of Blur Quality ``blur``, the normals of
    ``source``: the Normal pass, or with DEPTH rebuilt from the depth pass at ``normal_quality``), its inputs
    those of the general group. The compositor has no loops and no branches: the general group evaluates all 12
    samples, both noises, both resolutions, the three blurs and the engine's path at every pixel, and weighs what
    is unused by 0 (docs/performance.md, SSAO)."""
    if method == "ENGINE":
        samples, downsample = 0, None
        source = "DEPTH_NORMALS"  # Source is URP's SSAO's; the engine's pass and its blur keep the Normal pass
    if source != "DEPTH":
        normal_quality = ""
    return _factory(ambient_occlusion, samples, method, downsample, blur, source, normal_quality,
                    bool(after_opaque))()


def screen_space_ao(samples: int = 0, noise: str = "", downsample: bool | None = None,
                    source: str = "DEPTH_NORMALS", normal_quality: str = "") -> GroupSpec:
    """URP's SSAO from the depth and normal passes and the camera, up to 12 samples unrolled.

    Each pixel's view-space position comes from its depth and the camera's view plane (perspective: along the
    pixel's ray; orthographic: straight back); the world normal is turned into view space with the camera's
    axes. Sample s is a point of the sphere of Radius (u = frac(noise + h0) 2 - 1, θ = 2π (noise + h1)) flipped
    into the normal's hemisphere and moved in by √((s + 1) / N), in world units, so its reach on screen
    shrinks with depth as URP's does. The noise rotates the kernel per pixel: interleaved gradient noise, or a
    tileable blue-noise texture. The sample is projected, the depth pass read there and the point it shows
    reconstructed; it counts when the depth read is within Radius of the sample's own depth, by
    max(v·n - β depth, 0) / (v·v + ε). Occlusion = saturate(Σ × Radius × Intensity / N × falloff)^0.6, with
    falloff = saturate(1 - depth / Falloff Distance). Samples past Samples weigh 0. With Downsample, URP's half
    resolution: each 2 x 2 block of pixels is one texel, its first pixel's depth, normal and ray, and its noise
    that of the half-resolution pixel; the samples still read the full-resolution depth, as URP's do.
    ``downsample`` True computes it on a half-resolution buffer for real (``_half_resolution``: Occlusion is that
    buffer, with the texel's depth, normal, 0..1 centre and view normal as the Texel outputs; View Normal stays one
    per pixel of the frame); None (the general group) emulates it at full resolution, picked by the Downsample
    input: every pixel takes its block's texel.

    ``source`` DEPTH (Unity: Source Depth) rebuilds the view normal from the depth pass instead, from 1, 5 or
    9 texels for ``normal_quality`` LOW, MEDIUM, HIGH (``_depth_normal``), and reads no Normal pass. The View
    Normal output is the view-space normal the samples use (either source).
    """
    nodes = {
        # Image size and the view plane, worked out once (single values).
        "info": Node("CompositorNodeImageInfo", frame="camera", hide_unused=True),
        "size": Node("ShaderNodeSeparateXYZ", label="Width, height", frame="camera"),
        "is_auto": math_node("COMPARE", "Fit: Auto", "camera", Value_001=0.0, Value_002=0.5),
        "is_hor": math_node("COMPARE", "Fit: Horizontal", "camera", Value_001=1.0, Value_002=0.5),
        "is_ver": math_node("COMPARE", "Fit: Vertical", "camera", Value_001=2.0, Value_002=0.5),
        "narrow": math_node("LESS_THAN", "Width < height", "camera"),
        "wide": math_node("SUBTRACT", "Width ≥ height", "camera", Value=1.0),
        "auto_hor": math_node("MULTIPLY", "Auto and wide", "camera"),
        "horizontal": math_node("MAXIMUM", "Fit along x", "camera"),
        "sensor_d": math_node("SUBTRACT", "Height - width", "camera"),
        "sensor": math_node("MULTIPLY_ADD", "Sensor size", "camera"),
        "persp_full": math_node("DIVIDE", "Sensor / focal length", "camera"),
        "full_d": math_node("SUBTRACT", "Ortho scale - that", "camera"),
        "full": math_node("MULTIPLY_ADD", "View plane size", "camera"),
        "fac_d": math_node("SUBTRACT", "Width - height", "camera"),
        "viewfac": math_node("MULTIPLY_ADD", "Fitted size in pixels", "camera"),
        "half_full": math_node("MULTIPLY", "½ size", "camera", Value_001=0.5),
        "per_px": math_node("DIVIDE", "½ size per pixel", "camera"),
        "sx": math_node("MULTIPLY", "Half width", "camera"),
        "sy": math_node("MULTIPLY", "Half height", "camera"),
        "cx": math_node("MULTIPLY", "Centre x", "camera"),
        "cy": math_node("MULTIPLY", "Centre y", "camera"),
        "persp": math_node("SUBTRACT", "Perspective", "camera", Value=1.0),
        "two_s": _xyz("Ray scale (2 Sx, 2 Sy, 0)", "camera", Z=0.0),
        "two_sx": math_node("MULTIPLY", "2 Sx", "camera", Value_001=2.0),
        "two_sy": math_node("MULTIPLY", "2 Sy", "camera", Value_001=2.0),
        "ray_o": _xyz("Ray offset (Cx - Sx, Cy - Sy, -1)", "camera", Z=-1.0),
        "ray_ox": math_node("SUBTRACT", "Cx - Sx", "camera"),
        "ray_oy": math_node("SUBTRACT", "Cy - Sy", "camera"),
        "proj_a": _xyz("Projection scale", "camera", Z=0.0),
        "proj_ax": math_node("DIVIDE", "1 / 2 Sx", "camera", Value=1.0),
        "proj_ay": math_node("DIVIDE", "1 / 2 Sy", "camera", Value=1.0),
        "proj_b": _xyz("Projection offset", "camera", Z=1.0),
        "proj_bx": math_node("MULTIPLY", "(Sx - Cx) / 2 Sx", "camera"),
        "proj_by": math_node("MULTIPLY", "(Sy - Cy) / 2 Sy", "camera"),
        "proj_bx0": math_node("SUBTRACT", "Sx - Cx", "camera"),
        "proj_by0": math_node("SUBTRACT", "Sy - Cy", "camera"),
        "texel_x": math_node("DIVIDE", "1 / width", "camera", Value=1.0),
        "texel_y": math_node("DIVIDE", "1 / height", "camera", Value=1.0),
        "texel": _xyz("Texel size", "camera", Z=1.0),
        "half_texel": _vmath("MULTIPLY", "Half a texel", "camera", Vector_001=(0.5, 0.5, 0.0)),
        "last": _vmath("SUBTRACT", "Last texel's centre", "camera", Vector=(1.0, 1.0, 1.0)),
        "axis_x": _vmath("NORMALIZE", "Camera x", "camera"),
        "axis_y": _vmath("NORMALIZE", "Camera y", "camera"),
        "axis_z": _vmath("NORMALIZE", "Camera z", "camera"),
        # This pixel in view space.
        "coords": Node("CompositorNodeImageCoordinates", frame="pixel", hide_unused=True),
        "ray": _vmath("MULTIPLY_ADD", "Pixel's ray", "pixel"),
        "m": math_node("MULTIPLY_ADD", "Depth (perspective) or 1", "pixel"),
        "scale_o": _xyz("(m, m, depth)", "pixel"),
        "pos": _vmath("MULTIPLY", "View position", "pixel"),
        "unit_normal": _vmath("NORMALIZE", "Unit normal", "pixel"),  # Cycles' filtered normal is shorter
        "nx": _vmath("DOT_PRODUCT", "Normal · x", "pixel"),
        "ny": _vmath("DOT_PRODUCT", "Normal · y", "pixel"),
        "nz": _vmath("DOT_PRODUCT", "Normal · z", "pixel"),
        "normal": _xyz("View normal", "pixel"),
        "neg_bias": math_node("MULTIPLY", "-β depth", "pixel", Value_001=-SSAO_BETA),
        "away": _vmath("SCALE", "-normal", "pixel", Scale=-1.0),
        "neg_pos": _vmath("SCALE", "-position", "pixel", Scale=-1.0),
        "ign_base": _vmath("DOT_PRODUCT", "Gradient noise base", "pixel",
                           Vector_001=(IGN[0], IGN[1], 0.0)),
        # Downsample: every pixel of a 2 x 2 block takes its first texel's depth, normal, ray and noise.
        "k": math_node("MULTIPLY_ADD", "Block: 1 or 2 pixels", "block", Value_001=1.0, Value_002=1.0),
        "kk": _xyz("(k, k, 1)", "block", Z=1.0),
        "block_d": _vmath("DIVIDE", "", "block"),
        "block_i": _vmath("FLOOR", "Half-resolution pixel", "block"),
        "block_px": _vmath("MULTIPLY", "Its first pixel", "block"),
        "block_uv": _vmath("MULTIPLY_ADD", "Its centre, 0..1", "block"),
        "block_read": _vmath("ADD", "z 1: Map UV multiplies alpha by it", "block", Vector_001=(0.0, 0.0, 1.0)),
        "block_z": Node("CompositorNodeMapUV", label="Depth there", frame="block", inputs={"Interpolation": "Nearest"}),
        "block_zr": Node("CompositorNodeSeparateColor", frame="block", hide_unused=True),
        "block_n": Node("CompositorNodeMapUV", label="Normal there", frame="block", inputs={"Interpolation": "Nearest"}),
        "block_nc": Node("CompositorNodeSeparateColor", frame="block", hide_unused=True),
        "block_nv": _xyz("", "block"),
        **{name: Node("ShaderNodeMix", label=label, frame="block", props={"data_type": kind.upper()})
           for name, label, kind, _full, _block in BLOCK_CHOICES},
        # The sum and what URP does to it.
        "norm": math_node("DIVIDE", "Radius × Intensity / N", "result"),
        "ri": math_node("MULTIPLY", "Radius × Intensity", "result"),
        "by_depth": math_node("DIVIDE", "Depth / Falloff", "result"),
        "falloff": math_node("SUBTRACT", "Falloff", "result", True, Value=1.0),
        "scaled": math_node("MULTIPLY", "Σ × Radius × Intensity / N", "result"),
        "faded": math_node("MULTIPLY", "× falloff, saturate", "result", True),
        "contrast": math_node("POWER", "Contrast", "result", Value_001=SSAO_CONTRAST),
    }
    links = [
        ("in:Depth", "info:Image"), ("info:Resolution", "size:Vector"),
        ("in:Sensor Fit", "is_auto:Value"), ("in:Sensor Fit", "is_hor:Value"), ("in:Sensor Fit", "is_ver:Value"),
        ("size:X", "narrow:Value"), ("size:Y", "narrow:Value#2"), ("narrow:Value", "wide:Value#2"),
        ("is_auto:Value", "auto_hor:Value"), ("wide:Value", "auto_hor:Value#2"),
        ("auto_hor:Value", "horizontal:Value"), ("is_hor:Value", "horizontal:Value#2"),
        ("in:Sensor Height", "sensor_d:Value"), ("in:Sensor Width", "sensor_d:Value#2"),
        ("is_ver:Value", "sensor:Value"), ("sensor_d:Value", "sensor:Value#2"), ("in:Sensor Width", "sensor:Value#3"),
        ("sensor:Value", "persp_full:Value"), ("in:Focal Length", "persp_full:Value#2"),
        ("in:Orthographic Scale", "full_d:Value"), ("persp_full:Value", "full_d:Value#2"),
        ("in:Orthographic", "full:Value"), ("full_d:Value", "full:Value#2"), ("persp_full:Value", "full:Value#3"),
        ("size:X", "fac_d:Value"), ("size:Y", "fac_d:Value#2"),
        ("horizontal:Value", "viewfac:Value"), ("fac_d:Value", "viewfac:Value#2"), ("size:Y", "viewfac:Value#3"),
        ("full:Value", "half_full:Value"), ("half_full:Value", "per_px:Value"), ("viewfac:Value", "per_px:Value#2"),
        ("per_px:Value", "sx:Value"), ("size:X", "sx:Value#2"), ("per_px:Value", "sy:Value"), ("size:Y", "sy:Value#2"),
        ("in:Shift X", "cx:Value"), ("full:Value", "cx:Value#2"),
        ("in:Shift Y", "cy:Value"), ("full:Value", "cy:Value#2"),
        ("in:Orthographic", "persp:Value#2"),
        ("sx:Value", "two_sx:Value"), ("sy:Value", "two_sy:Value"),
        ("two_sx:Value", "two_s:X"), ("two_sy:Value", "two_s:Y"),
        ("cx:Value", "ray_ox:Value"), ("sx:Value", "ray_ox:Value#2"),
        ("cy:Value", "ray_oy:Value"), ("sy:Value", "ray_oy:Value#2"),
        ("ray_ox:Value", "ray_o:X"), ("ray_oy:Value", "ray_o:Y"),
        ("two_sx:Value", "proj_ax:Value#2"), ("two_sy:Value", "proj_ay:Value#2"),
        ("proj_ax:Value", "proj_a:X"), ("proj_ay:Value", "proj_a:Y"),
        ("sx:Value", "proj_bx0:Value"), ("cx:Value", "proj_bx0:Value#2"),
        ("sy:Value", "proj_by0:Value"), ("cy:Value", "proj_by0:Value#2"),
        ("proj_bx0:Value", "proj_bx:Value"), ("proj_ax:Value", "proj_bx:Value#2"),
        ("proj_by0:Value", "proj_by:Value"), ("proj_ay:Value", "proj_by:Value#2"),
        ("proj_bx:Value", "proj_b:X"), ("proj_by:Value", "proj_b:Y"),
        ("size:X", "texel_x:Value#2"), ("size:Y", "texel_y:Value#2"),
        ("texel_x:Value", "texel:X"), ("texel_y:Value", "texel:Y"), ("texel:Vector", "half_texel:Vector"),
        ("half_texel:Vector", "last:Vector#2"),
        ("in:Camera X Axis", "axis_x:Vector"), ("in:Camera Y Axis", "axis_y:Vector"),
        ("in:Camera Z Axis", "axis_z:Vector"),
        ("in:Depth", "coords:Image"),
        ("in:Downsample", "k:Value"), ("k:Value", "kk:X"), ("k:Value", "kk:Y"),
        ("coords:Pixel", "block_d:Vector"), ("kk:Vector", "block_d:Vector#2"), ("block_d:Vector", "block_i:Vector"),
        ("block_i:Vector", "block_px:Vector"), ("kk:Vector", "block_px:Vector#2"),
        ("block_px:Vector", "block_uv:Vector"), ("texel:Vector", "block_uv:Vector#2"),
        ("half_texel:Vector", "block_uv:Vector#3"),
        ("block_uv:Vector", "block_read:Vector"),
        ("in:Depth", "block_z:Image"), ("block_read:Vector", "block_z:UV"), ("block_z:Image", "block_zr:Image"),
        ("in:Normal", "block_n:Image"), ("block_read:Vector", "block_n:UV"), ("block_n:Image", "block_nc:Image"),
        ("block_nc:Red", "block_nv:X"), ("block_nc:Green", "block_nv:Y"), ("block_nc:Blue", "block_nv:Z"),
        *((source, f"{name}:{socket}_{kind}" if socket != "Factor" else f"{name}:Factor_Float")
          for name, _label, kind, full, block in BLOCK_CHOICES
          for socket, source in (("Factor", "in:Downsample"), ("A", full), ("B", block))),
        ("uv:Result_Vector", "ray:Vector"), ("two_s:Vector", "ray:Vector#2"), ("ray_o:Vector", "ray:Vector#3"),
        ("depth:Result_Float", "m:Value"), ("persp:Value", "m:Value#2"), ("in:Orthographic", "m:Value#3"),
        ("m:Value", "scale_o:X"), ("m:Value", "scale_o:Y"), ("depth:Result_Float", "scale_o:Z"),
        ("ray:Vector", "pos:Vector"), ("scale_o:Vector", "pos:Vector#2"),
        ("unit_normal:Vector", "nx:Vector"), ("axis_x:Vector", "nx:Vector#2"),
        ("unit_normal:Vector", "ny:Vector"), ("axis_y:Vector", "ny:Vector#2"),
        ("unit_normal:Vector", "nz:Vector"), ("axis_z:Vector", "nz:Vector#2"),
        ("world_normal:Result_Vector", "unit_normal:Vector"),
        ("nx:Value", "normal:X"), ("ny:Value", "normal:Y"), ("nz:Value", "normal:Z"),
        ("depth:Result_Float", "neg_bias:Value"), ("normal:Vector", "away:Vector"), ("pos:Vector", "neg_pos:Vector"),
        ("pixel:Result_Vector", "ign_base:Vector"),
        ("in:Radius", "ri:Value"), ("in:Intensity", "ri:Value#2"),
        ("ri:Value", "norm:Value"), ("in:Samples", "norm:Value#2"),
        ("depth:Result_Float", "by_depth:Value"), ("in:Falloff Distance", "by_depth:Value#2"),
        ("by_depth:Value", "falloff:Value#2"),
        ("norm:Value", "scaled:Value#2"),
        ("scaled:Value", "faded:Value"), ("falloff:Value", "faded:Value#2"),
        ("faded:Value", "contrast:Value"), ("contrast:Value", "out:Occlusion"),
    ]
    uses_gradient, uses_blue = noise != "BLUE_NOISE", noise != "INTERLEAVED_GRADIENT"
    wires = {"Depth": "in:Depth", "Position": "pos:Vector", "Negative Position": "neg_pos:Vector",
             "View Normal": "normal:Vector", "Away": "away:Vector", "Negative Bias": "neg_bias:Value",
             **({"Pixel": "pixel:Result_Vector", "Blue Noise Texture": "in:Blue Noise Texture"} if uses_blue else {}),
             **({"Gradient Base": "ign_base:Value"} if uses_gradient else {}),
             **({"Blue Noise": "in:Blue Noise"} if not noise else {}),
             "Radius": "in:Radius", "Samples": "in:Samples",
             "Perspective": "persp:Value", "Ray Scale": "two_s:Vector", "Ray Offset": "ray_o:Vector",
             "Projection Scale": "proj_a:Vector", "Projection Offset": "proj_b:Vector", "Texel": "texel:Vector",
             "Half Texel": "half_texel:Vector", "Last Texel": "last:Vector"}
    built = samples or MAX_SAMPLES
    for s in range(built):
        c = sample_constants(s)
        constants = {"Sample Number": float(s + 1), "H0": c["h0"], "H1": c["h1"]}
        if uses_gradient:
            constants["Gradient Shift"] = c["ign"]
        if uses_blue:
            constants["Blue Offset"] = (c["blue"][0] + 0.5, c["blue"][1] + 0.5, 1.0)
        nodes[f"s{s}"] = Node("CompositorNodeGroup", label=f"Sample {s + 1}", frame="samples",
                              group=_sample_factory(noise), inputs=constants)
        links += [(src, f"s{s}:{name}") for name, src in wires.items()]
        if s:
            links.append((f"s{s - 1}:Sum", f"s{s}:Sum"))
    links.append((f"s{built - 1}:Sum", "scaled:Value"))
    links.append(("normal:Vector", "out:View Normal"))
    if source == "DEPTH":  # the normal rebuilt from the depth pass, in view space: no Normal pass, no camera axes
        world = {"unit_normal", "nx", "ny", "nz", "normal", "axis_x", "axis_y", "axis_z", "world_normal", "block_n",
                 "block_nc", "block_nv"}
        nodes = {key: node for key, node in nodes.items() if key not in world}
        links = [(a, b) for a, b in links if b.split(":")[0] not in world and a.split(":")[0] not in world - {"normal"}]
        more, wires = _depth_normal(normal_quality)
        nodes.update(more)
        links += wires
    if not uses_gradient:
        del nodes["ign_base"]
        links = [link for link in links if not link[1].startswith("ign_base:")]
    if downsample is False:  # full resolution only: no block texels, no choice
        direct = {f"{name}:Result_{kind}": full for name, _label, kind, full, _block in BLOCK_CHOICES}
        block = {key for key, node in nodes.items() if node.frame == "block"}
        nodes = {key: node for key, node in nodes.items() if key not in block}
        links = [(a, b) for a, b in ((direct.get(a, a), b) for a, b in links)
                 if a.split(":")[0] not in block and b.split(":")[0] not in block]
    elif downsample:  # half resolution for real: the pixels of a half-size buffer, each its block's texel
        nodes, links = _half_resolution(nodes, links)
    variant = ", ".join(filter(None, [f"{samples} samples" if samples else "", NOISE_LABELS[noise],
                                      {None: "", False: "full resolution", True: "half resolution"}[downsample],
                                      _source_label(source, normal_quality)]))
    half_outputs = [  # what the outer group reads of the half-resolution texel (``ambient_occlusion``)
        Socket("Texel Depth", "FLOAT", description="The half-resolution texel's depth: its block's first pixel's"),
        *([Socket("Texel Normal", "VECTOR", description="The texel's Normal pass value (world space), "
                  "unnormalised")] if source != "DEPTH" else []),
        Socket("Texel UV", "VECTOR", description="Its block's first pixel's centre, 0..1 (z 0)"),
        Socket("Texel View Normal", "VECTOR", description="The texel's view normal (View Normal, per texel)")] \
        if downsample else []
    if downsample:
        links += [("block_zr:Red", "out:Texel Depth"), ("block_uv:Vector", "out:Texel UV"),
                  ("normal:Vector", "out:Texel View Normal")]
        if source != "DEPTH":
            links.append(("block_nv:Vector", "out:Texel Normal"))
        # View Normal per pixel of the frame, as at full resolution: each its block's texel (read only when linked)
        nodes.update({"vn_coords": Node("CompositorNodeImageCoordinates", frame="result", hide_unused=True),
                      "vn_uv": _vmath("ADD", "z 1: Map UV multiplies by it", "result", Vector_001=(0.0, 0.0, 1.0)),
                      "vn_read": Node("CompositorNodeMapUV", label="Each pixel its block's texel", frame="result",
                                      inputs={"Interpolation": "Nearest"}),
                      "vn_rgb": Node("CompositorNodeSeparateColor", frame="result", hide_unused=True),
                      "vn": _xyz("View normal per pixel", "result")})
        links = [link for link in links if link != ("normal:Vector", "out:View Normal")] + [
            ("in:Depth", "vn_coords:Image"), ("vn_coords:Normalized", "vn_uv:Vector"),
            ("normal:Vector", "vn_read:Image"), ("vn_uv:Vector", "vn_read:UV"), ("vn_read:Image", "vn_rgb:Image"), ("vn_rgb:Red", "vn:X"),
            ("vn_rgb:Green", "vn:Y"), ("vn_rgb:Blue", "vn:Z"), ("vn:Vector", "out:View Normal")]
    return GroupSpec(
        name="URP Screen Space Ambient Occlusion" + (f" ({variant})" if variant else ""),
        tree_type="CompositorNodeTree",
        version=6,
        description="URP's SSAO computed from the depth and normal passes and the camera: samples in the normal's "
        "hemisphere within Radius, rotated per pixel by interleaved gradient or blue noise",
        inputs=[
            _pass("Depth", "FLOAT"),
            _pass("Normal", "VECTOR", "The Normal pass (world space)"),
            Socket("Radius", "FLOAT", default=0.13, min=0.001, max=100.0, subtype="DISTANCE",
                   description="Distance within which surfaces occlude each other, in world units (Unity: Radius)"),
            Socket("Samples", "INT", default=4, min=1, max=MAX_SAMPLES,
                   description="Samples per pixel (Unity: Samples Low 4, Medium 8, High 12)"),
            Socket("Intensity", "FLOAT", default=4.02, min=0.0, max=10.0,
                   description="Strength of the darkening (Unity: Intensity)"),
            Socket("Falloff Distance", "FLOAT", default=100.02, min=0.0, max=10000.0, subtype="DISTANCE",
                   description="Distance from the camera beyond which nothing is occluded (Unity: Falloff Distance)"),
            Socket("Downsample", "BOOL", default=False,
                   description="Compute the occlusion at half resolution, a texel per 2 x 2 pixels, and blur it "
                   "twice as wide (Unity: Downsample)"),
            Socket("Blue Noise", "BOOL", default=False,
                   description="Rotate the kernel by the blue-noise texture instead of interleaved gradient noise "
                   "(Unity: Method)"),
            Socket("Blue Noise Texture", "COLOR", default=(0.0, 0.0, 0.0, 1.0), hide_value=True,
                   description=f"A tileable {BLUE_NOISE_SIZE} x {BLUE_NOISE_SIZE} blue-noise texture (Non-Color)"),
            Socket("Orthographic", "BOOL", default=False, description="The camera is orthographic"),
            Socket("Focal Length", "FLOAT", default=50.0, min=0.01, description="The camera's focal length (mm)"),
            Socket("Sensor Width", "FLOAT", default=36.0, min=0.01, description="The camera's sensor width (mm)"),
            Socket("Sensor Height", "FLOAT", default=24.0, min=0.01, description="The camera's sensor height (mm)"),
            Socket("Sensor Fit", "INT", default=0, min=0, max=2,
                   description="The camera's sensor fit: 0 Auto, 1 Horizontal, 2 Vertical"),
            Socket("Orthographic Scale", "FLOAT", default=6.0, min=0.0001,
                   description="The orthographic camera's view size"),
            Socket("Shift X", "FLOAT", default=0.0, description="The camera's horizontal shift"),
            Socket("Shift Y", "FLOAT", default=0.0, description="The camera's vertical shift"),
            Socket("Camera X Axis", "VECTOR", default=(1.0, 0.0, 0.0),
                   description="The camera's x axis in world space"),
            Socket("Camera Y Axis", "VECTOR", default=(0.0, 1.0, 0.0),
                   description="The camera's y axis in world space"),
            Socket("Camera Z Axis", "VECTOR", default=(0.0, 0.0, 1.0),
                   description="The camera's z axis in world space (it looks along -z)"),
        ],
        outputs=[Socket("Occlusion", "FLOAT", description="URP's occlusion before the blur, 0..1" + (
                     ", a texel per 2 x 2 pixels (a half-resolution buffer)" if downsample else "")),
                 Socket("View Normal", "VECTOR", description="The view-space normal the samples use: the Normal "
                        "pass's, or with Source Depth rebuilt from the depth pass"), *half_outputs],
        frames={"camera": "The camera's view plane (once)", "pixel": "This pixel in view space",
                "block": "Downsample: the 2 x 2 block's first texel",
                "samples": "The samples, unrolled", "result": "Normalise, falloff, contrast"},
        nodes=nodes,
        links=links,
    )


# The compositor runs a node on one input's domain (the first, by priority, that is not a single value) and
# resamples its other inputs onto it; the Scale node only transforms its input, and the node after it realizes
# that on a buffer of the transformed size (half the frame's each way at 0.5, centred on the frame). A half-size
# buffer's pixels are then its own: a full-resolution image resampled onto it would be its middle quarter, so
# every full-resolution pass reaches the half-resolution texels through Map UV (its Image is sampled at the UV,
# over the image's own extent, not realized) at the block's first pixel. docs/recipes.md, ssao, Downsample.
HALF_SCALE = 0.5


def _half_resolution(nodes: dict, links: list) -> tuple[dict, list]:
    """``screen_space_ao``'s pixels on a half-resolution buffer: the Depth pass scaled by ½ and realized (a
    Separate Color), whose Image Coordinates give the texel (0..N/2 - 1, its noise); the block's first pixel is
    twice it, and its depth, normal and 0..1 centre are read from the full-resolution passes there (the block
    frame's Map UV reads), as the emulation at full resolution reads them. The samples read the full-resolution
    depth (Map UV), as URP's do."""
    block = {name: source for name, _label, _kind, _full, source in BLOCK_CHOICES}
    direct = {f"{name}:Result_{kind}": block[name] for name, _label, kind, _full, _block in BLOCK_CHOICES}
    direct["block_i:Vector"] = "coords:Pixel"  # the texel itself, not a block of full-resolution pixels
    drop = {"k", "kk", "block_d", "block_i", *block}
    nodes = {key: node for key, node in nodes.items() if key not in drop}
    nodes["half"] = Node("CompositorNodeScale", label="Half resolution", frame="block",
                         inputs={"Type": "Relative", "X": HALF_SCALE, "Y": HALF_SCALE})
    nodes["half_buffer"] = Node("CompositorNodeSeparateColor", label="Realized: a half-size buffer", frame="block",
                                hide_unused=True)
    nodes["block_px"] = _vmath("MULTIPLY", "Its block's first pixel", "block",
                               Vector_001=(1 / HALF_SCALE, 1 / HALF_SCALE, 1.0))

    def source(a):  # through the choice, then the texel for the block's pixel
        a = direct.get(a, a)
        return direct.get(a, a)

    links = [("half_buffer:Red", b) if (a, b) == ("in:Depth", "coords:Image") else (a, b)
             for a, b in ((source(a), b) for a, b in links)
             if a.split(":")[0] not in drop and b.split(":")[0] not in drop]
    links += [("in:Depth", "half:Image"), ("half:Image", "half_buffer:Image")]
    return nodes, links


# Source Depth (Unity: Source, Normal Quality): the normal rebuilt from the depth pass as URP's ReconstructNormal
# does, from 1, 5 or 9 depth texels per pixel (e-book, SSAO properties: Low 1, Medium 5, High 9); the algorithm
# is written out in docs/recipes.md, ssao.
SOURCES = ("DEPTH_NORMALS", "DEPTH")
NORMAL_QUALITIES = ("LOW", "MEDIUM", "HIGH")
NORMAL_TAPS = {"LOW": 1, "MEDIUM": 5, "HIGH": 9}
NORMAL_FAR = 1e30  # the error given a side beyond the frame's edge: never picked
# The High blur's guide normal with Source Depth Normals: one surface's per pixel, as URP's normals texture holds
# and EEVEE's Normal pass gives. Cycles filters its Normal pass over the pixel (compat.CYCLES_FILTERS_NORMAL_PASS):
# where a pixel blends surfaces the pass's normal is shorter than GUIDE_UNIT_LENGTH, and the guide takes a
# neighbour's one-surface normal there, the one nearest in direction (``_one_surface_normal``). Not the normal
# rebuilt from depth: EEVEE's Depth pass is jittered at 2+ render samples (compat.EEVEE_DEPTH_PASS_JITTERED).
GUIDE_UNIT_LENGTH = 0.99  # 0.99: two normals 16 degrees apart blended half and half


def _source_label(source: str, normal_quality: str) -> str:
    return f"normals from depth, {normal_quality.lower()}" if source == "DEPTH" else ""


def _depth_normal(quality: str) -> tuple[dict, list]:
    """The view-space normal rebuilt from the depth pass (Source Depth, Normal Quality ``quality``): nodes of
    ``screen_space_ao`` ending in its "normal" node, where the Normal pass's view normal is otherwise.

    Each axis (x, then y) takes one neighbour texel of the pixel: Low the next one (right, up: a forward
    difference), or at the frame's last column or row the one before (backward); Medium the one of left / right
    (down / up) whose depth is nearer the pixel's; High the side whose linear extrapolation 2 d1 - d2 (d1 the
    depth one texel away, d2 two) errs least against the pixel's depth (Wu's accurate normal reconstruction). A
    side beyond the frame's edge is never picked; the reads are clamped to the frame (High's d2 beside the edge
    reads d1 again). With P a texel's view-space position from its depth, d = (P(neighbour) - P) × side (-1 or
    +1) along each axis and the normal is normalize(cross(dx, dy)) (y up here: URP's cross(ddy, ddx) with its y
    down). The picked neighbour's depth is read once more at its coordinate (an exact value, no blend)."""
    f = "pixel"
    nodes = {"rn_uv": Node("ShaderNodeSeparateXYZ", label="Pixel's 0..1 coordinate", frame=f),
             "rn_sign": math_node("MULTIPLY", "Side x × side y", f),
             "rn_cross": _vmath("CROSS_PRODUCT", "dx × dy", f),
             "rn_signed": _vmath("SCALE", "× sides", f),
             "normal": _vmath("NORMALIZE", "View normal from depth", f)}
    links = [("uv:Result_Vector", "rn_uv:Vector"),
             ("rn_x_diff:Vector", "rn_cross:Vector"), ("rn_y_diff:Vector", "rn_cross:Vector#2"),
             ("rn_x_off:Value", "rn_sign:Value"), ("rn_y_off:Value", "rn_sign:Value#2"),
             ("rn_cross:Vector", "rn_signed:Vector"), ("rn_sign:Value", "rn_signed:Scale"),
             ("rn_signed:Vector", "normal:Vector")]

    def read(key, uv):  # the depth at a texel (the UV's z is 1: Map UV multiplies alpha by it)
        nodes[f"{key}_read"] = Node("CompositorNodeMapUV", frame=f, inputs={"Interpolation": "Nearest"})
        nodes[f"{key}_d"] = Node("CompositorNodeSeparateColor", frame=f, hide_unused=True)
        links.extend([("in:Depth", f"{key}_read:Image"), (uv, f"{key}_read:UV"),
                      (f"{key}_read:Image", f"{key}_d:Image")])
        return f"{key}_d:Red"

    for axis, texel in (("X", "texel_x:Value"), ("Y", "texel_y:Value")):
        a = f"rn_{axis.lower()}"
        nodes[f"{a}_step"] = _xyz(f"One texel along {axis.lower()}", f, Z=1.0)
        nodes[f"{a}_end"] = math_node("SUBTRACT", "1 - texel", f, Value=1.0)
        links += [(texel, f"{a}_step:{axis}"), (texel, f"{a}_end:Value#2")]
        if quality == "LOW":
            nodes[f"{a}_pick"] = math_node("LESS_THAN", "The next texel, the one before at the end", f)
            links += [(f"rn_uv:{axis}", f"{a}_pick:Value"), (f"{a}_end:Value", f"{a}_pick:Value#2")]
        else:
            error = {}
            for side, sign in (("minus", -1.0), ("plus", 1.0)):
                s = f"{a}_{side}"
                taps = {}
                for k in (1, 2) if quality == "HIGH" else (1,):
                    t = f"{s}{k}"
                    nodes[f"{t}_uv"] = _vmath("MULTIPLY_ADD", f"{sign * k:+.0f} texel", f,
                                              Vector_001=(sign * k, sign * k, 1.0))
                    nodes[f"{t}_lo"] = _vmath("MAXIMUM", "Within the frame", f)
                    nodes[f"{t}_in"] = _vmath("MINIMUM", "", f)
                    links += [(f"{a}_step:Vector", f"{t}_uv:Vector"), ("uv:Result_Vector", f"{t}_uv:Vector#3"),
                              (f"{t}_uv:Vector", f"{t}_lo:Vector"), ("half_texel:Vector", f"{t}_lo:Vector#2"),
                              (f"{t}_lo:Vector", f"{t}_in:Vector"), ("last:Vector", f"{t}_in:Vector#2")]
                    taps[k] = read(t, f"{t}_in:Vector")
                guess = taps[1]
                if quality == "HIGH":  # the extrapolation 2 d1 - d2
                    nodes[f"{s}_twice"] = math_node("MULTIPLY", "2 d1", f, Value_001=2.0)
                    nodes[f"{s}_ext"] = math_node("SUBTRACT", "2 d1 - d2", f)
                    links += [(taps[1], f"{s}_twice:Value"), (f"{s}_twice:Value", f"{s}_ext:Value"),
                              (taps[2], f"{s}_ext:Value#2")]
                    guess = f"{s}_ext:Value"
                nodes[f"{s}_gap"] = math_node("SUBTRACT", "- depth", f)
                nodes[f"{s}_abs"] = math_node("ABSOLUTE", "Its error", f)
                nodes[f"{s}_edge"] = math_node("LESS_THAN" if sign < 0 else "GREATER_THAN", "Beyond the frame", f)
                nodes[f"{s}_err"] = math_node("MULTIPLY_ADD", "Never picked there", f, Value_001=NORMAL_FAR)
                links += [(guess, f"{s}_gap:Value"), ("depth:Result_Float", f"{s}_gap:Value#2"),
                          (f"{s}_gap:Value", f"{s}_abs:Value"), (f"rn_uv:{axis}", f"{s}_edge:Value"),
                          (texel if sign < 0 else f"{a}_end:Value", f"{s}_edge:Value#2"),
                          (f"{s}_edge:Value", f"{s}_err:Value"), (f"{s}_abs:Value", f"{s}_err:Value#3")]
                error[side] = f"{s}_err:Value"
            nodes[f"{a}_pick"] = math_node("LESS_THAN", "The side that errs least (ties: minus)", f)
            links += [(error["plus"], f"{a}_pick:Value"), (error["minus"], f"{a}_pick:Value#2")]
        # The neighbour picked: its coordinate, depth and view-space position, and the difference.
        nodes[f"{a}_off"] = math_node("MULTIPLY_ADD", "Side: -1 or +1", f, Value_001=2.0, Value_002=-1.0)
        nodes[f"{a}_offs"] = _xyz("", f, Z=1.0)
        nodes[f"{a}_uv"] = _vmath("MULTIPLY_ADD", "The neighbour picked", f)
        nodes[f"{a}_ray"] = _vmath("MULTIPLY_ADD", "Its ray", f)
        nodes[f"{a}_m"] = math_node("MULTIPLY_ADD", "Depth (perspective) or 1", f)
        nodes[f"{a}_mm"] = _xyz("(m, m, depth)", f)
        nodes[f"{a}_p"] = _vmath("MULTIPLY", "Its view position", f)
        nodes[f"{a}_diff"] = _vmath("SUBTRACT", f"d{axis.lower()} × side", f)
        links += [(f"{a}_pick:Value", f"{a}_off:Value"), (f"{a}_off:Value", f"{a}_offs:X"),
                  (f"{a}_off:Value", f"{a}_offs:Y"), (f"{a}_step:Vector", f"{a}_uv:Vector"),
                  (f"{a}_offs:Vector", f"{a}_uv:Vector#2"), ("uv:Result_Vector", f"{a}_uv:Vector#3")]
        depth = read(f"{a}_n", f"{a}_uv:Vector")
        links += [(f"{a}_uv:Vector", f"{a}_ray:Vector"), ("two_s:Vector", f"{a}_ray:Vector#2"),
                  ("ray_o:Vector", f"{a}_ray:Vector#3"),
                  (depth, f"{a}_m:Value"), ("persp:Value", f"{a}_m:Value#2"), ("in:Orthographic", f"{a}_m:Value#3"),
                  (f"{a}_m:Value", f"{a}_mm:X"), (f"{a}_m:Value", f"{a}_mm:Y"), (depth, f"{a}_mm:Z"),
                  (f"{a}_ray:Vector", f"{a}_p:Vector"), (f"{a}_mm:Vector", f"{a}_p:Vector#2"),
                  (f"{a}_p:Vector", f"{a}_diff:Vector"), ("pos:Vector", f"{a}_diff:Vector#2")]
    return nodes, links


# URP's Medium and Low blurs as we read SSAO.hlsl (URP 17; docs/performance.md, SSAO): bilinear taps at these
# texel offsets each side of the pixel, with these weights, along x then along y (Kawase: its one pass of four
# diagonal taps at half-texel offsets, weight ¼ each, is the same as ½-texel taps of weight ½ along x then y).
# Neither weighs by depth or normals. High is the depth- and normal-guided bilateral blur (Blur Size).
BLUR_TAPS = {"MEDIUM": ((0.53805, 0.44908), (2.06278, 0.05092)),  # URP's GaussianBlur: 2 bilinear steps a side
             "LOW": ((0.5, 0.5),)}  # URP's KawaseBlurFilter at iteration 0
BLUR_QUALITIES = ("LOW", "MEDIUM", "HIGH")  # the Blur Quality input: 0, 1, 2
BLUR_LABELS = {"": "", "LOW": "Kawase blur", "MEDIUM": "Gaussian blur", "HIGH": ""}


def pixel_weights(taps) -> list:
    """The weight of the texel at 0, 1, 2... along the axis of bilinear taps at ± offset (symmetric): what the
    group's nearest-texel reads weigh, the same sum as URP's bilinear reads."""
    weights: dict = {}
    for offset, weight in taps:
        low = math.floor(offset)
        for texel, share in ((low, 1.0 - (offset - low)), (low + 1, offset - low)):
            # the centre texel takes the share of both taps (+ and -); any other, that of the tap on its side
            weights[texel] = weights.get(texel, 0.0) + weight * share * (2.0 if texel == 0 else 1.0)
    return [weights.get(k, 0.0) for k in range(max(weights) + 1)]


def _tap_blur(quality: str, source: str, half: bool = False) -> tuple[dict, list, str]:
    """URP's ``quality`` blur of ``source`` (a node's output) as nearest-texel reads (Map UV) at whole-texel
    offsets, clamped to the frame, along x then y, twice as far apart with Downsample (URP blurs its half-resolution
    texture). ``half``: ``source`` is a half-resolution buffer (the placed group's Downsample), blurred on its own
    texels, one apart. Returns the nodes, the links and the blurred value's output."""
    f, q = "blur", quality.lower()
    weights = pixel_weights(BLUR_TAPS[quality])
    nodes = {
        f"{q}_info": Node("CompositorNodeImageInfo", frame=f, hide_unused=True),
        f"{q}_size": Node("ShaderNodeSeparateXYZ", label="Width, height", frame=f),
        f"{q}_tx": math_node("DIVIDE", "1 / width", f, Value=1.0),
        f"{q}_ty": math_node("DIVIDE", "1 / height", f, Value=1.0),
        f"{q}_scale": math_node("MULTIPLY_ADD", "1, or 2 downsampled", f, Value_001=1.0, Value_002=1.0),
        f"{q}_sx": math_node("MULTIPLY", "", f),
        f"{q}_sy": math_node("MULTIPLY", "", f),
        # Z 1: Map UV takes the UV's third component as its mask (the UV pass's coverage)
        f"{q}_step_x": _xyz("Step along x", f, Z=1.0),
        f"{q}_step_y": _xyz("Step along y", f, Z=1.0),
        f"{q}_texel": _xyz("Texel size", f),
        f"{q}_lo": _vmath("MULTIPLY", "First texel's centre", f, Vector_001=(0.5, 0.5, 0.0)),
        f"{q}_hi": _vmath("SUBTRACT", "Last texel's centre", f, Vector=(1.0, 1.0, 1.0)),
        f"{q}_coords": Node("CompositorNodeImageCoordinates", frame=f, hide_unused=True),
    }
    links = [
        ("in:Depth", f"{q}_info:Image"), (f"{q}_info:Resolution", f"{q}_size:Vector"),
        (f"{q}_size:X", f"{q}_tx:Value#2"), (f"{q}_size:Y", f"{q}_ty:Value#2"),
        ("in:Downsample", f"{q}_scale:Value"),
        (f"{q}_tx:Value", f"{q}_sx:Value"), (f"{q}_scale:Value", f"{q}_sx:Value#2"),
        (f"{q}_ty:Value", f"{q}_sy:Value"), (f"{q}_scale:Value", f"{q}_sy:Value#2"),
        (f"{q}_sx:Value", f"{q}_step_x:X"), (f"{q}_sy:Value", f"{q}_step_y:Y"),
        (f"{q}_tx:Value", f"{q}_texel:X"), (f"{q}_ty:Value", f"{q}_texel:Y"),
        (f"{q}_texel:Vector", f"{q}_lo:Vector"), (f"{q}_lo:Vector", f"{q}_hi:Vector#2"),
        ("in:Depth", f"{q}_coords:Image"),
    ]
    if half:  # its own size and texels; one texel apart
        links = [(f"{q}_tx:Value" if a == f"{q}_sx:Value" else f"{q}_ty:Value" if a == f"{q}_sy:Value" else
                  source if a == "in:Depth" else a, b) for a, b in links
                 if b.split(":")[0] not in (f"{q}_scale", f"{q}_sx", f"{q}_sy")]
        for key in (f"{q}_scale", f"{q}_sx", f"{q}_sy"):
            del nodes[key]
    for axis in ("x", "y"):
        p = f"{q}_{axis}"
        nodes[f"{p}_0"] = math_node("MULTIPLY", f"Centre × {weights[0]:.5f}", f, Value_001=weights[0])
        links.append((source, f"{p}_0:Value"))
        for k in range(1, len(weights)):
            for sign, clamp, bound in ((1, "MINIMUM", "hi"), (-1, "MAXIMUM", "lo")):
                t = f"{p}_{'+' if sign > 0 else '-'}{k}"
                nodes[f"{t}_uv"] = _vmath("MULTIPLY_ADD", f"{sign * k:+d} texel along {axis}", f,
                                          Vector_001=(sign * k, sign * k, 1.0))
                nodes[f"{t}_in"] = _vmath(clamp, "Within the frame", f)
                nodes[f"{t}_read"] = Node("CompositorNodeMapUV", frame=f, inputs={"Interpolation": "Nearest"})
                nodes[f"{t}_r"] = Node("CompositorNodeSeparateColor", frame=f, hide_unused=True)
                links += [(f"{q}_step_{axis}:Vector", f"{t}_uv:Vector"), (f"{q}_coords:Normalized", f"{t}_uv:Vector#3"),
                          (f"{t}_uv:Vector", f"{t}_in:Vector"), (f"{q}_{bound}:Vector", f"{t}_in:Vector#2"),
                          (source, f"{t}_read:Image"), (f"{t}_in:Vector", f"{t}_read:UV"),
                          (f"{t}_read:Image", f"{t}_r:Image")]
            nodes[f"{p}_pair{k}"] = math_node("ADD", f"±{k}", f)
            nodes[f"{p}_{k}"] = math_node("MULTIPLY_ADD", f"+ {weights[k]:.5f} × that", f, Value_001=weights[k])
            links += [(f"{p}_+{k}_r:Red", f"{p}_pair{k}:Value"), (f"{p}_-{k}_r:Red", f"{p}_pair{k}:Value#2"),
                      (f"{p}_pair{k}:Value", f"{p}_{k}:Value"), (f"{p}_{k - 1}:Value", f"{p}_{k}:Value#3")]
        source = f"{p}_{len(weights) - 1}:Value"
    return nodes, links, source


# The lights' share of the lighting passes, as URP splits its lit pass: ambient (sky, probes) darkened fully by the
# occlusion, the lights by Direct Lighting Strength × occlusion. Both engines deliver the diffuse and glossy light
# whole (EEVEE's Diffuse Light pass holds direct and indirect together; Cycles' two passes add up to it, and Cycles
# counts the world's light as direct), so the split is made the same way in both: the world's ambient on an open
# surface (Ambient, URP's ambient of a uniform sky) is taken off the light, and what is left is the lights'.
_LIGHTS = {"diffuse_total": ("Diffuse Direct", "Diffuse Indirect", "diffuse:A_Color"),
           "glossy_total": ("Glossy Direct", "Glossy Indirect", "glossy:A_Color")}
# The nodes that apply the occlusion in the lighting (not built with After Opaque alone).
_LIT_PASS = {"direct_amount", "direct_factor", "diffuse", "glossy", "direct", "lit", "indirect", "indirect_ao",
             "direct_ao", "sum", "with_emission", "diffuse_total", "diffuse_lamps", "diffuse_open", "glossy_total",
             "glossy_lamps", "glossy_open"}


def _one_surface_normal(center: str = "in:Normal", uv: str = "") -> tuple[dict, list, str]:
    """The Normal pass's normal where it is one surface's (length over GUIDE_UNIT_LENGTH), else that of the
    neighbour (left, right, down, up; one surface's first, then the nearest in direction): what the High blur is
    guided by. ``center`` and ``uv``: the pixel's Normal pass value and 0..1 centre where it is not this pixel
    (the placed group's Downsample: the block's first pixel, read on the half-resolution buffer). Returns the
    nodes, the links and the normal's output."""
    f = "blur"
    nodes = {
        "os_info": Node("CompositorNodeImageInfo", frame=f, hide_unused=True),
        "os_size": Node("ShaderNodeSeparateXYZ", label="Width, height", frame=f),
        "os_tx": math_node("DIVIDE", "1 / width", f, Value=1.0),
        "os_ty": math_node("DIVIDE", "1 / height", f, Value=1.0),
        "os_texel": _xyz("Texel size", f, Z=1.0),  # Z 1: Map UV takes the UV's third component as its mask
        "os_lo": _vmath("MULTIPLY", "First texel's centre", f, Vector_001=(0.5, 0.5, 0.0)),
        "os_hi": _vmath("SUBTRACT", "Last texel's centre", f, Vector=(1.0, 1.0, 1.0)),
        "os_coords": Node("CompositorNodeImageCoordinates", frame=f, hide_unused=True),
        "os_length": _vmath("LENGTH", "Normal pass's length", f),
        "os_one": math_node("GREATER_THAN", "One surface's", f, Value_001=GUIDE_UNIT_LENGTH),
        "os_pick": Node("ShaderNodeMix", label="Guide normal: the pass's, else a neighbour's", frame=f,
                        props={"data_type": "VECTOR"}),
    }
    links = [
        ("in:Normal", "os_info:Image"), ("os_info:Resolution", "os_size:Vector"),
        ("os_size:X", "os_tx:Value#2"), ("os_size:Y", "os_ty:Value#2"),
        ("os_tx:Value", "os_texel:X"), ("os_ty:Value", "os_texel:Y"),
        ("os_texel:Vector", "os_lo:Vector"), ("os_lo:Vector", "os_hi:Vector#2"), ("in:Normal", "os_coords:Image"),
        ("in:Normal", "os_length:Vector"), ("os_length:Value", "os_one:Value"),
        ("os_one:Value", "os_pick:Factor_Float"), ("in:Normal", "os_pick:B_Vector"),
    ]
    best = score = ""
    for k, (dx, dy) in enumerate(((-1, 0), (1, 0), (0, -1), (0, 1))):
        t = f"os_{k}"
        nodes.update({
            f"{t}_uv": _vmath("MULTIPLY_ADD", f"Neighbour ({dx:+d}, {dy:+d})", f, Vector_001=(dx, dy, 1.0)),
            f"{t}_lo": _vmath("MAXIMUM", "Within the frame", f),
            f"{t}_in": _vmath("MINIMUM", "", f),
            f"{t}_read": Node("CompositorNodeMapUV", frame=f, inputs={"Interpolation": "Nearest"}),
            f"{t}_rgb": Node("CompositorNodeSeparateColor", frame=f, hide_unused=True),
            f"{t}_n": _xyz("Its normal", f),
            f"{t}_dot": _vmath("DOT_PRODUCT", "· this pixel's", f),
            f"{t}_len": _vmath("LENGTH", "", f),
            f"{t}_one": math_node("GREATER_THAN", "One surface's", f, Value_001=GUIDE_UNIT_LENGTH),
            f"{t}_score": math_node("MULTIPLY_ADD", "4 × one surface's + dot", f, Value_001=4.0),
        })
        links += [("os_texel:Vector", f"{t}_uv:Vector"), (uv or "os_coords:Normalized", f"{t}_uv:Vector#3"),
                  (f"{t}_uv:Vector", f"{t}_lo:Vector"), ("os_lo:Vector", f"{t}_lo:Vector#2"),
                  (f"{t}_lo:Vector", f"{t}_in:Vector"), ("os_hi:Vector", f"{t}_in:Vector#2"),
                  ("in:Normal", f"{t}_read:Image"), (f"{t}_in:Vector", f"{t}_read:UV"),
                  (f"{t}_read:Image", f"{t}_rgb:Image"), (f"{t}_rgb:Red", f"{t}_n:X"),
                  (f"{t}_rgb:Green", f"{t}_n:Y"), (f"{t}_rgb:Blue", f"{t}_n:Z"),
                  (f"{t}_n:Vector", f"{t}_dot:Vector"), ("in:Normal", f"{t}_dot:Vector#2"),
                  (f"{t}_n:Vector", f"{t}_len:Vector"), (f"{t}_len:Value", f"{t}_one:Value"),
                  (f"{t}_one:Value", f"{t}_score:Value"), (f"{t}_dot:Value", f"{t}_score:Value#3")]
        if not best:
            best, score = f"{t}_n:Vector", f"{t}_score:Value"
            continue
        nodes.update({f"{t}_better": math_node("GREATER_THAN", "Better", f),
                      f"{t}_best": Node("ShaderNodeMix", label="The best so far", frame=f,
                                        props={"data_type": "VECTOR"}),
                      f"{t}_max": math_node("MAXIMUM", "Its score", f)})
        links += [(f"{t}_score:Value", f"{t}_better:Value"), (score, f"{t}_better:Value#2"),
                  (f"{t}_better:Value", f"{t}_best:Factor_Float"), (best, f"{t}_best:A_Vector"),
                  (f"{t}_n:Vector", f"{t}_best:B_Vector"), (score, f"{t}_max:Value"),
                  (f"{t}_score:Value", f"{t}_max:Value#2")]
        best, score = f"{t}_best:Result_Vector", f"{t}_max:Value"
    links.append((best, "os_pick:A_Vector"))
    if center != "in:Normal" or uv:  # the pass's value at another pixel: that pixel's, the neighbours' reads kept
        links = [(center if a == "in:Normal" and not b.endswith("_read:Image") and b != "os_info:Image" else a, b)
                 for a, b in links if not (uv and b == "os_coords:Image")]
        if uv:
            del nodes["os_coords"]
    return nodes, links, "os_pick:Result_Vector"


def _lights_and_after_opaque(nodes: dict, links: list, after_opaque: bool | None) -> tuple[dict, list]:
    """``ambient_occlusion``'s light split and After Opaque: direct light becomes the lights' share,
    max(direct + indirect - Ambient, 0) × colour per pass (``_LIGHTS``); After Opaque (URP's SSAO_AfterOpaque pass,
    blended One SrcAlpha: the colour × (1 - occlusion)) takes the image itself × (1 - occlusion). ``after_opaque``
    None builds both, picked by the After Opaque input; True or False only that one."""
    nodes, links = dict(nodes), list(links)
    for total, (direct, indirect, target) in _LIGHTS.items():
        kind = total.split("_")[0]
        nodes[total] = _vmath("ADD", f"{kind.title()} light, direct + indirect", "light")
        nodes[f"{kind}_lamps"] = _vmath("SUBTRACT", "- ambient", "light")
        nodes[f"{kind}_open"] = _vmath("MAXIMUM", "The lights' share", "light", Vector_001=(0.0, 0.0, 0.0))
        links = [(f"{kind}_open:Vector" if (a, b) == (f"in:{direct}", target) else a, b) for a, b in links]
        links += [(f"in:{direct}", f"{total}:Vector"), (f"in:{indirect}", f"{total}:Vector#2"),
                  (f"{total}:Vector", f"{kind}_lamps:Vector"), ("in:Ambient", f"{kind}_lamps:Vector#2"),
                  (f"{kind}_lamps:Vector", f"{kind}_open:Vector")]
    nodes["opaque"] = mix("After Opaque: image × (1 - occlusion)", "light", "MULTIPLY", Factor_Float=1.0)
    links += [("in:Image", "opaque:A_Color"), ("indirect_factor:Value", "opaque:B_Color")]
    if after_opaque is None:
        nodes["after_opaque"] = mix("Lit pass or After Opaque", "light")
        links = [("after_opaque:Result_Color", b) if (a, b) == ("with_emission:Result_Color", "alpha:Image") else (a, b)
                 for a, b in links]
        links += [("in:After Opaque", "after_opaque:Factor_Float"),
                  ("with_emission:Result_Color", "after_opaque:A_Color"), ("opaque:Result_Color", "after_opaque:B_Color")]
    elif after_opaque:
        nodes = {key: node for key, node in nodes.items() if key not in _LIT_PASS}
        links = [a == "with_emission:Result_Color" and ("opaque:Result_Color", b) or (a, b) for a, b in links
                 if a.split(":")[0] not in _LIT_PASS - {"with_emission"} and b.split(":")[0] not in _LIT_PASS]
    else:
        del nodes["opaque"]
        links = [(a, b) for a, b in links if not b.startswith("opaque:")]
    return nodes, links


def _camera_sockets(spec: GroupSpec) -> list:
    return [spec.input(name) for name in CAMERA_INPUTS]


def ambient_occlusion(samples: int = 0, method: str = "", downsample: bool | None = None,
                      blur: str = "", normal_source: str = "DEPTH_NORMALS", normal_quality: str = "",
                      after_opaque: bool | None = None) -> GroupSpec:
    """URP's SSAO renderer feature: the occlusion, blurred, applied in the lighting, from the render passes.

    The occlusion is URP's, computed here from the depth and normal passes (``screen_space_ao``), or with Use
    Engine Occlusion on, saturate((1 - AO pass) × Intensity) × saturate(1 - depth / Falloff Distance) from the
    engine's own AO pass. Either is blurred with the depth and normals as the guide (one surface's normal per
    pixel: ``_one_surface_normal``) and is zero beyond Falloff Distance. Downsampled, the placed group (``variant``)
    computes URP's occlusion on a half-resolution buffer, a texel per 2 x 2 pixels, blurs it there (Blur Size in
    its texels, the High blur guided by the block's first pixel's depth and normal) and brings it back to full
    resolution bilinearly, as URP's lit pass samples its half-resolution texture; the general group emulates that
    at full resolution (every pixel its block's texel, the blur's reach doubled), at full resolution's cost. As URP
    does in its lit pass, ambient light is multiplied by 1 - occlusion and the lights' light by 1 - Direct Lighting
    Strength × occlusion; emission is left alone. The lights' light = max(Diffuse Direct + Indirect - Ambient, 0)
    × Diffuse Color + the same for glossy (``_lights_and_after_opaque``: the same in both engines); the rest of
    the image counts as ambient. With After Opaque (``after_opaque``: True only that, None both, picked by the
    After Opaque input) the whole image is multiplied by 1 - occlusion instead, as URP's After Opaque pass does.

    The blur is URP's for Blur Quality: High (2) the bilateral blur above, Blender's Bilateral Blur of Blur Size;
    Medium (1) URP's Gaussian and Low (0) its Kawase (``BLUR_TAPS``), taps of the occlusion alone, not guided.

    With ``method`` (``variant``), the group is built for one method: URP's SSAO of ``samples`` samples at one
    resolution (``downsample``), or the engine's AO pass alone, and with ``blur`` for that Blur Quality's blur
    alone; its inputs stay those of the general group. ``normal_source`` DEPTH (URP's Source Depth, only in a
    variant) rebuilds the normals from the depth pass at ``normal_quality``: the group then reads no Normal pass
    and guides the bilateral blur by that normal. The general group (the Add menu's) is Source Depth Normals
    only: it reads the Normal pass.
    """
    ssao = screen_space_ao()
    noise = "" if method == "ENGINE" else method
    inner = _factory(screen_space_ao, samples, noise, downsample, normal_source, normal_quality)
    through = [s for s in ssao.inputs if s.name not in ("Depth", "Normal")]
    nodes = {
        "ssao": Node("CompositorNodeGroup", label="URP SSAO", frame="amount", group=inner),
        "open": math_node("SUBTRACT", "1 - AO pass", "amount", Value=1.0),
        "by_depth": math_node("DIVIDE", "Depth / Falloff", "amount"),
        "falloff": math_node("SUBTRACT", "Falloff", "amount", True, Value=1.0),
        "intense": math_node("MULTIPLY", "× Intensity", "amount"),
        "engine_amount": math_node("MULTIPLY", "Saturate", "amount", True),
        "amount": Node("ShaderNodeMix", label="URP's or the engine's", frame="amount", props={"data_type": "FLOAT"}),
        "log_depth": math_node("LOGARITHM", "ln depth", "blur", Value_001=2.718281828459045),
        "guide_depth": math_node("MULTIPLY", "Depth guide", "blur", Value_001=4.0),
        "normal_xyz": Node("ShaderNodeSeparateXYZ", frame="blur"),
        "guide": Node("CompositorNodeCombineColor", label="Guide: depth, normal", frame="blur",
                      inputs={"Alpha": 1.0}),
        "blur_size": math_node("MULTIPLY_ADD", "Blur Size, twice if downsampled", "blur"),
        "blur": Node("CompositorNodeBilateralblur", label="Depth-guided blur", frame="blur",
                     inputs={"Threshold": 0.1}),
        "blurred": Node("ShaderNodeSeparateXYZ", label="Blurred", frame="blur"),
        "near": math_node("LESS_THAN", "Nearer than Falloff", "blur"),
        "occlusion": math_node("MULTIPLY", "Nothing beyond it", "blur", True),
        "indirect_factor": math_node("SUBTRACT", "1 - occlusion", "light", Value=1.0),
        "direct_amount": math_node("MULTIPLY", "Strength × occlusion", "light"),
        "direct_factor": math_node("SUBTRACT", "1 - strength × occlusion", "light", Value=1.0),
        "diffuse": mix("Diffuse direct × colour", "light", "MULTIPLY", Factor_Float=1.0),
        "glossy": mix("Glossy direct × colour", "light", "MULTIPLY", Factor_Float=1.0),
        "direct": mix("Direct light", "light", "ADD", Factor_Float=1.0),
        "lit": mix("Direct + emission", "light", "ADD", Factor_Float=1.0),
        "indirect": mix("Image - direct - emission", "light", "SUBTRACT", Factor_Float=1.0),
        "indirect_ao": mix("Indirect × factor", "light", "MULTIPLY", Factor_Float=1.0),
        "direct_ao": mix("Direct × factor", "light", "MULTIPLY", Factor_Float=1.0),
        "sum": mix("Indirect + direct", "light", "ADD", Factor_Float=1.0),
        "with_emission": mix("+ emission", "light", "ADD", Factor_Float=1.0),
        "split": Node("CompositorNodeSeparateColor", frame="light"),
        "alpha": Node("CompositorNodeSetAlpha", label="Keep alpha", frame="light", inputs={"Type": "Replace Alpha"}),
    }
    links = [(f"in:{s.name}", f"ssao:{s.name}") for s in through] + [
        ("in:Depth", "ssao:Depth"), ("in:Normal", "ssao:Normal"),
        ("in:Occlusion", "open:Value#2"),
        ("in:Depth", "by_depth:Value"),
        ("in:Falloff Distance", "by_depth:Value#2"),
        ("by_depth:Value", "falloff:Value#2"),
        ("open:Value", "intense:Value"),
        ("in:Intensity", "intense:Value#2"),
        ("intense:Value", "engine_amount:Value"),
        ("falloff:Value", "engine_amount:Value#2"),
        ("in:Use Engine Occlusion", "amount:Factor_Float"),
        ("ssao:Occlusion", "amount:A_Float"),
        ("engine_amount:Value", "amount:B_Float"),
        ("amount:Result_Float", "blur:Image"),
        ("in:Depth", "log_depth:Value"),
        ("log_depth:Value", "guide_depth:Value"),
        ("in:Normal", "normal_xyz:Vector"),
        ("guide_depth:Value", "guide:Red"),
        ("normal_xyz:X", "guide:Green"),
        ("normal_xyz:Z", "guide:Blue"),
        ("guide:Image", "blur:Determinator"),
        ("in:Downsample", "blur_size:Value"), ("in:Blur Size", "blur_size:Value#2"),
        ("in:Blur Size", "blur_size:Value#3"),
        ("blur_size:Value", "blur:Size"),
        ("blur:Image", "blurred:Vector"),
        ("in:Depth", "near:Value"),
        ("in:Falloff Distance", "near:Value#2"),
        ("near:Value", "occlusion:Value#2"),
        ("occlusion:Value", "indirect_factor:Value#2"),
        ("in:Direct Lighting Strength", "direct_amount:Value"),
        ("occlusion:Value", "direct_amount:Value#2"),
        ("direct_amount:Value", "direct_factor:Value#2"),
        ("in:Diffuse Direct", "diffuse:A_Color"),
        ("in:Diffuse Color", "diffuse:B_Color"),
        ("in:Glossy Direct", "glossy:A_Color"),
        ("in:Glossy Color", "glossy:B_Color"),
        ("diffuse:Result_Color", "direct:A_Color"),
        ("glossy:Result_Color", "direct:B_Color"),
        ("direct:Result_Color", "lit:A_Color"),
        ("in:Emission", "lit:B_Color"),
        ("in:Image", "indirect:A_Color"),
        ("lit:Result_Color", "indirect:B_Color"),
        ("indirect:Result_Color", "indirect_ao:A_Color"),
        ("indirect_factor:Value", "indirect_ao:B_Color"),
        ("direct:Result_Color", "direct_ao:A_Color"),
        ("direct_factor:Value", "direct_ao:B_Color"),
        ("indirect_ao:Result_Color", "sum:A_Color"),
        ("direct_ao:Result_Color", "sum:B_Color"),
        ("sum:Result_Color", "with_emission:A_Color"),
        ("in:Emission", "with_emission:B_Color"),
        ("in:Image", "split:Image"),
        ("with_emission:Result_Color", "alpha:Image"),
        ("split:Alpha", "alpha:Alpha"),
        ("alpha:Image", "out:Image"),
        ("occlusion:Value", "out:Occlusion"),
    ]
    half = bool(downsample)  # the placed group's Downsample: blurred at half resolution, then brought back
    if half:
        nodes.update({
            "up_coords": Node("CompositorNodeImageCoordinates", frame="blur", hide_unused=True),
            "up_uv": _vmath("ADD", "z 1: Map UV multiplies by it", "blur", Vector_001=(0.0, 0.0, 1.0)),
            "up": lookup("Back to full resolution, bilinear", "blur"),
            "up_r": Node("CompositorNodeSeparateColor", frame="blur", hide_unused=True),
        })
        links = [("ssao:Texel Depth" if (a, b) == ("in:Depth", "log_depth:Value") else a, b) for a, b in links
                 if b != "blur_size:Value" and not b.startswith("blur_size:Value#")]
        links = [("in:Blur Size" if a == "blur_size:Value" else a, b) for a, b in links]
        del nodes["blur_size"]
        links += [("in:Depth", "up_coords:Image"), ("up_coords:Normalized", "up_uv:Vector"),
                  ("up_uv:Vector", "up:UV"), ("up:Image", "up_r:Image"), ("up_r:Red", "occlusion:Value")]
    blurs = {}  # Blur Quality -> the blurred occlusion
    for quality in BLUR_QUALITIES[:2]:
        if blur in ("", quality):
            more, wires, blurs[quality] = _tap_blur(quality, "amount:Result_Float", half)
            nodes.update(more)
            links += wires
    if blur in ("", "HIGH"):
        blurs["HIGH"] = "blurred:X"
    else:  # no bilateral blur
        bilateral = {"log_depth", "guide_depth", "normal_xyz", "guide", "blur_size", "blur", "blurred"}
        nodes = {key: node for key, node in nodes.items() if key not in bilateral}
        links = [(a, b) for a, b in links if a.split(":")[0] not in bilateral and b.split(":")[0] not in bilateral]
    if blur:
        links.append((blurs[blur], "up:Image" if half else "occlusion:Value"))
    else:  # the general group: all three, one picked by Blur Quality
        nodes.update({
            "is_medium": math_node("GREATER_THAN", "Medium or High", "blur", Value_001=0.5),
            "is_high": math_node("GREATER_THAN", "High", "blur", Value_001=1.5),
            "low_medium": Node("ShaderNodeMix", label="Kawase or Gaussian", frame="blur",
                               props={"data_type": "FLOAT"}),
            "picked": Node("ShaderNodeMix", label="Or bilateral", frame="blur", props={"data_type": "FLOAT"}),
        })
        links += [("in:Blur Quality", "is_medium:Value"), ("in:Blur Quality", "is_high:Value"),
                  ("is_medium:Value", "low_medium:Factor_Float"), (blurs["LOW"], "low_medium:A_Float"),
                  (blurs["MEDIUM"], "low_medium:B_Float"),
                  ("is_high:Value", "picked:Factor_Float"), ("low_medium:Result_Float", "picked:A_Float"),
                  (blurs["HIGH"], "picked:B_Float"), ("picked:Result_Float", "occlusion:Value")]
    if "normal_xyz" in nodes:  # the bilateral blur's guide normal: one surface's per pixel in both engines
        if normal_source == "DEPTH":  # no Normal pass: the normal rebuilt from depth
            more, wires, guide = {}, [], "ssao:Texel View Normal" if half else "ssao:View Normal"
        else:
            more, wires, guide = _one_surface_normal(*(("ssao:Texel Normal", "ssao:Texel UV") if half else ()))
        nodes.update(more)
        links = [(guide if (a, b) == ("in:Normal", "normal_xyz:Vector") else a, b) for a, b in links] + wires
    if normal_source == "DEPTH":  # no Normal pass
        links = [link for link in links if link != ("in:Normal", "ssao:Normal")]
    if method:  # one method built, not both (the compositor evaluates every linked node)
        drop = {"ssao"} if method == "ENGINE" else {"open", "intense", "engine_amount", "by_depth", "falloff"}
        source = "engine_amount:Value" if method == "ENGINE" else "ssao:Occlusion"
        nodes = {key: node for key, node in nodes.items() if key not in drop | {"amount"}}
        links = [("amount:Result_Float" == a and source or a, b) for a, b in links
                 if a.split(":")[0] not in drop and b.split(":")[0] not in drop | {"amount"}]
    nodes, links = _lights_and_after_opaque(nodes, links, after_opaque)
    variant = ", ".join(filter(None, [f"{samples} samples" if samples else "", NOISE_LABELS.get(method, "Engine"),
                                      {None: "", False: "", True: "half resolution"}[downsample],
                                      BLUR_LABELS[blur], _source_label(normal_source, normal_quality),
                                      "After Opaque" if after_opaque else ""]))
    params = [s for s in through if s.name not in ("Blue Noise Texture", "Downsample", *CAMERA_INPUTS)]
    return GroupSpec(
        name="URP Ambient Occlusion" + (f" ({variant})" if method else ""),
        tree_type="CompositorNodeTree",
        version=8,
        description="Screen-space ambient occlusion as URP's renderer feature computes and applies it: from the "
        "depth and normal passes and the camera (or the engine's AO pass), blurred, applied to indirect and "
        "direct light",
        inputs=[
            Socket("Image", "COLOR", default=(0.0, 0.0, 0.0, 1.0), description="The rendered image"),
            _pass("Occlusion", "FLOAT", "The engine's Ambient Occlusion pass (1 = open, 0 = fully occluded), read "
                  "with Use Engine Occlusion"),
            _pass("Depth", "FLOAT"),
            _pass("Normal", "VECTOR"),
            _pass("Diffuse Direct"),
            _pass("Diffuse Color"),
            _pass("Glossy Direct"),
            _pass("Glossy Color"),
            _pass("Emission"),
            _pass("Diffuse Indirect", description="The Diffuse Indirect pass (Cycles; EEVEE's Diffuse Light holds "
                  "both)"),
            _pass("Glossy Indirect", description="The Glossy Indirect pass (Cycles; EEVEE's Glossy Light holds "
                  "both)"),
            *params,
            Socket("Direct Lighting Strength", "FLOAT", default=0.901, min=0.0, max=1.0, subtype="FACTOR",
                   description="How much of the occlusion also darkens direct light (Unity: Direct Lighting "
                   "Strength)"),
            Socket("Blur Quality", "INT", default=2, min=0, max=2,
                   description="URP's blur of the occlusion: 0 Low (Kawase), 1 Medium (Gaussian), 2 High "
                   "(bilateral, guided by depth and normals) (Unity: Blur Quality)"),
            Socket("Blur Size", "INT", default=4, min=0, max=16,
                   description="Radius in pixels of the depth-guided (High) blur of the occlusion"),
            *(s for s in through if s.name == "Downsample"),
            Socket("Use Engine Occlusion", "BOOL", default=False,
                   description="Take the occlusion from the engine's AO pass instead of computing URP's"),
            Socket("Ambient", "COLOR", default=(0.0, 0.0, 0.0, 1.0),
                   description="The world's light on an open surface, URP's ambient (the apply sets it from the "
                   "world): the share of each pass darkened fully; the rest is the lights'"),
            Socket("After Opaque", "BOOL", default=False,
                   description="Multiply the whole image by 1 - occlusion instead of darkening the lighting "
                   "(Unity: After Opaque)"),
            *(s for s in through if s.name == "Blue Noise Texture"),
            *_camera_sockets(ssao),
        ],
        outputs=[Socket("Image", "COLOR"), Socket("Occlusion", "FLOAT", description="The occlusion applied, 0..1")],
        frames={"amount": "The occlusion: URP's SSAO, or the engine's AO pass × Intensity × falloff",
                "blur": "URP's blur of Blur Quality (twice as wide if downsampled), nothing beyond Falloff Distance",
                "light": "Indirect × (1 - occlusion), direct × (1 - strength × occlusion)"},
        nodes=nodes,
        links=links,
    )
