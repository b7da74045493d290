"""The viewer's scene of a recorded run, as Meshcat commands.

The arm from its URDF visuals (meshes as the triangles Pinocchio loaded), the desired path Xd
as a line, the wall as a translucent surface (the environment's, as the run folder keeps it),
the end-effector trail, the tool frame (and a pose task's desired frame) and the contact force
F as an arrow scaled by |F|; at most :data:`MAX_FRAMES` frames, :data:`FPS` per simulated
second or fewer for a long run.
A scene is built from a :class:`Result` and the metadata its run folder keeps (see
:func:`pinforce.scenario.run.describe`), never from a live simulation, so the same run
always gives the same commands (object ids are derived from names).

Importing this module imports meshcat; :mod:`pinforce.viewing.viewer` does so only when
a viewer is asked for.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import meshcat.geometry as mg
import meshcat.transformations as tf
import numpy as np
import pinocchio as pin
from meshcat.commands import SetObject, SetProperty, SetTransform
from meshcat.path import Path as MeshcatPath

from pinforce.errors import URDFError, ViewerError
from pinforce.robot.axes import AXIS_INDEX
from pinforce.robot.catalog import build_model, visual_geometry
from pinforce.robot.orientation import desired_frames
from pinforce.simulation.result import Result
from pinforce.viewing import camera
from pinforce.viewing.spec import SceneSpec
from pinforce.world.environments.base import Surface

FPS = 60  # frames per second of simulated time, live and recorded
MAX_FRAMES = 6001  # 100 s at FPS; a longer run is shown at fewer frames per second
ARROW_LENGTH = 0.25  # [m] length of the force arrow at the run's largest |F|
TRAIL_RADIUS = 0.006  # [m]
WALL_HEIGHT = 0.2  # [m] extent of a 2-D task's surface across the task plane
TOOL_AXES = 0.12  # [m] length of the end-effector frame's axes (x red, y green, z blue)
DESIRED_AXES = 0.18  # [m] length of a pose task's desired frame's axes (Xd, R_d), beyond the tool's
DESIRED_OPACITY = 0.45  # the desired frame's axes are translucent
Command = Any  # a meshcat.commands SetObject, SetTransform or SetProperty


class Update(NamedTuple):
    """One change of one frame: a node's transform (4, 4) (may carry scale) or its visibility."""

    path: str
    matrix: np.ndarray | None = None
    visible: bool | None = None


def _path(name: str) -> MeshcatPath:
    return MeshcatPath(tuple(name.strip("/").split("/")))


def _object(kind: type[mg.Object], name: str, geometry: Any, material: mg.Material) -> mg.Object:
    """A Meshcat object whose ids derive from its name, so that recordings are reproducible."""
    geometry.uuid, material.uuid = f"{name}:geometry", f"{name}:material"
    obj = kind(geometry, material)
    obj.uuid = name
    return obj


def _hex(rgba: np.ndarray) -> int:
    r, g, b = (round(255 * float(c)) for c in rgba[:3])
    return (r << 16) | (g << 8) | b


def _aim(direction: np.ndarray) -> np.ndarray:
    """A rotation (4, 4) taking the local y axis (Meshcat cylinders) to ``direction``."""
    norm = float(np.linalg.norm(direction))
    if norm < 1e-12:
        return np.eye(4)
    d = direction / norm
    axis = np.cross([0.0, 1.0, 0.0], d)
    s, c = float(np.linalg.norm(axis)), float(d[1])
    if s < 1e-9:
        return np.eye(4) if c > 0 else tf.rotation_matrix(np.pi, [1.0, 0.0, 0.0])
    return tf.rotation_matrix(np.arctan2(s, c), axis / s)


