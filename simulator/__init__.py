"""The bundled hydraulic gripper simulator (paper section III, eqs. 13-17); numpy and scipy only.

    from simulator import load_gripper, plan_grasp, ObjectSpec
    planned = ObjectSpec.from_cm(1.5, 0.0, 4.75)
    g = load_gripper("two-finger", obj=ObjectSpec.from_cm(2.25, 0.0, 4.75), contact_sensing="model")
    plan = plan_grasp("two-finger", planned, g.sample_time_s)
    s = g.reset()
    for k in range(plan.k_max - 1):
        s = g.step(plan.phi_r_rad[k], plan.M_r_Nm[k])

See simulator/README.md for the model, its equations and the basis of every parameter.
"""

from .contact_object import ObjectSpec
from .errors import ParameterError, SimulationError
from .gripper import Gripper, Sample, Trace, load_gripper
from .overlap import Overlap, start_overlaps
from .params import BUNDLED, GripperParams, load_params
from .plan import Plan, plan_grasp
from .validity import RunGeometry, run_geometry, torque_capacity_Nm

__all__ = [
    "BUNDLED",
    "Gripper",
    "GripperParams",
    "ObjectSpec",
    "Overlap",
    "ParameterError",
    "Plan",
    "RunGeometry",
    "Sample",
    "SimulationError",
    "Trace",
    "load_gripper",
    "load_params",
    "plan_grasp",
    "run_geometry",
    "start_overlaps",
    "torque_capacity_Nm",
]
