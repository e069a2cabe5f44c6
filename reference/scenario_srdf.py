"""Scenario files, the SRDF of a ``kind = "urdf"`` robot: ``robot.srdf`` read into
allowed pairs and named start states (docs/scenarios.md, "Spatial arms"; docs/spatial.md,
"SRDF").

Only two elements are read: ``<disable_collisions link1= link2=>`` (a pair of links
never tested; a pair naming a link outside the arm's body is dropped and counted) and
``<group_state name= group=>`` with its ``<joint name= value=>`` (a start the scenario
can name as ``[start] state``).  Everything else in the file is ignored.  Every
problem is one :class:`ScenarioError` line naming ``robot.srdf``.
"""

from __future__ import annotations

import hashlib
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from graspcert.reference.scenario_fields import NUMBER_LIMIT, ScenarioError
from graspcert.reference.urdf_arm import UrdfArm
from graspcert.reference.uris import UriError, resolve, this_process
from graspcert.traces.files import FileProblem, file_text


@dataclass(frozen=True)
class SrdfState:
    """One ``<group_state>``: its group and its joint values, as written."""

    name: str
    group: str
    values: dict[str, float]


@dataclass(frozen=True)
class Srdf:
    """An SRDF as a scenario uses it."""

    path: str  # robot.srdf as written
    sha256: str  # of the file's bytes
    robot: str  # its <robot name>
    pairs: tuple[tuple[str, str], ...]  # disabled pairs within the arm's body, (a < b), sorted
    dropped: int  # disabled pairs naming a link outside the arm's body (distinct pairs)
    states: dict[str, SrdfState] = field(default_factory=dict)
    ambiguous: dict[str, tuple[str, ...]] = field(default_factory=dict)  # name -> groups


def urdf_names(text: str) -> tuple[set[str], set[str]]:
    """Every link name and every joint name of a URDF text (already read as a URDF)."""
    root = ET.fromstring(text)
    links = {lk.get("name", "") for lk in root.iter("link")} - {""}
    joints = {j.get("name", "") for j in root.iter("joint")} - {""}
    return links, joints


def _attr(el: ET.Element, name: str, where: str, what: str) -> str:
    v = el.get(name)
    if v is None or not v.strip():
        raise ScenarioError(f"robot.srdf: {where}: {what} without a {name}= attribute")
    return v.strip()


def read_srdf(name: object, folder: Path | None, arm: UrdfArm, urdf_text: str) -> Srdf:
    """The SRDF ``robot.srdf`` names, relative to ``folder``, against the arm it is for.

    A disabled pair with both links in the arm's body is kept; one with a link of the
    URDF outside the body is dropped (and counted); a link the URDF does not have is
    an error, as is a file that is not readable, not XML or not an SRDF.
    """
    if not isinstance(name, str) or not name.strip():
        raise ScenarioError(f"robot.srdf: expected an SRDF file path, got {name!r}")
    if "://" in name:  # package:// or file://, found as ROS tools find them
        try:
            path = resolve(name, folder or Path(), this_process())
        except UriError as e:
            raise ScenarioError(f"robot.srdf: {e}") from None
    else:
        path = (folder or Path()) / name
    try:
        text = file_text(path)
    except FileProblem as e:
        raise ScenarioError(f"robot.srdf: {path}: {e}") from None
    sha = hashlib.sha256(text.encode("utf-8")).hexdigest()
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise ScenarioError(f"robot.srdf: {name}: not readable XML ({e})") from None
    if root.tag != "robot":
        raise ScenarioError(f"robot.srdf: {name}: not an SRDF (the root element is "
                            f"<{root.tag}>, expected <robot>)")
    links, joints = urdf_names(urdf_text)
    body = set(arm.links)
    kept: set[tuple[str, str]] = set()
    dropped: set[tuple[str, str]] = set()
    for i, el in enumerate(root.iter("disable_collisions")):
        where = f"{name}: <disable_collisions> {i}"
        a = _attr(el, "link1", where, "<disable_collisions>")
        b = _attr(el, "link2", where, "<disable_collisions>")
        for key, v in (("link1", a), ("link2", b)):
            if v not in links:
                raise ScenarioError(
                    f"robot.srdf: {where}: {key} {v!r} is not a link of the URDF "
                    f"{arm.robot!r}")
        if a == b:
            raise ScenarioError(f"robot.srdf: {where}: pairs the link {a!r} with itself")
        pair = (min(a, b), max(a, b))
        (kept if a in body and b in body else dropped).add(pair)
    states: dict[str, SrdfState] = {}
    groups: dict[str, list[str]] = {}
    for i, el in enumerate(root.iter("group_state")):
        where = f"{name}: <group_state> {i}"
        sname = _attr(el, "name", where, "<group_state>")
        group = el.get("group", "")
        values: dict[str, float] = {}
        for jel in el.iter("joint"):
            jname = _attr(jel, "name", f"{name}: <group_state> {sname!r}", "<joint>")
            if jname not in joints:
                raise ScenarioError(f"robot.srdf: {name}: <group_state> {sname!r}: joint "
                                    f"{jname!r} is not a joint of the URDF {arm.robot!r}")
            raw = _attr(jel, "value", f"{name}: <group_state> {sname!r}, joint {jname!r}",
                        "<joint>")
            values[jname] = _value(raw, f"{name}: <group_state> {sname!r}, joint {jname!r}")
        states[sname] = SrdfState(sname, group, values)
        groups.setdefault(sname, []).append(group)
    ambiguous = {s: tuple(g) for s, g in groups.items() if len(g) > 1}
    return Srdf(name, sha, root.get("name", ""), tuple(sorted(kept)), len(dropped), states,
                ambiguous)


