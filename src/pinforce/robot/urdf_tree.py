"""A URDF's links and joints, read with the standard library's XML parser (no mesh library), and the
checks of its tree: the shape Pinocchio's parser assumes without checking it.

Pinocchio builds its model by walking from the root link down the joints; a link with two parent
joints (a closed chain, a diamond), a loop of joints or a joint type that is not an arm's makes it
crash (a segmentation fault), drop links silently or build a model whose dynamics are not the
file's. :func:`check_tree` refuses each of these in one line naming the joint or the link.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections import Counter
from dataclasses import dataclass

import numpy as np

from pinforce.errors import URDFError

MAX_JOINTS = 200  # beyond any arm; a longer chain is a generated file gone wrong
ARM_JOINTS = ("revolute", "continuous", "prismatic", "fixed")  # what a fixed-base arm is made of
OTHER_JOINTS = ("floating", "planar")  # valid URDF, but a free base is not an arm's


@dataclass(frozen=True)
class Inertial:
    """A link's <inertial>: mass [kg], inertia (3, 3) [kg·m²] about the centre of mass, origin xyz [m]
    and rpy [rad] (6,)."""

    mass: float
    inertia: np.ndarray
    origin: np.ndarray


@dataclass(frozen=True)
class Link:
    name: str
    inertial: Inertial | None


@dataclass(frozen=True)
class Limit:
    """A joint's <limit>: lower, upper [rad or m], effort [N·m or N], velocity [rad/s or m/s]; None
    where the file gives none."""

    lower: float | None
    upper: float | None
    effort: float | None
    velocity: float | None


@dataclass(frozen=True)
class Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray  # (6,) xyz [m], rpy [rad] of the child in the parent
    axis: np.ndarray  # (3,)
    limit: Limit | None
    mimic: str  # the joint it mimics, "" if none


@dataclass(frozen=True)
class Tree:
    """A URDF's <robot>: its name, links and joints in the file's order."""

    name: str
    links: list[Link]
    joints: list[Joint]


def read_tree(text: str, path: object = "<text>") -> Tree:
    """The links and joints of a URDF's text; :class:`URDFError` naming ``path`` if it is not
    well-formed XML with a <robot> root, or a value is not a number."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise URDFError(f"malformed URDF {path}: not well-formed XML ({exc})") from None
    if root.tag != "robot":
        raise URDFError(f"malformed URDF {path}: the root element is <{root.tag}>, not <robot>")
    if not root.get("name"):
        raise URDFError(f'malformed URDF {path}: the <robot> has no name; give one, <robot name="my_arm">')
    joints = root.findall("joint")
    if len(joints) > MAX_JOINTS:  # before any work on them
        raise URDFError(f"URDF {path} has {len(joints)} joints; pinforce takes at most {MAX_JOINTS}")
    try:
        return Tree(
            root.get("name", ""), [_link(e) for e in root.findall("link")], [_joint(e) for e in joints]
        )
    except ValueError as exc:
        raise URDFError(f"malformed URDF {path}: {exc}") from None


def _numbers(element: ET.Element | None, key: str, default: str, count: int, where: str) -> np.ndarray:
    written = default if element is None else element.get(key, default)
    try:
        values = np.array([float(v) for v in written.split()], dtype=float)
    except ValueError:
        raise ValueError(f"{where} has {key}={written!r}, which is not {count} numbers") from None
    if values.shape != (count,):
        raise ValueError(f"{where} has {key}={written!r}, which is not {count} numbers")
    return values


def _number(element: ET.Element | None, key: str, where: str) -> float | None:
    if element is None or element.get(key) is None:
        return None
    return float(_numbers(element, key, "", 1, where)[0])


def _origin(element: ET.Element | None, where: str) -> np.ndarray:
    origin = None if element is None else element.find("origin")
    xyz = _numbers(origin, "xyz", "0 0 0", 3, f"the <origin> of {where}")
    return np.concatenate((xyz, _numbers(origin, "rpy", "0 0 0", 3, f"the <origin> of {where}")))


def _name(element: ET.Element, tag: str) -> str:
    name = element.get("name")
    if not name:
        raise ValueError(f"a <{tag}> has no name")
    return name


