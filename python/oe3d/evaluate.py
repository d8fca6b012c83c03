"""The paper's evaluations: crossval (Table II) and open_ended (Table III).

Both return the dictionary `oe3d evaluate ... --out FILE` writes:
{"format_version": 1, "results": [one object per method]}.
"""

from ._oe3d import evaluate as _evaluate

crossval = _evaluate.crossval
open_ended = _evaluate.open_ended

__all__ = ["crossval", "open_ended"]
