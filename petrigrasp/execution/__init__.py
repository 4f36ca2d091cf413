"""Execution: the coordinator (net + rules + contact -> modified references), the plant protocol, the
closed loop and the trace."""

from petrigrasp.execution.coordinator import CoordinationRefused, Coordinator, References
from petrigrasp.execution.loop import closed_loop
from petrigrasp.execution.plant import Plant, Sample
from petrigrasp.execution.trace import PHASE3_NOT_REACHED, Event, SampleRecord, Trace

__all__ = ["PHASE3_NOT_REACHED", "CoordinationRefused", "Coordinator", "Event", "Plant", "References",
           "Sample", "SampleRecord", "Trace", "closed_loop"]
