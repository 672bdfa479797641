"""Node groups of the "Compute shaders" chapter: rendering baked simulations in both engines.

Unity draws its compute buffers directly (RenderPrimitives, RenderMeshIndirect); here the simulation is baked
into a Bake node (Blender's own bake format, written by ``addon.sim.bakefile``) and these groups draw it:
ParticleFun's points, coloured by life in their material; boids as instances of a bird mesh turned to their
heading; skinned boids as a flapping bird whose pose per boid comes from the baked pose table (Unity's
vertexAnimation buffer), blended between poses with Frame Interpolation.
"""

import dataclasses
import functools

from .spec import GroupSpec, Node, Socket, math_node

LIFE = "life"  # particle attribute: seconds left
HEADING = "heading"  # boid attribute: the direction the bird faces (its direction, turned at Rotation Speed)
FRAME = "frame"  # skinned boid attribute: its animation frame, 0 <= frame < the pose count
VERTEX = "urp_vertex"  # on the bird mesh: each vertex's index, kept through Realize Instances
BOID_POSITION, BOID_ROTATION = "urp_boid_position", "urp_boid_rotation"
BAKE = ("GEOMETRY", "Geometry")  # the Bake node's one item
LIVE = "Live"  # the input switching the drawing from the bake to the system's own mesh (Live mode)


def _live(factory):
    """The group with a Live input (docs/simulations.md, "Live mode"): on, it draws the system's own mesh, whose
    vertices the add-on rewrites each frame with the live simulation's state (the attributes a bake frame holds,
    as points), in place of the Bake node's frames."""

    @functools.wraps(factory)
    def spec() -> GroupSpec:
        group = factory()
        links = [("live:Output", dst) if src == "bake:Geometry" else (src, dst) for src, dst in group.links]
        return dataclasses.replace(
            group, version=group.version + 1,
            inputs=[*group.inputs, Socket(LIVE, "BOOL", default=False, description="Draw the live simulation "
                                          "(the system's mesh, stepped as the frame advances) instead of the bake")],
            nodes={**group.nodes, "live_points": Node("GeometryNodeMeshToPoints", label="Live state"),
                   "live": Node("GeometryNodeSwitch", label="Live or baked", props={"input_type": "GEOMETRY"})},
            links=[*links, ("in:Geometry", "live_points:Mesh"), (f"in:{LIVE}", "live:Switch"),
                   ("bake:Geometry", "live:False"), ("live_points:Points", "live:True")])

    return spec


# The particles' render width drives the node "width" of URP Particles: (input, the scene's property) for drivers
# of one Context Property variable each (the active scene's, so the file renders without the add-on and in any
# scene; addon/impl/compute_points.py adds them).
WIDTH_NODE = "width"
WIDTH_DRIVERS = ((0, "render.resolution_x"), (1, "render.resolution_percentage"))
FALLBACK_PIXEL = 0.001  # metres per pixel where the scene has no camera (nothing to measure pixels by)


