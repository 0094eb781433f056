"""The calibration put into a user's own URDF (or xacro): the named joints' origins and axes replaced so
that the chain is the identified one; every other element left as it is."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

from scara_cpa_ros.errors import UrdfError
from scara_cpa_ros.files import note_read, read_text
from scara_cpa_ros.model.vector_model import REVOLUTE, VectorModel
from scara_cpa_ros.urdf.writer import TARGET_LINK, comment, joint_origins, set_origin

_KINDS = {REVOLUTE: ("revolute", "continuous"), "prismatic": ("prismatic",)}


def _link(joint: ET.Element, end: str, path: Path) -> str:
    """The parent or child link a joint names."""
    element = joint.find(end)
    link = None if element is None else element.get("link")
    if not link:
        raise UrdfError(f"{path}: joint {joint.get('name')} has no <{end} link=...>: it is not valid URDF")
    return link


def read_robot_xml(path: Path) -> str:
    """The URDF text of a .urdf file, or of a .xacro file expanded with the xacro package."""
    if path.suffix != ".xacro":
        try:
            return read_text(path)
        except (OSError, UnicodeDecodeError) as error:
            raise UrdfError(f"{path}: cannot be read ({type(error).__name__}): give a URDF or xacro file") from None
    import xacro

    before = len(xacro.all_includes)
    try:
        text: str = xacro.process_file(str(path)).toxml()
    except Exception as error:  # xacro raises many kinds, each a problem of the file
        raise UrdfError(
            f"{path}: xacro cannot expand it: {str(error).splitlines()[0] if str(error) else type(error).__name__}"
        ) from None
    for read in [path, *map(Path, xacro.all_includes[before:])]:  # xacro lists the files it includes
        note_read(read)
    return text


def merged_urdf(text: str, path: Path, model: VectorModel, joint_names: Sequence[str], source: str) -> str:
    """The URDF with joints `joint_names` (joint 1 first) put on the identified chain: joint 1's parent
    link becomes the calibrated base frame scara_base, each joint turns or slides about its own z, a
    link `target` is added at the target point."""
    try:
        root = ET.fromstring(text, parser=ET.XMLParser(target=ET.TreeBuilder(insert_comments=True)))
    except ET.ParseError as error:
        raise UrdfError(f"{path}: not XML ({error})") from None
    if root.tag != "robot":
        raise UrdfError(f"{path}: not a URDF (its root is <{root.tag}>, not <robot>)")
    if len(joint_names) != model.n_joints:
        raise UrdfError(f"--joints names {len(joint_names)} joints, the calibration has {model.n_joints}: name each")
    joints = {str(j.get("name")): j for j in root.findall("joint")}
    links = {link.get("name") for link in root.findall("link")}
    if TARGET_LINK in links:
        raise UrdfError(f"{path}: has a link named {TARGET_LINK!r} already: rename it")
    chain: list[ET.Element] = []
    for k, (name, kind) in enumerate(zip(joint_names, model.joint_types, strict=True)):
        joint = joints.get(name)
        if joint is None:
            raise UrdfError(f"{path}: no joint named {name!r}: its joints are {', '.join(sorted(joints))}")
        if joint.get("type") not in _KINDS[kind]:
            raise UrdfError(f"{path}: joint {name} is {joint.get('type')}, the calibration's joint {k + 1} is {kind}")
        if chain and _link(joint, "parent", path) != _link(chain[-1], "child", path):
            raise UrdfError(f"{path}: joint {name} does not follow {chain[-1].get('name')}: give them in chain order")
        chain.append(joint)
    origins = joint_origins(model)
    for joint, T in zip(chain, origins[:-1], strict=True):
        set_origin(joint, T)
        axis = joint.find("axis")
        if axis is None:
            axis = ET.SubElement(joint, "axis")
        axis.attrib = {"xyz": "0 0 1"}
    root.append(comment(f"the target of the calibration {source}, added by scara-cpa urdf into this copy"))
    target = ET.SubElement(root, "joint", name=f"{TARGET_LINK}_joint", type="fixed")
    ET.SubElement(target, "parent", link=_link(chain[-1], "child", path))
    ET.SubElement(target, "child", link=TARGET_LINK)
    set_origin(target, origins[-1])
    ET.SubElement(root, "link", name=TARGET_LINK)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
