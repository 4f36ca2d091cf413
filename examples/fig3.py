"""Reproduce the paper's Fig. 3: planned and modified references of one joint and its contact signal.

A ramp plan (known in advance, as section II requires) for two one-joint fingers, and an object nearer
to the thumb and farther from the forefinger than planned: the thumb touches before its planned contact
(k_RC < k_PC), waits in phase 2 for the late forefinger, then follows the planned torque from k_PC
(shifted to start at k_SP3); at the release it
follows the planned opening from k_EQ (shifted to k_SP5). Contact is idealised: a finger touches when
its angle reference reaches its object, and loses contact once its torque reference is negative.

    .venv/bin/python examples/fig3.py [OUT.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from petrigrasp.dsl import load_grasp
from petrigrasp.grasp import Coordinator

ROOT = Path(__file__).resolve().parent.parent
T_A = 0.01  # s
DURATION = 3.0  # s


def ramp_plan(t: np.ndarray, phi_c_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """phi_r: close at 60 deg/s from 0.2 s to phi_c + 8 deg, open from 2.0 s; M_r: from the planned contact
    ramp to 0.05 Nm in 0.3 s, release from 2.0 s to -0.02 Nm in 0.2 s."""
    t_c = 0.2 + phi_c_deg / 60.0
    top = phi_c_deg + 8.0
    phi = np.clip((t - 0.2) * 60.0, 0.0, top) - np.clip((t - 2.0) * 60.0, 0.0, top)
    M = np.where(t >= t_c, np.clip((t - t_c) / 0.3, 0.0, 1.0) * 0.05, 0.0)
    M = np.where(t >= 2.0, 0.05 - np.clip((t - 2.0) / 0.2, 0.0, 1.0) * 0.07, M)
    return np.radians(phi), M


def main(out: Path) -> Path:
    net, rules = load_grasp(ROOT / "nets" / "grasp.pn")
    assert rules is not None
    t = np.arange(1, int(DURATION / T_A) + 1) * T_A  # sample k at t = k * t_a
    planned = (40.0, 40.0)  # planned contact angles, deg
    real = np.radians([30.0, 45.0])  # the object is nearer to the thumb, farther from the forefinger
    cols = [ramp_plan(t, p) for p in planned]
    phi_r = np.stack([c[0] for c in cols], axis=1)
    M_r = np.stack([c[1] for c in cols], axis=1)
    coord = Coordinator(net, rules, phi_r, M_r, net.joints, T_A)
    phi_s_prev = np.zeros(2)
    M_s_prev = np.zeros(2)
    touching = np.zeros(2, dtype=bool)
    for _ in t:
        touching = (M_s_prev >= 0) & (touching | (phi_s_prev >= real - 1e-9))
        refs = coord.step(touching)
        phi_s_prev, M_s_prev = refs.phi_s, refs.M_s
    trace = coord.finish()

    j, name = 0, net.joints[0]
    k = trace.k
    fig, (a, b, c) = plt.subplots(3, 1, sharex=True, figsize=(7.5, 7.5))
    a.plot(k, np.degrees(phi_r[:, j]), "-.", color="0.4", label=r"$\varphi_r$ (planned)")
    a.plot(k, np.degrees(trace.phi_s[:, j]), "-", color="C0", label=r"$\varphi_s$ (modified)")
    a.set_ylabel("joint angle [deg]")
    b.plot(k, M_r[:, j] * 1e3, "-.", color="0.4", label=r"$M_r$ (planned)")
    b.plot(k, trace.M_s[:, j] * 1e3, "-", color="C3", label=r"$M_s$ (modified)")
    b.set_ylabel("joint torque [mNm]")
    c.step(k, trace.contact[:, j].astype(int), where="post", color="k", label=f"C ({name})")
    c.step(k, trace.phases[:, j], where="post", color="C2", alpha=0.7, label="phase")
    c.set_ylabel("contact / phase")
    c.set_xlabel("sample k")
    c.set_yticks(range(6))
    marks = {
        r"$k_{RC}$": trace.marker("k_RC", name),
        r"$k_{PC}$": trace.marker("k_PC", name),
        r"$k_{SP3}$": trace.markers["k_SP3"],
        r"$k_{PDE}$": trace.marker("k_PDE", name),
        r"$k_{EQ}$": trace.marker("k_EQ", name),
        r"$k_{SP5}$": trace.markers["k_SP5"],
    }
    for n, (label, kk) in enumerate(marks.items()):
        if kk is None:
            continue
        for ax in (a, b, c):
            ax.axvline(kk, color="0.7", lw=0.8, ls=":")
        a.annotate(
            label,
            (kk, a.get_ylim()[1]),
            xytext=(2, -12 - 11 * (n % 2)),
            textcoords="offset points",
            fontsize=9,
        )
    for ax in (a, b, c):
        ax.legend(loc="center right", fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(f"Fig. 3 reproduced: joint '{name}' (early contact), phases {list(trace.phases_reached())}")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="Reproduce the paper's Fig. 3 as a PNG.")
    parser.add_argument("out", nargs="?", default=str(ROOT / "examples" / "fig3.png"), metavar="OUT.png")
    path = Path(parser.parse_args().out)
    print(main(path))