def _link(element: ET.Element) -> Link:
    name = _name(element, "link")
    inertial = element.find("inertial")
    if inertial is None:
        return Link(name, None)
    where = f"the <inertial> of link '{name}'"
    mass = _number(inertial.find("mass"), "value", where)
    block = inertial.find("inertia")
    I = {k: _number(block, k, where) or 0.0 for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    inertia = np.array(
        [
            [I["ixx"], I["ixy"], I["ixz"]],
            [I["ixy"], I["iyy"], I["iyz"]],
            [I["ixz"], I["iyz"], I["izz"]],
        ]
    )
    return Link(name, Inertial(0.0 if mass is None else mass, inertia, _origin(inertial, where)))


def _joint(element: ET.Element) -> Joint:
    name = _name(element, "joint")
    where = f"joint '{name}'"
    ends = {}
    for role in ("parent", "child"):
        end = element.find(role)
        if end is None or not end.get("link"):
            raise ValueError(f"{where} has no <{role} link=...>")
        ends[role] = end.get("link", "")
    limit = element.find("limit")
    mimic = element.find("mimic")
    return Joint(
        name,
        element.get("type", ""),
        ends["parent"],
        ends["child"],
        _origin(element, where),
        _numbers(element.find("axis"), "xyz", "1 0 0", 3, f"the <axis> of {where}"),
        None
        if limit is None
        else Limit(*(_number(limit, k, where) for k in ("lower", "upper", "effort", "velocity"))),
        "" if mimic is None else mimic.get("joint", "?"),
    )


def check_tree(tree: Tree, path: object = "<text>") -> None:
    """Raise :class:`URDFError` naming ``path`` and the link or joint unless the URDF is one tree of
    an arm's joints: unique names, joints of :data:`ARM_JOINTS` between existing links, one parent
    joint per link, one root link, no loop, and at least one movable joint."""
    links = [link.name for link in tree.links]
    if not links:
        raise URDFError(f"malformed URDF {path}: it declares no <link>")
    for kind, names in (("links", links), ("joints", [j.name for j in tree.joints])):
        twice = [name for name, count in Counter(names).items() if count > 1]
        if twice:
            raise URDFError(f"malformed URDF {path}: two {kind} are named '{twice[0]}'; names must be unique")
    known = set(links)
    parent_joint: dict[str, Joint] = {}
    for joint in tree.joints:
        if joint.type in OTHER_JOINTS:
            raise URDFError(
                f"URDF {path}: joint '{joint.name}' is {joint.type}; pinforce takes fixed-base arms, whose "
                f"joints are {', '.join(ARM_JOINTS)}: make it one of these or remove it"
            )
        if joint.type not in ARM_JOINTS:
            raise URDFError(
                f"malformed URDF {path}: joint '{joint.name}' has type '{joint.type}'; "
                f"give one of {', '.join(ARM_JOINTS)}"
            )
        for role, name in (("parent", joint.parent), ("child", joint.child)):
            if name not in known:
                raise URDFError(
                    f"malformed URDF {path}: joint '{joint.name}' names {role} link '{name}', "
                    "which does not exist"
                )
        if joint.parent == joint.child:
            raise URDFError(
                f"malformed URDF {path}: joint '{joint.name}' joins link '{joint.child}' to itself"
            )
        if joint.child in parent_joint:
            raise URDFError(
                f"malformed URDF {path}: link '{joint.child}' is the child of two joints, "
                f"'{parent_joint[joint.child].name}' and '{joint.name}'; a link has one parent joint "
                "(pinforce takes trees, not closed chains): remove one"
            )
        parent_joint[joint.child] = joint
    roots = [name for name in links if name not in parent_joint]
    if len(roots) > 1:
        raise URDFError(f"malformed URDF {path}: the links must form one tree, found roots {sorted(roots)}")
    _check_no_loop(tree, parent_joint, roots, path)
    if not any(joint.type != "fixed" for joint in tree.joints):
        raise URDFError(f"URDF {path} has no movable joint; a robot arm needs at least one")


def _check_no_loop(tree: Tree, parent_joint: dict[str, Joint], roots: list[str], path: object) -> None:
    """Every link reaches the root by its parent joints; a link that does not is on a loop, named."""
    reaches = set(roots)
    for link in (link.name for link in tree.links):
        chain: list[str] = []
        while link not in reaches and link not in chain:
            chain.append(link)
            link = parent_joint[link].parent  # every link but the root has a parent joint
        if link in reaches:
            reaches.update(chain)
            continue
        loop = chain[chain.index(link) :]
        joints = ", ".join(f"'{parent_joint[name].name}'" for name in reversed(loop))
        raise URDFError(
            f"malformed URDF {path}: joints {joints} form a closed loop through links "
            f"{', '.join(repr(n) for n in reversed(loop))}"
            + (f", apart from the root link '{roots[0]}'" if roots else ", and no link is the root")
            + "; a URDF is a tree: remove one of them"
        )
