"""Hostile values for every recipe parameter, generated from the registry (no bpy): a new recipe or parameter
gets its cases with no edit here.

A case is one bad value for one parameter of one recipe, in the two forms a user gives it: a Python value to
the apply operator (``bpy.ops.urp.apply_<id>(param=value)``) and the text of ``--set param=TEXT`` on the CLI.
Either form can be ``NA`` where the class has no such form (a list cannot be typed on a command line; an empty
``--set`` value is text only). Paths hold placeholders the test fills with its own files:

    {tmp}    a folder             {missing}   a file name that does not exist (with the parameter's extension)
    {txt}    an existing .txt     {junk}      an existing file with the right extension and junk inside
    {dirext} a folder named like a file of the right type (x.png)         {blend}    the open .blend file

The scene's datablock names come from ``SCENE``: the test builds a scene holding exactly those.

Not generated, because the registry cannot say whether the value is wrong: an empty OBJECT or COLLECTION pick
(optional for some parameters: the grass's blade, and required for others: the stencil's lens), and a name that
names nothing for a STRING parameter unless its description says it names a vertex group or an attribute (a
free-text parameter takes any one line).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

NA = object()  # no form of this value for that path

# The scene the cases run on (the test builds it): object name -> Blender object type, and one collection.
SCENE = {"Ball": "MESH", "Blade": "MESH", "Wall": "MESH", "Camera": "CAMERA", "Sun": "LIGHT"}
SELECTED = "Ball"  # the selected, active mesh object recipes act on
COLLECTION = "Props"  # holds Wall
MISSING_OBJECT, MISSING_COLLECTION = "No Such Object", "No Such Collection"
LONG_TEXT = "a" * 5000  # over registry.STRING_MAX (1024) on every path

# The classes, in the order the table shows them.
CLASSES = ("nan", "inf", "-inf", "huge", "below min", "above max", "negative (min 0)", "empty", "wrong type",
           "control chars", "very long", "missing datablock", "wrong object type", "unknown enum",
           "path: folder", "path: missing", "path: wrong extension", "path: junk content", "path: the open .blend",
           "path: below a file")


@dataclass(frozen=True)
class Case:
    recipe: str
    param: str
    type: str  # the parameter's type (registry.PARAM_TYPES)
    cls: str  # one of CLASSES
    op: object  # the value for the operator, or NA
    cli: object  # the --set text, or NA
    label: str  # what the value is, for the case's id

    @property
    def id(self) -> str:
        return f"{self.recipe}-{self.param}-{self.cls.replace(' ', '_')}-{self.label}"


def base_values(recipe) -> dict:
    """Values under which ``recipe`` applies to the scene (every OBJECT and COLLECTION parameter picks a
    datablock of an accepted type; the rest keep their defaults): each case changes one of them."""
    out = {}
    for p in recipe.params:
        if p.type == "OBJECT":
            out[p.id] = accepted_object(p)
        elif p.type == "COLLECTION":
            out[p.id] = COLLECTION
    return out


def accepted_object(param) -> str:
    """An object of the scene this OBJECT parameter takes, other than the selected one."""
    for name, kind in SCENE.items():
        if name != SELECTED and (not param.object_types or kind in param.object_types) and name != "Wall":
            return name
    raise LookupError(f"the hostile scene has no object for {param.id} (types {param.object_types})")


def _past(bound: float, sign: int, kind: str):
    if kind == "INT":
        return int(bound) + sign
    return bound + sign * max(abs(bound) * 1e-3, 1e-3)  # representable as a float32 (Blender's storage)


def _number_cases(p):
    kind = p.type
    yield "nan", math.nan, "nan", "nan"
    yield "inf", math.inf, "inf", "inf"
    yield "inf", NA, "1e309", "1e309"  # overflows to inf when read
    yield "-inf", -math.inf, "-inf", "-inf"
    yield "huge", 1e308, "1e308", "1e308"
    yield "huge", 2**63, str(2**63), "2**63"
    if kind == "INT":
        yield "huge", 2**31, str(2**31), "2**31"
    if p.min is not None:
        v = _past(p.min, -1, kind)
        yield "below min", v, repr(v), "min-"
        if p.min == 0:
            yield "negative (min 0)", -1 if kind == "INT" else -1.0, "-1", "-1"
    if p.max is not None:
        v = _past(p.max, 1, kind)
        yield "above max", v, repr(v), "max+"
    yield "empty", NA, "", "empty"
    yield "wrong type", [1], "[1]", "list"
    yield "wrong type", "1", NA, "str"
    yield "wrong type", NA, "abc", "abc"
    if kind == "INT":
        yield "wrong type", 1.5, "1.5", "fraction"


def _triple_cases(p):
    """COLOR and VECTOR: the bad value in the last axis, the others at the default's."""
    low, high = (0.0, 1.0) if p.type == "COLOR" else (p.min, p.max)
    head = tuple(p.default)[:2]

    def triple(v):
        return (*head, v), ",".join(repr(x) for x in (*head, v))

    for cls, v, label in (("nan", math.nan, "nan"), ("inf", math.inf, "inf"), ("-inf", -math.inf, "-inf"),
                          ("huge", 1e308, "1e308")):
        op, cli = triple(v)
        yield cls, op, cli, label
    if low is not None:
        op, cli = triple(_past(low, -1, "FLOAT"))
        yield "below min", op, cli, "min-"
        if low == 0:
            op, cli = triple(-1.0)
            yield "negative (min 0)", op, cli, "-1"
    if high is not None:
        op, cli = triple(_past(high, 1, "FLOAT"))
        yield "above max", op, cli, "max+"
    yield "empty", NA, "", "empty"
    yield "wrong type", 0.5, "0.5", "scalar"
    yield "wrong type", head, ",".join(map(repr, head)), "two"
    yield "wrong type", (*head, 0.5, 0.5), ",".join(map(repr, (*head, 0.5, 0.5))), "four"
    yield "wrong type", "red", "red", "word"
    if p.type == "COLOR":
        yield "wrong type", NA, "#GGGGGG", "badhex"
        yield "wrong type", NA, "#12345", "shorthex"