@_live
def particles() -> GroupSpec:
    """Bake > points of Point Size pixels with the Material (the chapter's RenderPrimitives of MeshTopology.Points,
    whose PSIZE is _PointSize pixels at any distance).

    A point's radius is what spans Point Size pixels of the render where it is: with the active camera's
    projection matrix P (Camera Info: focal length, sensor and its fit, or the orthographic scale) a point at
    eye depth d (along the camera's -Z, from its position) lands x_ndc = P[0][0] × x / w, w = d (perspective)
    or 1 (orthographic), and the render is R = resolution x × percentage / 100 pixels wide, ndc -1..1; so a
    world radius r covers r × P[0][0] × R / (2 w) pixels each side, and Point Size pixels across needs
    r = Point Size × w / (P[0][0] × R). It is turned into the system's space (the length of the view axis
    there) and is 0 behind the camera; with no camera, 1 pixel is FALLBACK_PIXEL metres. The render's width
    comes from drivers on the node "width" (WIDTH_DRIVERS).

    Per point it is one dot product, an add and a maximum (a million points each frame in Live mode): with the
    system's transform M (translation t) and the camera at c looking along f, d = (M p - c) · f = p · (Mᵀ f) +
    (t - c) · f, so r = p · (Mᵀ f × k) + (t - c) · f × k, with k = Point Size / (P[0][0] × R) × the scale to
    the system's space: every factor but p is one value for all the points."""
    return GroupSpec(
        name="URP Particles",
        tree_type="GeometryNodeTree",
        version=3,
        modifier=True,
        description="ParticleFun's baked particles as points of a constant size in pixels (the e-book's Compute "
                    "shaders > ParticleFun)",
        inputs=[
            Socket("Geometry", "GEOMETRY"),
            Socket("Point Size", "FLOAT", default=5.0, min=0.01, max=1000.0,
                   description="Size of each particle on screen, in pixels of the render, at any distance and "
                   "resolution (Unity: Point size, the points' PSIZE)"),
            Socket("Material", "MATERIAL", description="Material of the points (URP Particles: colour and alpha by "
                   "life)"),
        ],
        outputs=[Socket("Geometry", "GEOMETRY")],
        frames={"view": "The active camera: its position, view axis and projection",
                "size": "Radius spanning Point Size pixels at the point's eye depth"},
        nodes={
            "bake": Node("GeometryNodeBake", label="Baked particles", items=[BAKE]),
            "camera": Node("GeometryNodeInputActiveCamera", frame="view"),
            "camera_info": Node("GeometryNodeObjectInfo", label="Camera transform", frame="view",
                                props={"transform_space": "ORIGINAL"}),
            "lens": Node("GeometryNodeCameraInfo", frame="view"),
            "projection": Node("FunctionNodeSeparateMatrix", label="P[0][0]", frame="view"),
            "forward_world": Node("FunctionNodeTransformDirection", label="Camera forward", frame="view",
                                  inputs={"Direction": (0.0, 0.0, -1.0)}),
            "forward": Node("ShaderNodeVectorMath", label="Normalize", frame="view", props={"operation": "NORMALIZE"}),
            "self": Node("GeometryNodeSelfObject", frame="view"),
            "self_info": Node("GeometryNodeObjectInfo", label="System transform", frame="view",
                              props={"transform_space": "ORIGINAL"}),
            "transpose": Node("FunctionNodeTransposeMatrix", label="Transposed", frame="view"),
            "axis_depth": Node("FunctionNodeTransformDirection", label="Depth per unit of the system's space",
                               frame="view"),
            "offset": Node("ShaderNodeVectorMath", label="system - camera", frame="view",
                           props={"operation": "SUBTRACT"}),
            "offset_depth": Node("ShaderNodeVectorMath", label="Eye depth of the system's origin", frame="view",
                                 props={"operation": "DOT_PRODUCT"}),
            WIDTH_NODE: math_node("MULTIPLY", "resolution x × % (driven)", "size", Value=1920.0, Value_001=100.0),
            "per_pixel": math_node("MULTIPLY", "P[0][0] × R × 100", "size"),
            "size100": math_node("MULTIPLY", "Point Size × 100 (percent)", "size", Value_001=100.0),
            "per_depth_world": math_node("DIVIDE", "r / w = Point Size / (P[0][0] × R)", "size"),
            "to_local": Node("FunctionNodeInvertMatrix", frame="size"),
            "axis_local": Node("FunctionNodeTransformDirection", label="View axis in the system's space",
                               frame="size"),
            "local_scale": Node("ShaderNodeVectorMath", label="Length", frame="size", props={"operation": "LENGTH"}),
            "per_depth": math_node("MULTIPLY", "r / w in the system's space", "size"),
            "gradient": Node("ShaderNodeVectorMath", label="× depth per unit", frame="size",
                             props={"operation": "SCALE"}),
            "origin_radius": math_node("MULTIPLY", "× origin's depth", "size"),
            "position": Node("GeometryNodeInputPosition", frame="size"),
            "depth": Node("ShaderNodeVectorMath", label="position · gradient", frame="size",
                          props={"operation": "DOT_PRODUCT"}),
            "radius_perspective": math_node("ADD", "r = Point Size × w / (P[0][0] × R)", "size"),
            "w": Node("GeometryNodeSwitch", label="w: depth, orthographic 1", frame="size",
                      props={"input_type": "FLOAT"}),
            "front": math_node("MAXIMUM", "behind the camera: 0", "size", Value_001=0.0),
            "has_camera": Node("FunctionNodeCompare", label="A camera", frame="size",
                               props={"data_type": "FLOAT", "operation": "GREATER_THAN"}, inputs={"B": 0.0}),
            "fallback": math_node("MULTIPLY", "no camera: 1 px = 1 mm", "size", Value_001=FALLBACK_PIXEL),
            "choose": Node("GeometryNodeSwitch", label="A camera?", frame="size", props={"input_type": "FLOAT"}),
            "radius": Node("GeometryNodeSetPointRadius"),
            "material": Node("GeometryNodeSetMaterial"),
        },
        links=[
            ("in:Geometry", "bake:Geometry"),
            ("camera:Active Camera", "camera_info:Object"),
            ("camera:Active Camera", "lens:Camera"),
            ("lens:Projection Matrix", "projection:Matrix"),
            ("camera_info:Transform", "forward_world:Transform"),
            ("forward_world:Direction", "forward:Vector"),
            ("self:Self Object", "self_info:Object"),
            ("self_info:Transform", "transpose:Matrix"),
            ("forward:Vector", "axis_depth:Direction"),
            ("transpose:Matrix", "axis_depth:Transform"),
            ("self_info:Location", "offset:Vector"),
            ("camera_info:Location", "offset:Vector_001"),
            ("offset:Vector", "offset_depth:Vector"),
            ("forward:Vector", "offset_depth:Vector_001"),
            ("projection:Column 1 Row 1", "per_pixel:Value"),
            (f"{WIDTH_NODE}:Value", "per_pixel:Value_001"),
            ("in:Point Size", "size100:Value"),
            ("size100:Value", "per_depth_world:Value"),
            ("per_pixel:Value", "per_depth_world:Value_001"),
            ("self_info:Transform", "to_local:Matrix"),
            ("forward:Vector", "axis_local:Direction"),
            ("to_local:Matrix", "axis_local:Transform"),
            ("axis_local:Direction", "local_scale:Vector"),
            ("per_depth_world:Value", "per_depth:Value"),
            ("local_scale:Value", "per_depth:Value_001"),
            ("axis_depth:Direction", "gradient:Vector"),
            ("per_depth:Value", "gradient:Scale"),
            ("offset_depth:Value", "origin_radius:Value"),
            ("per_depth:Value", "origin_radius:Value_001"),
            ("position:Position", "depth:Vector"),
            ("gradient:Vector", "depth:Vector_001"),
            ("depth:Value", "radius_perspective:Value"),
            ("origin_radius:Value", "radius_perspective:Value_001"),
            ("lens:Is Orthographic", "w:Switch"),
            ("radius_perspective:Value", "w:False"),
            ("per_depth:Value", "w:True"),
            ("w:Output", "front:Value"),
            ("projection:Column 1 Row 1", "has_camera:A"),
            ("in:Point Size", "fallback:Value"),
            ("has_camera:Result", "choose:Switch"),
            ("fallback:Value", "choose:False"),
            ("front:Value", "choose:True"),
            ("bake:Geometry", "radius:Points"),
            ("choose:Output", "radius:Radius"),
            ("radius:Points", "material:Geometry"),
            ("in:Material", "material:Material"),
            ("material:Geometry", "out:Geometry"),
        ],
    )


