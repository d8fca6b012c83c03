"""oe3d: open-ended 3D object category learning and recognition (Kasaei, IROS 2019).

The C++ library oe3d for Python, with NumPy arrays (docs/python.md). Clouds: load_cloud, Cloud
(from arrays or an Open3D cloud); features: extract_features, Features; learning: Agent,
Recognition; persistence: Memory (the files the `oe3d` command line reads and writes);
evaluations: oe3d.evaluate.crossval and oe3d.evaluate.open_ended. Errors are oe3d.Error and its
subclasses, with the library's one-line messages.
"""

from ._oe3d import (
    Agent,
    BusyError,
    Cloud,
    DepthCamera,
    Error,
    Features,
    FormatError,
    InvalidArgument,
    InvalidInput,
    IoError,
    Memory,
    Recognition,
    __version__,
    default_params,
    extract_features,
    load_cloud,
    methods,
    render_view,
    sample_viewpoints,
)
from . import evaluate

__all__ = [
    "Agent",
    "BusyError",
    "Cloud",
    "DepthCamera",
    "Error",
    "Features",
    "FormatError",
    "InvalidArgument",
    "InvalidInput",
    "IoError",
    "Memory",
    "Recognition",
    "default_params",
    "evaluate",
    "extract_features",
    "load_cloud",
    "methods",
    "render_view",
    "sample_viewpoints",
]
