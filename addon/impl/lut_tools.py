"""The LUT recipe's operator: write a neutral or example LUT strip or LUT file, or convert between formats."""
# No `from __future__ import annotations` here: Blender evaluates a registered class's string annotations (about
# 0.15 ms a class when the add-on is enabled).

import os

import bpy
from bpy_extras.io_utils import ExportHelper

from .. import color, exports, outputs
from ..base import RecipeError, Tools


class URP_OT_export_lut(bpy.types.Operator, ExportHelper):
    """Write a LUT strip to grade in Krita or Photoshop (Unity's layout), or a LUT file (.cube for DaVinci Resolve,
    .3dl, .csp, .clf...). With a source file, convert it: a graded strip to a LUT file, a LUT file to a strip, or
    one LUT format to another. Grading Mode HDR writes the look as the HDR mode grades: a function of ACEScc input"""

    bl_idname = "urp.export_lut"
    bl_label = "Export LUT"
    bl_options = {"REGISTER"}
    urp_icon = "EXPORT"

    filename_ext = ".png"
    filter_glob: bpy.props.StringProperty(
        default=";".join(["*.png", "*.exr", *(f"*.{ext}" for ext in color.LUT_WRITE_FORMATS)]), options={"HIDDEN"})
    look: bpy.props.EnumProperty(
        name="Look", items=[(k, v[0], v[1]) for k, v in color.LOOKS.items()], default="NEUTRAL",
        description="What to write when no source file is given: Neutral is the strip to grade in a paint program")
    size: bpy.props.EnumProperty(
        name="LUT Size", items=[(str(n), f"{n} ({n * n} x {n})", f"{n} blocks of {n} x {n}") for n in color.STRIP_SIZES],
        default=str(color.DEFAULT_SIZE), description="Blocks in the strip (URP Asset > Post-processing > LUT size)")
    grading_mode: bpy.props.EnumProperty(
        name="Grading Mode", items=[(k, v[0], v[1]) for k, v in color.GRADING_MODES.items()], default="LDR",
        description="LDR: a LUT of display values; HDR: a LUT of ACEScc values (ACEScc in, ACEScc out), as LUT "
        "Color Grading's HDR mode reads it, named so in the file's title (write .exr or a LUT file: its values "
        "may lie beyond [0, 1])")
    source: bpy.props.StringProperty(
        name="Source", subtype="FILE_PATH", default="",
        description="Optional LUT to convert (a strip image or a LUT file OpenColorIO reads); empty writes Look")
    use_1d_part: bpy.props.BoolProperty(
        name="Write 1D Part", default=False,
        description="With a Source LUT file whose 1D part (a shaper, a 1D LUT, a domain, a log) comes before its 3D "
        "table, write that part as a 1D LUT before the 3D table (.cube in DaVinci Resolve's layout; .clf/.ctf: a "
        "LUT1D and a LUT3D op), as exact as the source. Off: one 3D lattice, which the .cube importers of Unity and "
        "most game engines need")

    def check(self, context):
        # Keep the extension the user typed (.png, .exr, .cube, .3dl...) instead of forcing filename_ext.
        return False

    def execute(self, context):
        return exports.run(self, lambda: self._export(), self.filepath)

    def _export(self) -> str:
        from ..recipes.lut import LUT_GRADING  # the declaration on first use: registering imports none

        implementation = LUT_GRADING.implementation
        # The path as typed: // is the saved .blend's folder (refused while unsaved), checked before reading.
        path = implementation.export_target(self.filepath, self.bl_label)
        if self.source:
            if self.source.startswith("//") and not bpy.data.filepath:
                raise RecipeError(f"Source {self.source!r} is relative to the .blend file, which is not saved: "
                                  "save the file first or give a full path")
            source = bpy.path.abspath(self.source)
            if not os.path.isfile(source):
                raise RecipeError(f"Source: no file at {source}")
            # Not baked over itself, nor over a file it reads through a <Reference> op.
            outputs.require([(path, self.bl_label)], [(source, "the Source file"), *(
                (name, "a file the Source file references") for name in implementation.input_files(source)[1:])])
            # Write 1D Part: a file's 1D part before its 3D table is written as a 1D LUT before the 3D one where the
            # format holds that (docs/export.md, LUTs); else the grade is resampled on one 3D lattice.
            parts = implementation.export_parts(source, path) if self.use_1d_part else None
            table = parts.table if parts is not None else implementation.read_table(source)
            if not implementation.is_lut_file(path):
                n = table.shape[0]
                if n not in color.STRIP_SIZES:
                    raise RecipeError(f"{os.path.basename(source)} is a {n}³ LUT: strips hold "
                                      f"{' or '.join(map(str, color.STRIP_SIZES))} blocks; write a LUT file "
                                      "(.cube) instead")
        else:
            parts = None
            table = implementation.lut.look_table(self.look, int(self.size), self.grading_mode)
        implementation.export_lut(path, table, self.bl_label, self.grading_mode, parts)
        shaper = f"{len(parts.shaper)}-texel 1D LUT + " if parts is not None else ""
        return f"{path} ({shaper}{table.shape[0]}³ {'ACEScc ' if self.grading_mode == 'HDR' else ''}LUT)"


TOOLS = Tools(operators=(URP_OT_export_lut,))
