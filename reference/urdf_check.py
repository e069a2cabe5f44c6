"""The shape of a URDF document, checked before it is parsed: one line per problem.

yourdfpy, which reads the URDF (``reference/urdf.py``), answers a document without a
required attribute or with a word where a number belongs by whatever Python exception
its reading meets (``KeyError('name')``, ``could not convert string to float``).  So
the elements it reads are checked here first, with lxml, and each problem is named:
the element, the attribute, what is wrong.  Only what the arm model reads is
checked: the ``<robot>`` element, its ``<link>`` and ``<joint>`` elements, their
geometry, origins, axes, limits and mimic rules.
"""

from __future__ import annotations

import io
from typing import Any

__all__ = ["check_structure"]

# (attribute, how many numbers; 0: any count, at least one)
_NUMBERS: dict[str, tuple[tuple[str, int], ...]] = {
    "origin": (("xyz", 3), ("rpy", 3)),
    "axis": (("xyz", 3),),
    "limit": (("lower", 1), ("upper", 1), ("effort", 1), ("velocity", 1)),
    "mimic": (("multiplier", 1), ("offset", 1)),
    "sphere": (("radius", 1),),
    "box": (("size", 3),),
    "cylinder": (("radius", 1), ("length", 1)),
    "mesh": (("scale", 0),),
}
_REQUIRED = {"sphere": ("radius",), "box": ("size",), "cylinder": ("radius", "length"),
             "mesh": ("filename",)}


def _error(msg: str) -> Exception:
    from graspcert.reference.urdf import URDFError
    return URDFError(msg)


def _numbers(el: Any, what: str) -> None:
    for key, count in _NUMBERS.get(el.tag, ()):
        raw = el.get(key)
        if raw is None:
            continue
        parts = raw.split()
        try:
            [float(p) for p in parts]
        except ValueError:
            raise _error(f"{what}: <{el.tag} {key}={raw!r}>: "
                         + ("not a number" if count == 1 else "not all numbers")) from None
        if (count and len(parts) != count) or not parts:
            raise _error(f"{what}: <{el.tag} {key}={raw!r}>: expected "
                         f"{count or 'some'} number{'' if count == 1 else 's'}")


def _geometry(el: Any, what: str) -> None:
    for part in el.findall("visual") + el.findall("collision"):
        _numbers_of(part.find("origin"), what)
        g = part.find("geometry")
        if g is None:
            raise _error(f"{what}: a <{part.tag}> without <geometry>")
        for shape in g:
            if not isinstance(shape.tag, str):
                continue  # a comment
            for key in _REQUIRED.get(shape.tag, ()):
                if shape.get(key) is None:
                    raise _error(f"{what}: <{part.tag}> <{shape.tag}> has no {key} attribute")
            _numbers(shape, what)


def _numbers_of(el: Any, what: str) -> None:
    if el is not None:
        _numbers(el, what)


def check_structure(data: bytes, where: str) -> None:
    """Refuse, in one line naming ``where`` and the element, a document that is not
    XML, whose root is not ``<robot>``, or whose robot, links or joints lack a
    required attribute or hold a word where a number belongs."""
    try:
        from lxml import etree  # type: ignore[import-untyped]  # comes with yourdfpy
    except ImportError:
        raise _error(f"{where}: URDF arms need the optional extra: "
                     "pip install 'graspcert[urdf]'") from None

    try:
        root = etree.parse(io.BytesIO(data)).getroot()
    except etree.XMLSyntaxError as exc:
        raise _error(f"{where}: not readable XML ({' '.join(str(exc).split())})") from None
    if root.tag != "robot":
        raise _error(f"{where}: the root element is <{root.tag}>, not <robot>")
    if not root.get("name"):
        raise _error(f"{where}: the <robot> element has no name attribute")
    for i, lk in enumerate(root.findall("link")):
        name = lk.get("name")
        if not name:
            raise _error(f"{where}: <link> number {i + 1} has no name attribute")
        _geometry(lk, f"link {name!r}")
    for i, j in enumerate(root.findall("joint")):
        name = j.get("name")
        if not name:
            raise _error(f"{where}: <joint> number {i + 1} has no name attribute")
        what = f"joint {name!r}"
        if not j.get("type"):
            raise _error(f"{what}: no type attribute (revolute, continuous, prismatic, "
                         "fixed, …)")
        for end in ("parent", "child"):
            el = j.find(end)
            if el is None or not el.get("link"):
                raise _error(f"{what}: no <{end} link=\"…\"/>")
        for tag in ("origin", "axis", "limit", "mimic"):
            _numbers_of(j.find(tag), what)
        m = j.find("mimic")
        if m is not None and not m.get("joint"):
            raise _error(f"{what}: <mimic> has no joint attribute")
