"""The standalone recording of a run: ``animation.html``, the scene's commands and their animation as
one page that opens offline (as meshcat's ``static_html()`` builds it)."""

from __future__ import annotations

import base64
from pathlib import Path
from typing import Any

from pinforce.errors import ViewerError
from pinforce.files import write_text
from pinforce.simulation.result import Result

RECORDING = "animation.html"

_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title></head>
<body>
<div id="meshcat-pane"></div>
<script>
{js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{commands}
</script>
<style>
body {{margin: 0;}}
#meshcat-pane {{width: 100vw; height: 100vh; overflow: hidden;}}
</style>
</body>
</html>
"""


def require_meshcat() -> Any:
    """Import meshcat, or say how to install it."""
    try:
        import meshcat
    except ImportError:
        raise ViewerError("meshcat is not installed; pip install meshcat (or pip install pinforce)") from None
    return meshcat


def build_scene(result: Result) -> Any:
    """The :class:`pinforce.viewing.scene.Scene` of a run, from its arrays and metadata."""
    require_meshcat()
    from pinforce.viewing.scene import Scene
    from pinforce.viewing.spec import SceneSpec

    return Scene(result, SceneSpec.from_metadata(result.metadata))


def packed(command: Any) -> bytes:
    import umsgpack

    return bytes(umsgpack.packb(command.lower()))


def recording_html(scene: Any, title: str = "pinforce") -> str:
    """A standalone page: the scene's commands and its animation, as meshcat's static_html() builds it."""
    meshcat = require_meshcat()
    from meshcat.animation import Animation, AnimationFrameVisualizer, js_position, js_quaternion
    from meshcat.commands import SetAnimation

    animation = Animation(default_framerate=scene.fps)
    for k, updates in enumerate(scene.frames):
        for u in updates:
            frame = AnimationFrameVisualizer(animation, scene_path(u.path), k)
            if u.visible is not None:
                frame.set_property("visible", "boolean", u.visible)
            if u.matrix is not None:
                scale = [float(x) for x in (u.matrix[:3, :3] ** 2).sum(axis=0) ** 0.5]
                rotation = u.matrix.copy()
                rotation[:3, :3] /= scale
                frame.set_property("position", "vector3", js_position(u.matrix))
                frame.set_property("quaternion", "quaternion", js_quaternion(rotation))
                frame.set_property("scale", "vector3", scale)
    commands = [*scene.commands, SetAnimation(animation, play=True, repetitions=1)]
    fetches = "".join(
        'fetch("data:application/octet-binary;base64,{}")\n'
        "    .then(res => res.arrayBuffer())\n"
        "    .then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));\n".format(
            base64.b64encode(packed(c)).decode("ascii")
        )
        for c in commands
    )
    js = (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text(encoding="utf-8")
    return _PAGE.format(title=title, js=js, commands=fetches)


def scene_path(name: str) -> Any:
    from meshcat.path import Path as MeshcatPath

    return MeshcatPath(tuple(name.strip("/").split("/")))


def write_recording(result: Result, out_dir: str | Path, scene: Any = None) -> Path:
    """Write ``animation.html`` of the run into out_dir (its scene built if not given); returns its path."""
    path = Path(out_dir) / RECORDING
    title = f"pinforce: {result.metadata.get('scenario', 'run')}"
    write_text(path, recording_html(scene if scene is not None else build_scene(result), title=title))
    return path