def particle_color() -> GroupSpec:
    """The chapter's colour from the ``life`` attribute: l = life × 0.25, (1 - l + 0.1, l + 0.1, 1), alpha l,
    clamped to 0..1 as Unity's colour target clamps; unlit, and blended by its alpha: emission mixed with a
    Transparent BSDF by l, so a particle fades as its life runs out (e-book: "alpha decreases over time, causing
    the pixel to fade away"): life 0 is invisible, life 4 (a respawn's) and more opaque."""
    return GroupSpec(
        name="URP Particle Color",
        tree_type="ShaderNodeTree",
        version=2,
        description="ParticleFun's colour by life: (1 - l + 0.1, l + 0.1, 1, l), l = life / 4, unlit, blended by "
                    "its alpha",
        outputs=[Socket("Shader", "SHADER"), Socket("Color", "COLOR"), Socket("Alpha", "FLOAT")],
        nodes={
            "life": Node("ShaderNodeAttribute", props={"attribute_type": "GEOMETRY", "attribute_name": LIFE}),
            "lerp": math_node("MULTIPLY", "l = life × 0.25", Value_001=0.25),
            "red": math_node("SUBTRACT", "1.1 - l", clamp=True, Value=1.1),
            "green": math_node("ADD", "l + 0.1", clamp=True, Value_001=0.1),
            "alpha": math_node("MAXIMUM", "alpha = l", clamp=True, Value_001=0.0),
            "rgb": Node("ShaderNodeCombineColor", inputs={"Blue": 1.0}),
            "emit": Node("ShaderNodeEmission", inputs={"Strength": 1.0}),
            "clear": Node("ShaderNodeBsdfTransparent", inputs={"Color": (1.0, 1.0, 1.0, 1.0)}),
            "blend": Node("ShaderNodeMixShader", label="Blend by alpha"),
        },
        links=[
            ("life:Fac", "lerp:Value"),
            ("lerp:Value", "red:Value_001"),
            ("lerp:Value", "green:Value"),
            ("lerp:Value", "alpha:Value"),
            ("red:Value", "rgb:Red"),
            ("green:Value", "rgb:Green"),
            ("rgb:Color", "emit:Color"),
            ("alpha:Value", "blend:Fac"),
            ("clear:BSDF", "blend:Shader"),
            ("emit:Emission", "blend:Shader#2"),
            ("blend:Shader", "out:Shader"),
            ("rgb:Color", "out:Color"),
            ("alpha:Value", "out:Alpha"),
        ],
    )


