"""The meshcat import, in one place for the replay modules (a clear message when missing)."""

import warnings

try:
    with warnings.catch_warnings():
        # meshcat's server module imports pyzmq's deprecated ioloop shim; not our concern
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat
    import meshcat.geometry as mg
    import umsgpack
    from meshcat.animation import Animation, AnimationClip, AnimationTrack
    from meshcat.servers.tree import SceneTree, find_node, walk
except ImportError as err:  # pragma: no cover - meshcat is a declared dependency
    raise ImportError("the meshcat replay needs the 'meshcat' package: pip install meshcat") from err

__all__ = [
    "Animation",
    "AnimationClip",
    "AnimationTrack",
    "SceneTree",
    "find_node",
    "meshcat",
    "mg",
    "umsgpack",
    "walk",
]
