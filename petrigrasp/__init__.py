"""petrigrasp: grasp-phase coordination with Petri nets, and a fast P/T net engine and analyser."""

__version__ = "0.1.0"