def _turned(frame: str) -> dict:
    """Nodes turning +Y to the baked heading with +Z kept up (Unity's create_matrix(position, direction, up))."""
    return {
        "heading": Node("GeometryNodeInputNamedAttribute", frame=frame, props={"data_type": "FLOAT_VECTOR"},
                        inputs={"Name": HEADING}),
        "face": Node("FunctionNodeAlignRotationToVector", label="Face the heading (Y)", frame=frame,
                     props={"axis": "Y", "pivot_axis": "AUTO"}),
        "up": Node("FunctionNodeAlignRotationToVector", label="Keep up (Z)", frame=frame,
                   props={"axis": "Z", "pivot_axis": "Y"}, inputs={"Vector": (0.0, 0.0, 1.0)}),
    }


_TURN_LINKS = [("heading:Attribute", "face:Vector"), ("face:Rotation", "up:Rotation")]


@_live
def boids() -> GroupSpec:
    """Bake > an instance of the Bird on every boid, turned to its heading (RenderMeshIndirect of boidMesh)."""
    return GroupSpec(
        name="URP Boids",
        tree_type="GeometryNodeTree",
        version=1,
        modifier=True,
        description="Instanced flocking: the baked boids as instances of a bird mesh facing their heading "
                    "(the e-book's Compute shaders > Instanced flocking)",
        inputs=[
            Socket("Geometry", "GEOMETRY"),
            Socket("Bird", "OBJECT", description="The mesh drawn for every boid, facing +Y with +Z up (empty: "
                   "the add-on's bird)"),
            Socket("Bird Scale", "FLOAT", default=1.0, min=0.0, max=100.0,
                   description="Scale of each instance (Unity: the boid prefab's scale)"),
        ],
        outputs=[Socket("Geometry", "GEOMETRY")],
        frames={"turn": "Rotation from the heading"},
        nodes={
            "bake": Node("GeometryNodeBake", label="Baked boids", items=[BAKE]),
            "bird": Node("GeometryNodeObjectInfo", props={"transform_space": "ORIGINAL"},
                         inputs={"As Instance": True}),
            **_turned("turn"),
            "instance": Node("GeometryNodeInstanceOnPoints"),
        },
        links=[
            ("in:Geometry", "bake:Geometry"),
            ("in:Bird", "bird:Object"),
            *_TURN_LINKS,
            ("bake:Geometry", "instance:Points"),
            ("bird:Geometry", "instance:Instance"),
            ("up:Rotation", "instance:Rotation"),
            ("in:Bird Scale", "instance:Scale"),
            ("instance:Instances", "out:Geometry"),
        ],
    )


