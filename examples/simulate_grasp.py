"""One grasp with the bundled two-finger hand and the plan passed through unmodified (no coordination).

    python examples/simulate_grasp.py [--scenario 1..6] [--out DIR] [--ideal]

Writes DIR/grasp_scenario<N>.png, a plot like the paper's Fig. 3 (per joint: reference vs actual angle,
reference vs true vs estimated torque, detected vs true contact, valve commands; the pump command), and
DIR/fingers_scenario<N>.png, the fingers and the object at chosen instants. Without the coordination layer
the modified reference equals the planned one, so only one reference curve is drawn.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from simulator import ObjectSpec, load_gripper, plan_grasp

TABLE_II = {1: (1.5, 0.0, 4.75), 2: (1.5, -0.75, 9.0), 3: (2.25, 0.0, 4.75), 4: (1.125, 0.0, 4.75),
            5: (1.275, -0.25, 4.75), 6: (2.25, 0.25, 4.75)}


def plot_fig3(tr, plan, title: str, path: Path) -> None:
    n = len(tr.joints)
    fig, axes = plt.subplots(4, n, figsize=(5.5 * n, 9.5), sharex=True, squeeze=False)
    t = tr.t_s
    for j, name in enumerate(tr.joints):
        ax = axes[0, j]
        ax.plot(t, np.degrees(tr.phi_ref_rad[:, j]), "-.", color="0.3", label=r"$\varphi_r$ (= $\varphi_s$)")
        ax.plot(t, np.degrees(tr.phi_rad[:, j]), color="C0", label=r"$\varphi$")
        ax.axvline(plan.k_PC[j] * plan.t_a_s, color="C2", lw=0.8, ls=":", label=r"$k_{PC}$")
        ax.axvline(plan.k_PDE[j] * plan.t_a_s, color="C3", lw=0.8, ls=":", label=r"$k_{PDE}$")
        ax.set_ylabel("angle [deg]")
        ax.set_title(f"{name}")
        ax.legend(loc="upper right", fontsize=8)
        ax = axes[1, j]
        ax.plot(t, tr.torque_ref_Nm[:, j], "-.", color="0.3", label=r"$M_r$ (= $M_s$)")
        ax.plot(t, tr.torque_Nm[:, j], color="C1", label="M (true)")
        ax.plot(t, tr.torque_est_Nm[:, j], color="C4", lw=0.8, alpha=0.8, label=r"$\hat M$ (estimated)")
        ax.set_ylabel("torque [Nm]")
        ax.legend(loc="upper right", fontsize=8)
        ax = axes[2, j]
        ax.step(t, tr.contact_true[:, j].astype(float) + 0.04, where="post", color="C2",
                label="contact (true)")
        ax.step(t, tr.contact[:, j].astype(float), where="post", color="C3", label="C (detected)")
        torque = (tr.mode[:, j] == "torque").astype(float)
        ax.fill_between(t, 0, torque * 0.5, step="post", color="C1", alpha=0.2, label="torque control")
        ax.set_ylim(-0.1, 1.2)
        ax.set_ylabel("contact")
        ax.legend(loc="upper right", fontsize=8)
        ax = axes[3, j]
        ax.step(t, tr.valve[:, j], where="post", color="C0", lw=0.8, label=r"$u_V$")
        ax.step(t, tr.pump, where="post", color="C5", lw=0.8, alpha=0.8, label=r"$u_P$ (shared pump)")
        ax.set_ylim(-1.1, 1.1)
        ax.set_ylabel("command")
        ax.set_xlabel("t [s]")
        ax.legend(loc="lower right", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_fingers(g, tr, obj: ObjectSpec, instants: list[float], path: Path) -> None:
    fig, axes = plt.subplots(1, len(instants), figsize=(3.6 * len(instants), 4.0), squeeze=False)
    for ax, t_i in zip(axes[0], instants, strict=True):
        k = min(round(t_i / g.sample_time_s), tr.t_s.size - 1)
        for poly in g.finger_polylines(tr.phi_rad[k]):
            ax.plot(poly[:, 0] * 100, poly[:, 1] * 100, "-", color="C0", lw=8, solid_capstyle="round",
                    alpha=0.6)
            ax.plot(poly[:, 0] * 100, poly[:, 1] * 100, "o-", color="C0", lw=1, ms=3)
        cx, cy = tr.object_xy_m[k] * 100
        ax.add_patch(plt.Circle((cx, cy), obj.radius_m * 100, color="C1", alpha=0.5))
        ax.add_patch(plt.Circle((obj.x_m * 100, obj.y_m * 100), obj.radius_m * 100, fill=False, ls=":",
                                color="0.4"))
        ax.axhline(0.0, color="k", lw=2)
        ax.set_aspect("equal")
        ax.set_xlim(-6, 6)
        ax.set_ylim(-0.5, 11)
        c = "".join("T" if v else "-" for v in tr.contact[k])
        ax.set_title(f"t = {tr.t_s[k]:.2f} s  C = [{c}]", fontsize=9)
        ax.set_xlabel("x [cm] (WKS)")
    axes[0, 0].set_ylabel("y [cm]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", type=int, default=1, choices=sorted(TABLE_II))
    ap.add_argument("--out", type=Path, default=Path("out"))
    ap.add_argument("--ideal", action="store_true", help="ideal contact sensing instead of model-based")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    planned = ObjectSpec.from_cm(1.5, 0.0, 4.75)
    obj = ObjectSpec.from_cm(*TABLE_II[args.scenario])
    plan = plan_grasp("two-finger", planned)
    g = load_gripper("two-finger", obj=obj, contact_sensing="ideal" if args.ideal else "model")
    tr = g.run(plan.phi_r_rad, plan.M_r_Nm)
    r, x, y = TABLE_II[args.scenario]
    sensing = "ideal" if args.ideal else "model-based"
    title = (f"Scenario {args.scenario}: object r = {r} cm at ({x}, {y}) cm; "
             f"plan for r = 1.5 cm at (0, 4.75) cm\nreference unmodified; {sensing} contact detection")
    p1 = args.out / f"grasp_scenario{args.scenario}.png"
    plot_fig3(tr, plan, title, p1)
    k_pc = int(plan.k_PC.min())
    instants = [0.0, k_pc * plan.t_a_s, plan.t_release_s - 0.2, plan.t_release_s + 0.4]
    p2 = args.out / f"fingers_scenario{args.scenario}.png"
    plot_fingers(g, tr, obj, instants, p2)
    d = (tr.object_xy_m[-1] - tr.object_xy_m[0]) * 100
    print(f"first detected contact: {tr.first_contact()}, true: {tr.first_contact(False)}")
    print(f"object moved dx = {d[0]:+.3f} cm, dy = {d[1]:+.3f} cm; wrote {p1} and {p2}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
