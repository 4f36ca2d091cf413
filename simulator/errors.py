"""Errors of the simulator; imports nothing of ours so every module can raise them."""

from __future__ import annotations


class SimulationError(RuntimeError):
    """The simulation cannot continue: a non-finite state, input or parameter.

    The message always names the offending quantity (state variable, joint, key path) and, for
    integration failures, the simulated time, so a NaN never travels silently into a trace.
    """


class ParameterError(SimulationError, ValueError):
    """A parameter file or dictionary is invalid; the message starts with the key path."""
