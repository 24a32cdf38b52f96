"""The one floor-point type: a named point on the floor plan, world frame metres (x east, y north).

Every layer's point on the floor is a :class:`FloorPoint` with what that layer adds, not a restated copy of x, y
and a name:

- mission :class:`~flexifly.mission.result.Target` = point + the height to fly to (+ a search's find probability);
- perception :class:`~flexifly.assistant.perception.Place` = point + surface height, score and mosaic box;
- the answer's :class:`~flexifly.assistant.result.Location` and
  :class:`~flexifly.assistant.result.CandidateEvidence` = point + height and what was found or measured there;
- the plan's :class:`~flexifly.assistant.planning.plan.Spot` = a point the person gave;
- grounding's :class:`~flexifly.vision.grounding.Candidate` = an image box + score, with its floor point when
  the caller can place it.

The pydantic ones (answer, store, API and plan JSON) inherit the three fields from here, so their JSON stays flat
(``{"label": ..., "x_m": ..., "y_m": ...}`` plus their own fields). A point is turned into another layer's with
:meth:`FloorPoint.point_fields` (the three fields, to build a pydantic one) or ``dataclasses.replace``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class FloorPoint:
    """A named floor point: ``label`` what it is ("sofa", "phone", "ambient"), ``x_m`` east and ``y_m`` north,
    metres in the world frame."""

    label: str
    x_m: float
    y_m: float

    @property
    def xy(self) -> tuple[float, float]:
        """(x, y) in metres, world frame."""
        return (self.x_m, self.y_m)

    def distance_m(self, other: FloorPoint) -> float:
        """Distance on the floor to ``other`` (m; heights ignored)."""
        return math.hypot(self.x_m - other.x_m, self.y_m - other.y_m)

    def point_fields(self, label: str | None = None) -> dict[str, Any]:
        """The floor point's own fields (label, x_m, y_m), to build another layer's point from this one: the same
        point, under another ``label`` when given (a sensing target's id for a place)."""
        return {"label": self.label if label is None else label, "x_m": self.x_m, "y_m": self.y_m}
