"""How much fluid each of the twelve runs moves, beside its valve effort n_uV (docs/scenarios.md).

    python examples/fluid_moved.py [--scenarios DIR]

For every scenario with and without coordination (LC): the fluid volume pumped into and out of the
actuators, sum over joints and samples of |V_A[k+1] - V_A[k]| with the chamber volume of eq. 16,
V_A = V_dead + dV/dphi * phi + C_A * p (the gripper file's actuator parameters); the same split at the
first sample of the release (the plan's first opening, k_PDE of eq. 2); the path of the joint torques,
sum |M[k+1] - M[k]|; and n_uV (eq. 21). Where coordination is cheaper (scenarios 3 and 6) it moves
clearly less fluid; where its n_uV is higher (1, 4 and 5, the effort rows marked '!' in `petrigrasp
compare`) it moves about as much fluid as the uncoordinated grasp: the extra valve time is time spent
tracking the torque ramp that Table I restarts at k_SP3, not fluid (docs/scenarios.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from petrigrasp.grasp.runner import run_both
from petrigrasp.grasp.scenario import load_scenario
from simulator.params import load_params

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", type=Path, default=ROOT / "scenarios")
    args = ap.parse_args()
    print("scenario  LC   fluid moved (ul)  before k_PDE  from k_PDE  contact torque path (mNm)  n_uV")
    for n in range(1, 7):
        scenario = load_scenario(args.scenarios / f"scenario-{n}.yaml")
        params = load_params(scenario.gripper).joint
        for r in run_both(scenario):
            trace = r.trace
            phi = trace.plant_series("phi_rad")
            volume = (
                params.actuator_dead_volume_m3
                + params.actuator_displacement_m3_per_rad * phi
                + params.actuator_compliance_m3_per_Pa * trace.plant_series("pressure_Pa")
            )
            moved = np.abs(np.diff(volume, axis=0)).sum(axis=1) * 1e9  # per sample step, microlitres
            opening = np.flatnonzero(np.diff(trace.phi_r, axis=0).min(axis=1) < 0)  # eq. 2
            k_pde = int(opening[0]) if opening.size else len(moved)
            torque_path = np.abs(np.diff(trace.plant_series("torque_Nm"), axis=0)).sum() * 1e3
            lc = "on " if r.coordination else "off"
            before, after = moved[:k_pde].sum(), moved[k_pde:].sum()
            print(
                f"{n:<9} {lc}  {moved.sum():16.0f}  {before:12.0f}  {after:10.0f}  {torque_path:25.0f}  "
                f"{r.metrics.n_uV:4.0f}"
            )


if __name__ == "__main__":
    main()
