"""The grasp application: Table I trajectory modification in the coordinator, the plant protocol and
closed loop, scenarios, runs, metrics (eqs. 18-22), the coordination-net checks and sweeps."""

from petrigrasp.grasp.coordinator import CoordinationRefused, Coordinator, References
from petrigrasp.grasp.loop import closed_loop
from petrigrasp.grasp.plant import PlantSample, SampledPlant
from petrigrasp.grasp.trace import PHASE3_NOT_REACHED, Event, RunTrace, SampleRecord

__all__ = [
    "PHASE3_NOT_REACHED",
    "CoordinationRefused",
    "Coordinator",
    "Event",
    "PlantSample",
    "References",
    "RunTrace",
    "SampleRecord",
    "SampledPlant",
    "closed_loop",
]
