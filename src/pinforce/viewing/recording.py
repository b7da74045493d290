"""The standalone recording of a run: ``animation.html``, the scene's commands and their animation as
one page that opens offline (as meshcat's ``static_html()`` builds it).

Each command is packed as meshcat packs it (msgpack, meshes as typed arrays) and gzip-compressed, and
the page feeds them to the viewer in order, inflated by the browser's own ``DecompressionStream``
(Chromium 80, Firefox 113, Safari 16.4 and later). Meshes are the arm's triangles as Pinocchio
loaded them, each once; frames are those of the scene (:data:`pinforce.viewing.scene.FPS` per
simulated second), not the simulation's steps. A 5 s run of the Panda (7 joints, 11 meshes)
is 2.9 MB, where it was 16.5 MB with the meshes' Collada text and uncompressed commands.
"""

from __future__ import annotations

import base64
import gzip
import re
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
var commands = "{commands}";  // gzip of (uint32 little-endian length, msgpack command) pairs, base64
(async () => {{  // in order: an object before its transforms, the animation last
  const packed = (await fetch("data:application/octet-stream;base64," + commands)).body;
  const inflated = packed.pipeThrough(new DecompressionStream("gzip"));
  const bytes = new Uint8Array(await new Response(inflated).arrayBuffer());
  const view = new DataView(bytes.buffer);
  for (let at = 0; at < bytes.length; ) {{
    const length = view.getUint32(at, true);
    viewer.handle_command_bytearray(bytes.slice(at + 4, at + 4 + length));
    at += 4 + length;
  }}
}})();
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
    stream = b"".join(len(data).to_bytes(4, "little") + data for data in map(packed, commands))
    encoded = base64.b64encode(gzip.compress(stream, compresslevel=9, mtime=0)).decode("ascii")
    js = (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text(encoding="utf-8")
    return _PAGE.format(title=title, js=js, commands=encoded)


def page_commands(page: str) -> list[dict[str, Any]]:
    """The commands a page of :func:`recording_html` feeds its viewer, unpacked, in order."""
    import umsgpack

    found = re.search(r'var commands = "([A-Za-z0-9+/=]*)"', page)
    if found is None:
        raise ValueError("not a page of recording_html: it has no commands")
    stream, commands, at = gzip.decompress(base64.b64decode(found.group(1))), [], 0
    while at < len(stream):
        length = int.from_bytes(stream[at : at + 4], "little")
        commands.append(dict(umsgpack.unpackb(stream[at + 4 : at + 4 + length])))
        at += 4 + length
    return commands


def scene_path(name: str) -> Any:
    from meshcat.path import Path as MeshcatPath

    return MeshcatPath(tuple(name.strip("/").split("/")))


def write_recording(result: Result, out_dir: str | Path, scene: Any = None) -> Path:
    """Write ``animation.html`` of the run into out_dir (its scene built if not given); returns its path."""
    path = Path(out_dir) / RECORDING
    title = f"pinforce: {result.metadata.get('scenario', 'run')}"
    write_text(path, recording_html(scene if scene is not None else build_scene(result), title=title))
    return path