def _visual(geom: pin.GeometryObject, name: str) -> tuple[mg.Object, np.ndarray] | None:
    """The Meshcat object of one URDF visual and its fixed offset (4, 4); None if unsupported."""
    shape, kind = geom.geometry, type(geom.geometry).__name__
    offset = np.eye(4)
    if kind == "Box":
        geometry: Any = mg.Box((2.0 * shape.halfSide).tolist())
    elif kind == "Cylinder":
        geometry = mg.Cylinder(2.0 * float(shape.halfLength), float(shape.radius))
        offset = tf.rotation_matrix(np.pi / 2, [1.0, 0.0, 0.0])  # Meshcat's y axis onto the URDF's z
    elif kind == "Sphere":
        geometry = mg.Sphere(float(shape.radius))
    elif getattr(shape, "num_tris", 0) > 0:  # a mesh as Pinocchio loaded it, its scale applied
        triangles = (shape.tri_indices(i) for i in range(shape.num_tris))
        faces = np.array([(t[0], t[1], t[2]) for t in triangles], dtype=np.uint32)
        geometry = mg.TriangularMeshGeometry(np.asarray(shape.vertices(), dtype=np.float32), faces)
    elif Path(geom.meshPath).suffix.lower() in (".stl", ".obj", ".dae"):
        loaders = {".stl": mg.StlMeshGeometry, ".obj": mg.ObjMeshGeometry, ".dae": mg.DaeMeshGeometry}
        geometry = loaders[Path(geom.meshPath).suffix.lower()].from_file(geom.meshPath)
        offset = np.diag([*np.asarray(geom.meshScale, dtype=float), 1.0])
    else:
        return None
    rgba = np.asarray(geom.meshColor, dtype=float)
    material = mg.MeshPhongMaterial(color=_hex(rgba), opacity=float(rgba[3]))
    return _object(mg.Mesh, name, geometry, material), offset


def _check_run(result: Result, spec: SceneSpec, model: pin.Model) -> int:
    """The end-effector frame's id, once the run's arrays are checked to fit the model it names."""
    if not model.existFrame(spec.end_effector):
        frames = ", ".join(f.name for f in model.frames)
        raise ViewerError(
            f"the run's summary.json names the end-effector frame '{spec.end_effector}', which "
            f"{spec.urdf.name} does not have; its frames are: {frames}"
        )
    if result.q.shape[1] != model.nq:
        raise ViewerError(
            f"the run's trajectory.npz has q of {result.q.shape[1]} columns, but the arm it names "
            f"({spec.urdf.name}) has {model.nq} joint coordinates"
        )
    if result.X.shape[1] != len(spec.task_axes):
        raise ViewerError(
            f"the run's trajectory.npz has X of {result.X.shape[1]} columns, but its task axes are "
            f"'{spec.task_axes}'"
        )
    return int(model.getFrameId(spec.end_effector))


