"""Finding the files a robot description names, as ROS tools do (docs/urdf.md, "Finding
files").

A URDF names other files (a mesh, and a scenario may name its URDF or SRDF so) by URI:

* ``package://PKG/rest``: the file ``rest`` inside the package ``PKG``, looked for, in
  this order, in
  1. each folder of ``ROS_PACKAGE_PATH`` (ROS 1): the folder itself when its name is
     ``PKG`` or its ``package.xml`` names ``PKG``, its child ``PKG``, and the folders
     below it (three levels) whose ``package.xml`` names ``PKG``;
  2. each prefix of ``AMENT_PREFIX_PATH`` (ROS 2): ``PREFIX/share/PKG``;
  3. the share folders of installed Python packages that ship robot data:
     ``SITE/cmeel.prefix/share/PKG`` for each site folder (example-robot-data and the
     other cmeel packages install there) and ``sys.prefix/share/PKG``;
  4. the folders above the file that names the URI (the URDF's own package, when the
     URDF sits inside it): an ancestor called ``PKG`` or whose ``package.xml`` names it,
     and an ancestor's child ``PKG``.
  The first candidate where ``rest`` exists is the file.
* ``file:///absolute/path``, or ``file://`` followed by a relative path: that path, a
  relative one taken from the naming file's folder;
* no scheme: a path, relative to the naming file's folder.

Any other scheme, or a file found nowhere, is a :class:`UriError`: one line naming the
URI and every place looked in.  Only :func:`this_process` reads the environment; the
resolution itself is given the places (:class:`Places`), so that its inputs are explicit.
"""

from __future__ import annotations

import os
import re
import site
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote

MAX_DEPTH = 3  # how deep below a ROS_PACKAGE_PATH folder package.xml files are looked for
_PKG_NAME = re.compile(r"<name>\s*([^<\s]+)\s*</name>")


class UriError(ValueError):
    """A URI that names no readable file; the message is one line."""


@dataclass(frozen=True)
class Places:
    """Where ``package://`` URIs are looked for: the two ROS variables' folders and the
    Python share folders (see the module docstring for the order)."""

    ros_package_path: tuple[Path, ...] = ()
    ament_prefix_path: tuple[Path, ...] = ()
    python_share: tuple[Path, ...] = ()

    @classmethod
    def of(cls, env: Mapping[str, str], site_dirs: Sequence[str] = (),
           prefix: str | None = None) -> Places:
        """The places an environment gives: ``env`` (such as ``os.environ``), the site
        folders (such as ``site.getsitepackages()``) and ``sys.prefix``."""
        def split(name: str) -> tuple[Path, ...]:
            return tuple(Path(p) for p in env.get(name, "").split(os.pathsep) if p)

        share = [Path(s) / "cmeel.prefix" / "share" for s in site_dirs]
        if prefix:
            share.append(Path(prefix) / "share")
        return cls(split("ROS_PACKAGE_PATH"), split("AMENT_PREFIX_PATH"),
                   tuple(dict.fromkeys(share)))


def this_process() -> Places:
    """The places of this process: its environment, site folders and prefix."""
    dirs = [*site.getsitepackages(), site.getusersitepackages()]
    return Places.of(os.environ, dirs, sys.prefix)


def _package_name(folder: Path) -> str | None:
    """The name a folder's ``package.xml`` gives, or None."""
    try:
        text = (folder / "package.xml").read_text("utf-8", errors="replace")
    except OSError:
        return None
    m = _PKG_NAME.search(text)
    return m.group(1) if m else None


def _is_package(folder: Path, pkg: str) -> bool:
    return folder.is_dir() and (folder.name == pkg or _package_name(folder) == pkg)


def _below(root: Path, pkg: str) -> list[Path]:
    """Folders up to MAX_DEPTH below ``root`` whose package.xml names ``pkg``, sorted."""
    found: list[Path] = []
    level = [root]
    for _ in range(MAX_DEPTH):
        nxt: list[Path] = []
        for d in level:
            try:
                children = sorted(c for c in d.iterdir() if c.is_dir() and
                                  not c.name.startswith("."))
            except OSError:
                continue
            found += [c for c in children if _package_name(c) == pkg]
            nxt += children
        level = nxt
    return found


def package_roots(pkg: str, places: Places, near: Path) -> list[tuple[str, Path]]:
    """Every candidate folder of package ``pkg``, in the order they are tried, each with
    the place it comes from (for messages)."""
    out: list[tuple[str, Path]] = []
    for d in places.ros_package_path:
        if _is_package(d, pkg):
            out.append(("ROS_PACKAGE_PATH", d))
        out.append(("ROS_PACKAGE_PATH", d / pkg))
        out += [("ROS_PACKAGE_PATH", c) for c in _below(d, pkg) if c != d / pkg]
    out += [("AMENT_PREFIX_PATH", p / "share" / pkg) for p in places.ament_prefix_path]
    out += [("Python share folder", s / pkg) for s in places.python_share]
    for a in [near.resolve(), *near.resolve().parents]:
        if _is_package(a, pkg):
            out.append(("a folder above", a))
        out.append(("a folder above", a / pkg))
    return list(dict.fromkeys(out))


def resolve(uri: str, folder: Path, places: Places) -> Path:
    """The file a URI names, written in a file of ``folder`` (a URDF's, a scenario's);
    :class:`UriError` when there is none."""
    if uri.startswith("package://"):
        rest = uri[len("package://"):]
        pkg, _, inner = rest.partition("/")
        if not pkg or not inner:
            raise UriError(f"{uri}: expected package://PACKAGE/PATH")
        looked: list[str] = []
        for where, root in package_roots(pkg, places, folder):
            candidate = root / unquote(inner)
            if candidate.is_file():
                return candidate
            looked.append(f"{root} ({where})")
        if not looked:
            raise UriError(f"{uri}: package {pkg!r} not found: no ROS_PACKAGE_PATH, "
                           "AMENT_PREFIX_PATH or Python share folder is set, and no folder "
                           "above the file names it")
        shown = "; ".join(looked[:6]) + (f"; and {len(looked) - 6} more" if len(looked) > 6
                                         else "")
        raise UriError(f"{uri}: not found; looked in {shown}")
    if uri.startswith("file://"):
        path = Path(unquote(uri[len("file://"):]))
    elif re.match(r"^[A-Za-z][A-Za-z0-9+.-]*://", uri):
        raise UriError(f"{uri}: only package://, file:// and plain paths are read")
    else:
        path = Path(uri)
    path = path if path.is_absolute() else folder / path
    if not path.is_file():
        raise UriError(f"{uri}: no file at {path}")
    return path