def _value(raw: str, where: str) -> float:
    try:
        v = float(raw)
    except ValueError:
        raise ScenarioError(f"robot.srdf: {where}: value {raw!r} is not a number "
                            "(one value per joint)") from None
    if not math.isfinite(v) or abs(v) > NUMBER_LIMIT:
        raise ScenarioError(f"robot.srdf: {where}: value {raw!r} is not a finite number "
                            f"within |x| <= {NUMBER_LIMIT:g}")
    return v


def state_values(srdf: Srdf, state: object, arm: UrdfArm) -> tuple[float, ...]:
    """The chain's joint values of ``[start] state``: every chain joint must be given;
    the state's joints off the chain are ignored (``fixed_joints`` holds those)."""
    if not isinstance(state, str) or not state:
        raise ScenarioError(f"start.state: expected the name of a <group_state> of "
                            f"{srdf.path}, got {state!r}")
    if state not in srdf.states:
        names = ", ".join(map(repr, sorted(srdf.states))) or "none"
        raise ScenarioError(f"start.state: {srdf.path} has no <group_state> {state!r} "
                            f"(its states: {names})")
    if state in srdf.ambiguous:
        raise ScenarioError(f"start.state: {srdf.path} has {len(srdf.ambiguous[state])} "
                            f"<group_state> named {state!r} (groups "
                            f"{', '.join(map(repr, srdf.ambiguous[state]))})")
    values = srdf.states[state].values
    missing = [j.name for j in arm.joints if j.name not in values]
    if missing:
        raise ScenarioError(f"start.state: {state!r} of {srdf.path} does not give the chain "
                            f"joint{'s' if len(missing) > 1 else ''} "
                            f"{', '.join(map(repr, missing))}")
    return tuple(values[j.name] for j in arm.joints)


def header_srdf(rb: dict[str, Any]) -> tuple[str, str]:
    """``srdf`` and ``srdf_sha256`` of a header's robot table, which is read without
    the file: its pairs are in ``allowed_pairs`` and its start in ``start.q``."""
    name, sha = rb.get("srdf"), rb["srdf_sha256"]
    if not isinstance(name, str):
        raise ScenarioError("robot.srdf_sha256: only with robot.srdf (the SRDF's path)")
    if not (isinstance(sha, str) and len(sha) == 64
            and all(c in "0123456789abcdef" for c in sha)):
        raise ScenarioError(f"robot.srdf_sha256: expected a lowercase hex SHA-256, got {sha!r}")
    return name, sha