class Scene:
    """The static objects of a run and, per frame, the updates that animate them.

    Args:
        result: the recorded run. spec: its scene metadata. fps: frames per simulated second.
    """

    def __init__(self, result: Result, spec: SceneSpec, fps: float = FPS) -> None:
        if len(result.t) < 2:
            raise ViewerError("the run recorded fewer than two samples; there is nothing to show")
        duration = float(result.t[-1] - result.t[0])
        self.fps: float = min(float(fps), (MAX_FRAMES - 1) / duration) if duration > 0 else float(fps)
        fps = self.fps
        try:  # the model the run used (locked joints, added frames) and its meshes
            model = build_model(spec.source())
            visuals = visual_geometry(spec.source())
        except URDFError as exc:
            raise ViewerError(f"cannot show the robot: {exc}") from None
        data, vdata = model.createData(), pin.GeometryData(visuals)
        frame_id = _check_run(result, spec, model)
        self.axes = [AXIS_INDEX[a] for a in spec.task_axes]
        t = result.t
        times = t[0] + np.arange(min(round(duration * fps) + 1, MAX_FRAMES)) / fps
        self.times = times - t[0]  # (m,) [s] from the start of the run
        samples = np.minimum(np.searchsorted(t, times - 1e-9), len(t) - 1)

        self.commands: list[Command] = []
        arm: list[tuple[str, np.ndarray]] = []
        for geom in visuals.geometryObjects:
            made = _visual(geom, f"/meshcat/arm/{geom.name}")
            if made is not None:
                self.commands.append(SetObject(made[0], path=_path(f"/meshcat/arm/{geom.name}")))
                arm.append((f"/meshcat/arm/{geom.name}", made[1]))
        placements, tips, tools = [], [], []
        for k in samples:
            pin.forwardKinematics(model, data, result.q[k])
            pin.updateGeometryPlacements(model, data, visuals, vdata)
            tool = pin.updateFramePlacement(model, data, frame_id)
            tips.append(tool.translation.copy())
            tools.append(tool.homogeneous.copy())
            placements.append(
                [
                    vdata.oMg[visuals.getGeometryId(p.rsplit("/", 1)[1])].homogeneous @ offset
                    for p, offset in arm
                ]
            )
        self.tips = np.array(tips)  # (m, 3) [m] end-effector positions
        self.tools = np.array(tools)  # (m, 4, 4) end-effector frames, world ← tool
        self.plane = self.tips[0]  # world point of the task plane
        self.normal_axis = 3 - sum(self.axes) if len(self.axes) == 2 else 1  # world axis across the plane
        self.desired = None  # a pose task's desired frames (m, 4, 4), world ← (Xd, R_d)
        if result.orientation_error is not None:  # R_d = exp(log(R_d Rᵀ)) R
            Xd = self.world(result.Xd[samples])
            self.desired = desired_frames(result.orientation_error[samples], self.tools, Xd)
        self._add_static(result, spec)
        bodies = np.array(placements)[..., :3, 3].reshape(-1, 3)  # every visual's origin in every frame
        self._add_camera(self.world(result.Xd), bodies, spec)
        self.frames = [self._frame(j, k, placements[j], arm, result) for j, k in enumerate(samples)]
        for u in self.frames[0]:  # the first frame, for a page that does not play the animation
            if u.matrix is not None:
                self.commands.append(SetTransform(u.matrix, _path(u.path)))
            if u.visible is not None:
                self.commands.append(SetProperty("visible", u.visible, _path(u.path)))

    def world(self, X: np.ndarray) -> np.ndarray:
        """Task points (k, p) to world points (k, 3) in the task plane through the first tip position."""
        out = np.tile(self.plane, (len(X), 1))
        out[:, self.axes] = X
        return out

    def vector(self, F: np.ndarray) -> np.ndarray:
        """A task vector (p,) as a world vector (3,)."""
        out = np.zeros(3)
        out[self.axes] = F
        return out

    def _add_static(self, result: Result, spec: SceneSpec) -> None:
        add = self.commands.append
        desired = self.world(result.Xd).T.astype(np.float32)
        line = _object(
            mg.Line, "/meshcat/desired", mg.PointsGeometry(desired), mg.LineBasicMaterial(color=0x202020)
        )
        add(SetObject(line, path=_path("/meshcat/desired")))
        if spec.surface is not None:
            add(SetObject(self._surface(spec.surface), path=_path("/meshcat/wall")))
        for j in range(1, len(self.tips)):
            length = float(np.linalg.norm(self.tips[j] - self.tips[j - 1]))
            segment = _object(
                mg.Mesh,
                f"/meshcat/trail/{j}",
                mg.Cylinder(max(length, 1e-6), TRAIL_RADIUS),
                mg.MeshLambertMaterial(color=0xCC1F1F),
            )
            add(SetObject(segment, path=_path(f"/meshcat/trail/{j}")))
            middle = tf.translation_matrix((self.tips[j] + self.tips[j - 1]) / 2)
            add(SetTransform(middle @ _aim(self.tips[j] - self.tips[j - 1]), _path(f"/meshcat/trail/{j}")))
        triads = [("/meshcat/tool", TOOL_AXES, 1.0)]  # which way the tool points, and should (pose task)
        if self.desired is not None:
            triads.append(("/meshcat/tool_desired", DESIRED_AXES, DESIRED_OPACITY))
        for name, length, opacity in triads:  # translucent where opacity < 1
            material = mg.LineBasicMaterial(vertexColors=True, opacity=opacity)
            axes = _object(mg.LineSegments, name, mg.triad(length).geometry, material)
            add(SetObject(axes, path=_path(name)))
        arrow = mg.MeshLambertMaterial(color=0xE0B000)
        add(
            SetObject(
                _object(mg.Mesh, "/meshcat/force/shaft", mg.Cylinder(1.0, 0.008), arrow),
                path=_path("/meshcat/force/shaft"),
            )
        )
        head = mg.Cylinder(0.05, radiusTop=0.0, radiusBottom=0.02)
        add(
            SetObject(
                _object(mg.Mesh, "/meshcat/force/head", head, mg.MeshLambertMaterial(color=0xE0B000)),
                path=_path("/meshcat/force/head"),
            )
        )
        self.force_scale = ARROW_LENGTH / max(float(result.force_magnitude.max()), 1e-9)  # [m/N]

    def _surface(self, surface: Surface) -> mg.Object:
        """The environment's surface: triangles in 3-D, or segments swept across the task plane."""
        vertices = self.world(surface.vertices)
        faces = surface.faces
        if faces.shape[1] == 2:  # segments of a 2-D task: a band WALL_HEIGHT wide across the plane
            across = np.zeros(3)
            across[self.normal_axis] = WALL_HEIGHT / 2
            m = len(vertices)
            vertices = np.concatenate([vertices - across, vertices + across])
            faces = np.concatenate([[[a, b, m + a], [b, m + b, m + a]] for a, b in faces])
        material = mg.MeshLambertMaterial(color=0x8090A0, opacity=0.3, transparent=True)
        geometry = mg.TriangularMeshGeometry(vertices, faces.tolist())
        return _object(mg.Mesh, "/meshcat/wall", geometry, material)

    def _add_camera(self, task: np.ndarray, bodies: np.ndarray, spec: SceneSpec) -> None:
        """Frame the task's points (k, 3) and the visuals' origins (m, 3), looking at the task's plane
        obliquely (:mod:`pinforce.viewing.camera`)."""
        if len(self.axes) == 3:
            surface = None
            if spec.surface is not None:  # its first triangle, in the world
                surface = self.world(spec.surface.vertices[spec.surface.faces[0]])
            direction = camera.view_direction(task, camera.task_normal(task, surface), np.zeros(3))
        else:
            direction = camera.planar_direction(self.normal_axis, self.axes[0])
        target, offset = camera.framing(np.concatenate([task, bodies]), direction)
        # Meshcat 0.3's camera always looks at the world origin: move the scene there instead.
        self.commands.append(SetTransform(tf.translation_matrix(-target), _path("/meshcat")))
        # The camera's frame is y up: world (x, y, z) is (x, z, -y) there.
        position = [float(offset[0]), float(offset[2]), float(-offset[1])]
        self.commands.append(SetProperty("position", position, _path("/Cameras/default/rotated/<object>")))
        # A light background; no floor grid (seen edge on) and no world axes (the scene is moved).
        self.commands.append(SetProperty("visible", False, _path("/Grid")))
        self.commands.append(SetProperty("visible", False, _path("/Axes")))
        self.commands.append(SetProperty("top_color", [1.0, 1.0, 1.0], _path("/Background")))
        self.commands.append(SetProperty("bottom_color", [0.78, 0.8, 0.84], _path("/Background")))

    def _frame(
        self, j: int, k: int, placements: list[np.ndarray], arm: list[tuple[str, np.ndarray]], result: Result
    ) -> list[Update]:
        updates = [Update(path, matrix) for (path, _), matrix in zip(arm, placements, strict=True)]
        updates.append(Update("/meshcat/tool", self.tools[j]))
        if self.desired is not None:
            updates.append(Update("/meshcat/tool_desired", self.desired[j]))
        if j == 0:
            updates += [Update(f"/meshcat/trail/{i}", visible=False) for i in range(1, len(self.tips))]
        else:
            updates.append(Update(f"/meshcat/trail/{j}", visible=True))
        force = self.vector(result.F[k])
        length = self.force_scale * float(np.linalg.norm(force))
        base = tf.translation_matrix(self.tips[j]) @ _aim(force)
        updates.append(Update("/meshcat/force", visible=length > 1e-3))
        updates.append(Update("/meshcat/force", base))
        updates.append(
            Update(
                "/meshcat/force/shaft",
                tf.translation_matrix([0, length / 2, 0]) @ np.diag([1.0, max(length, 1e-6), 1.0, 1.0]),
            )
        )
        updates.append(Update("/meshcat/force/head", tf.translation_matrix([0, length + 0.025, 0])))
        return updates
