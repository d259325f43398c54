"""A self-contained static HTML page of a meshcat scene (no server needed; opens offline).

:class:`RecordingWindow` is a meshcat "window" that keeps the scene tree like meshcat's
server does and replays the commands synchronously in order (meshcat's own
``static_html`` issues one asynchronous ``fetch`` per command, whose completion order is
not guaranteed); its page inlines meshcat's JavaScript, and a few lines of JavaScript
re-fit the orthographic view on resize.  :func:`avianid.viz.scene.static_html` draws a
replay into one.
"""

from __future__ import annotations

import base64
import html
import json
import os

from ._meshcat import SceneTree, find_node, meshcat, umsgpack, walk

__all__ = ["RecordingWindow"]


class RecordingWindow:
    """A meshcat window that keeps the scene tree instead of talking to a server.

    It applies commands as meshcat's server does (objects, transforms, properties,
    animations per node; ``delete`` drops a subtree), so ``Visualizer(window=...)``
    drawing code behaves the same; :meth:`get_scene` returns the static HTML.
    """

    web_url = None

    def __init__(self) -> None:
        self.tree = SceneTree()
        self.title = "avianid replay"
        self.view_half_size_m: tuple[float, float] | None = None

    def send(self, command) -> None:
        data = command.lower()
        packed = umsgpack.packb(data)
        path = [p for p in data["path"].split("/") if p]
        kind = data["type"]
        if kind == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
            return
        node = find_node(self.tree, path)
        if kind == "set_object":
            node.object = packed
            node.properties = []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed

    def commands(self) -> list[bytes]:
        """The scene as msgpack command blobs, objects before their properties and
        transforms, animations last (they refer to nodes that must exist)."""
        out, animations = [], []
        for node in walk(self.tree):
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
            if node.animation is not None:
                animations.append(node.animation)
        return out + animations

    def get_scene(self) -> str:
        js_path = os.path.join(os.path.dirname(meshcat.__file__), "viewer", "dist",
                               "main.min.js")
        with open(js_path, encoding="utf-8") as fh:
            main_js = fh.read()
        blobs = ",\n".join(json.dumps(base64.b64encode(c).decode("ascii"))
                           for c in self.commands())
        fit = ""
        if self.view_half_size_m is not None:
            fit = _FIT_SCRIPT % self.view_half_size_m
        return _HTML_TEMPLATE.format(title=html.escape(self.title), main_js=main_js,
                                     commands=blobs, fit=fit + _SEEK_SCRIPT)


_HTML_TEMPLATE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; background: #ffffff; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{main_js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = [
{commands}
  ];
  for (var i = 0; i < commands.length; i++) {{
    var s = atob(commands[i]);
    var bytes = new Uint8Array(s.length);
    for (var j = 0; j < s.length; j++) bytes[j] = s.charCodeAt(j);
    viewer.handle_command_bytearray(bytes);
  }}
}})();
</script>
{fit}
</body>
</html>
"""

# Keep the framed box [-hw, hw] x [-hh, hh] in view for any window shape (meshcat keeps
# the left edge and stretches the right one).
_FIT_SCRIPT = """<script>
(function () {
  var hw0 = %r, hh0 = %r;
  function fit() {
    var c = viewer.camera;
    if (!c || !c.isOrthographicCamera) return;
    var w = viewer.dom_element.offsetWidth, h = window.innerHeight;
    if (!(w > 0 && h > 0)) return;
    var hh = Math.max(hh0, hw0 * h / w), hw = hh * w / h;
    c.left = -hw; c.right = hw; c.top = hh; c.bottom = -hh;
    c.updateProjectionMatrix();
    viewer.set_dirty();
  }
  window.addEventListener("resize", fit);
  window.addEventListener("load", fit);
  requestAnimationFrame(fit);
  fit();
})();
</script>"""

# ``page.html#frame=0.4``: stop the animation at 0.4 of its length (screenshots, tests).
_SEEK_SCRIPT = """<script>
(function () {
  var m = /frame=([0-9.]+)/.exec(window.location.hash);
  if (!m || !viewer.animator) return;
  var a = viewer.animator, frac = Math.min(Math.max(parseFloat(m[1]), 0), 1);
  a.pause();
  a.seek(frac * a.duration * 0.999999);
  viewer.set_dirty();
})();
</script>"""