@_live
def skinned_boids() -> GroupSpec:
    """Bake > every boid's bird in the pose of its own frame: vertex v of pose p is point p × V + v of the Poses
    mesh (V the bird's vertex count); with Frame Interpolation, lerp(pose floor(frame), the next pose wrapped,
    frac(frame)), the chapter's FRAME_INTERPOLATION; turned to the heading and moved to the boid."""
    return GroupSpec(
        name="URP Skinned Boids",
        tree_type="GeometryNodeTree",
        version=1,
        modifier=True,
        description="Skinned flocking: a flapping bird per baked boid, each in the pose of its own frame "
                    "(the e-book's Compute shaders > Skinned flocking)",
        inputs=[
            Socket("Geometry", "GEOMETRY"),
            Socket("Bird", "OBJECT", description="The bird mesh in its rest pose, with a urp_vertex attribute "
                   "(the add-on's bird)"),
            Socket("Poses", "OBJECT", description="The baked poses: every pose's vertices one after another "
                   "(Unity: the vertexAnimation buffer)"),
            Socket("Frame Interpolation", "BOOL", default=True,
                   description="Blend each boid between its pose and the next by the fraction of its frame "
                   "(Unity: FRAME_INTERPOLATION)"),
            Socket("Bird Scale", "FLOAT", default=1.0, min=0.0, max=100.0,
                   description="Scale of each bird"),
        ],
        outputs=[Socket("Geometry", "GEOMETRY")],
        frames={"turn": "Rotation from the heading", "boid": "One bird per boid, its transform kept",
                "pose": "The pose of the boid's frame (vertexAnimation[frame × V + vertex])"},
        nodes={
            "bake": Node("GeometryNodeBake", label="Baked boids", items=[BAKE]),
            **_turned("turn"),
            "keep_rotation": Node("GeometryNodeStoreNamedAttribute", frame="boid",
                                  props={"data_type": "QUATERNION", "domain": "POINT"},
                                  inputs={"Name": BOID_ROTATION}),
            "position": Node("GeometryNodeInputPosition", frame="boid"),
            "keep_position": Node("GeometryNodeStoreNamedAttribute", frame="boid",
                                  props={"data_type": "FLOAT_VECTOR", "domain": "POINT"},
                                  inputs={"Name": BOID_POSITION}),
            "bird": Node("GeometryNodeObjectInfo", frame="boid", props={"transform_space": "ORIGINAL"}),
            "instance": Node("GeometryNodeInstanceOnPoints", frame="boid"),
            "realize": Node("GeometryNodeRealizeInstances", frame="boid"),
            "poses": Node("GeometryNodeObjectInfo", frame="pose", props={"transform_space": "ORIGINAL"}),
            "bird_size": Node("GeometryNodeAttributeDomainSize", label="V", frame="pose",
                              props={"component": "MESH"}),
            "pose_size": Node("GeometryNodeAttributeDomainSize", label="V × poses", frame="pose",
                              props={"component": "MESH"}),
            "count": math_node("DIVIDE", "poses", frame="pose"),
            "frame": Node("GeometryNodeInputNamedAttribute", frame="pose", props={"data_type": "FLOAT"},
                          inputs={"Name": FRAME}),
            "vertex": Node("GeometryNodeInputNamedAttribute", frame="pose", props={"data_type": "INT"},
                           inputs={"Name": VERTEX}),
            "floor": math_node("FLOOR", "frame", frame="pose"),
            "next": math_node("ADD", "frame + 1", frame="pose", Value_001=1.0),
            "wrap": math_node("FLOORED_MODULO", "next, wrapped", frame="pose"),
            "fraction": math_node("FRACT", "frac(frame)", frame="pose"),
            "blend": math_node("MULTIPLY", "× Frame Interpolation", frame="pose"),
            "index_a": math_node("MULTIPLY_ADD", "frame × V + vertex", frame="pose"),
            "index_b": math_node("MULTIPLY_ADD", "next × V + vertex", frame="pose"),
            "pose_position": Node("GeometryNodeInputPosition", frame="pose"),
            "sample_a": Node("GeometryNodeSampleIndex", frame="pose",
                             props={"data_type": "FLOAT_VECTOR", "domain": "POINT"}),
            "sample_b": Node("GeometryNodeSampleIndex", frame="pose",
                             props={"data_type": "FLOAT_VECTOR", "domain": "POINT"}),
            "lerp": Node("ShaderNodeMix", frame="pose", props={"data_type": "VECTOR"}),
            "scaled": Node("ShaderNodeVectorMath", label="× Bird Scale", frame="pose",
                           props={"operation": "SCALE"}),
            "rotation": Node("GeometryNodeInputNamedAttribute", frame="pose", props={"data_type": "QUATERNION"},
                             inputs={"Name": BOID_ROTATION}),
            "turn": Node("FunctionNodeRotateVector", frame="pose"),
            "origin": Node("GeometryNodeInputNamedAttribute", frame="pose", props={"data_type": "FLOAT_VECTOR"},
                           inputs={"Name": BOID_POSITION}),
            "moved": Node("ShaderNodeVectorMath", label="+ boid position", frame="pose", props={"operation": "ADD"}),
            "set": Node("GeometryNodeSetPosition", frame="pose"),
        },
        links=[
            ("in:Geometry", "bake:Geometry"),
            *_TURN_LINKS,
            ("bake:Geometry", "keep_rotation:Geometry"),
            ("up:Rotation", "keep_rotation:Value"),
            ("keep_rotation:Geometry", "keep_position:Geometry"),
            ("position:Position", "keep_position:Value"),
            ("in:Bird", "bird:Object"),
            ("keep_position:Geometry", "instance:Points"),
            ("bird:Geometry", "instance:Instance"),
            ("instance:Instances", "realize:Geometry"),
            ("in:Poses", "poses:Object"),
            ("bird:Geometry", "bird_size:Geometry"),
            ("poses:Geometry", "pose_size:Geometry"),
            ("pose_size:Point Count", "count:Value"),
            ("bird_size:Point Count", "count:Value_001"),
            ("frame:Attribute", "floor:Value"),
            ("floor:Value", "next:Value"),
            ("next:Value", "wrap:Value"),
            ("count:Value", "wrap:Value_001"),
            ("frame:Attribute", "fraction:Value"),
            ("fraction:Value", "blend:Value"),
            ("in:Frame Interpolation", "blend:Value_001"),
            ("floor:Value", "index_a:Value"),
            ("bird_size:Point Count", "index_a:Value_001"),
            ("vertex:Attribute", "index_a:Value_002"),
            ("wrap:Value", "index_b:Value"),
            ("bird_size:Point Count", "index_b:Value_001"),
            ("vertex:Attribute", "index_b:Value_002"),
            ("poses:Geometry", "sample_a:Geometry"),
            ("pose_position:Position", "sample_a:Value"),
            ("index_a:Value", "sample_a:Index"),
            ("poses:Geometry", "sample_b:Geometry"),
            ("pose_position:Position", "sample_b:Value"),
            ("index_b:Value", "sample_b:Index"),
            ("blend:Value", "lerp:Factor_Float"),
            ("sample_a:Value", "lerp:A_Vector"),
            ("sample_b:Value", "lerp:B_Vector"),
            ("lerp:Result_Vector", "scaled:Vector"),
            ("in:Bird Scale", "scaled:Scale"),
            ("scaled:Vector", "turn:Vector"),
            ("rotation:Attribute", "turn:Rotation"),
            ("turn:Vector", "moved:Vector"),
            ("origin:Attribute", "moved:Vector_001"),
            ("realize:Geometry", "set:Geometry"),
            ("moved:Vector", "set:Position"),
            ("set:Geometry", "out:Geometry"),
        ],
    )