def _text_cases(p, first):
    """What every text parameter refuses: control characters, too long, not text."""
    yield "control chars", first + "\n" + first, first + "\n" + first, "newline"
    yield "control chars", first + "\x1b[31m", first + "\x1b[31m", "escape"
    # A NUL on the CLI only: Blender cuts an operator's string at a NUL before the operator runs ('Blade\0x' is
    # 'Blade' when the add-on reads it), so no check in the add-on can see it there.
    yield "control chars", NA, first + "\x00x", "nul"
    yield "very long", LONG_TEXT, LONG_TEXT, "5000"
    yield "wrong type", 42, NA, "number"
    yield "wrong type", [first], NA, "list"


def _generate(p):
    kind = p.type
    if kind in ("INT", "FLOAT"):
        yield from _number_cases(p)
    elif kind == "BOOL":
        yield "nan", math.nan, "nan", "nan"
        yield "empty", NA, "", "empty"
        yield "wrong type", "yes", NA, "str"
        yield "wrong type", [True], NA, "list"
        yield "wrong type", 2, "2", "two"
        yield "wrong type", NA, "maybe", "maybe"
        yield "wrong type", NA, "truee", "truee"
    elif kind in ("COLOR", "VECTOR"):
        yield from _triple_cases(p)
    elif kind == "ENUM":
        first = p.choices[0][0]
        yield "unknown enum", "NO_SUCH_CHOICE", "NO_SUCH_CHOICE", "unknown"
        yield "empty", "", "", "empty"
        yield "wrong type", 1, NA, "number"
        yield "control chars", first[:2] + "\x07" + first[2:], first[:2] + "\x07" + first[2:], "bell"
        yield "very long", LONG_TEXT, LONG_TEXT, "5000"
    elif kind == "STRING":
        yield from _text_cases(p, "Group")
        if any(word in p.description.lower() for word in ("vertex group", "attribute")):
            yield "missing datablock", "No Such Group", "No Such Group", "name"
    elif kind == "OBJECT":
        yield from _text_cases(p, accepted_object(p))
        yield "missing datablock", MISSING_OBJECT, MISSING_OBJECT, "name"
        yield "missing datablock", COLLECTION, COLLECTION, "collection"  # a collection's name, not an object's
        wrong = [name for name, t in SCENE.items() if p.object_types and t not in p.object_types]
        if wrong:
            yield "wrong object type", wrong[0], wrong[0], SCENE[wrong[0]].lower()
    elif kind == "COLLECTION":
        yield from _text_cases(p, COLLECTION)
        yield "missing datablock", MISSING_COLLECTION, MISSING_COLLECTION, "name"
        yield "missing datablock", SELECTED, SELECTED, "object"  # an object's name, not a collection's
    elif kind == "PATH":
        yield from _text_cases(p, "{tmp}/a")
        if p.default != "":
            yield "empty", "", "", "empty"
        yield "path: folder", "{tmp}", "{tmp}", "folder"
        yield "path: folder", "{dirext}", "{dirext}", "folder_named_like_a_file"
        yield "path: wrong extension", "{txt}", "{txt}", "txt"
        yield "path: the open .blend", "{blend}", "{blend}", "blend"
        if p.output:
            yield "path: missing", "{tmp}/no/such/folder/out{ext}", "{tmp}/no/such/folder/out{ext}", "folder"
            yield "path: below a file", "{txt}/out{ext}", "{txt}/out{ext}", "below_file"
        else:
            yield "path: missing", "{missing}", "{missing}", "file"
            yield "path: junk content", "{junk}", "{junk}", "junk"
    else:
        raise TypeError(f"no hostile values for parameter type {kind!r} ({p.id}): add them here")


def cases(registry) -> list[Case]:
    """Every hostile case of every recipe in the registry."""
    out = []
    for recipe in registry.recipes():
        for p in recipe.params:
            for cls, op, cli, label in _generate(p):
                assert cls in CLASSES, cls
                out.append(Case(recipe.id, p.id, p.type, cls, op, cli, label))
    return out


def fill(value, param, files):
    """The value with the test's paths in place of a PATH parameter's placeholders (``files(ext)``: placeholder
    name -> path, for the parameter's first extension)."""
    if param.type != "PATH" or not isinstance(value, str):
        return value
    ext = param.extensions[0] if param.extensions else ".dat"
    return value.replace("{ext}", ext).format_map(files(ext))
