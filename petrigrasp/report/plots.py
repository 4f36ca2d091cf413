"""Figures of runs and sweeps (matplotlib, Agg backend), written as PNG (120 dpi unless told), SVG or PDF
by the file's extension.

- ``plot_run``: the paper's Fig. 3 for every joint of a run: (a) planned, modified and actual angle,
  (b) planned, modified, true and estimated torque, (c) contact detected and true, (d) the grasp phase on
  its own step axis, named by the run's phase places (any number of phases, as a variant defines them),
  (e) the valve; the markers k_PC, k_RC, k_SP3, k_PDE, k_EQ (and k_SP5) as vertical lines, labelled above
  the first panel on staggered levels so that no two labels overlap; a "phase 3 not reached" report as a
  line with its sample and reason; the shared pump once, below all joints. A multi-link hand has a block
  of rows per finger, headed by its name. Legends sit outside the data, right of each row. The torque
  estimate is not drawn where the joint rests on its open stop: there the stop's reaction reads as a
  negative contact torque that no contact exerts. The title names scenario, variant, net file and rules.
- ``plot_sweep``: a sweep's runs, one panel per coordination variant: over two keys the categorical map
  (minimal aim crossed with the physical verdict, failed runs their own class, false alarms and passes
  through phase 4 marked), over one key the shares of runs, over more a row of maps per value of the
  further keys; optionally a diff of two variants point by point. ``plot_robustness`` is the same under
  the map's own title.
- ``plot_scene``: the paper's Fig. 5, the hand and the object at the start and at the grasp.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from petrigrasp.grasp.metrics import series
from petrigrasp.grasp.trace import PHASE3_NOT_REACHED
from petrigrasp.report.simulation import phases_text, verdict_text

# Fig. 3's markers, in the order they usually occur; those the run's rules define are drawn
MARKERS = ("k_PC", "k_RC", "k_SP3", "k_PDE", "k_EQ", "k_SP5")
MARKER_COLORS = {"k_PC": "C2", "k_RC": "C3", "k_SP3": "C4", "k_PDE": "C5", "k_EQ": "C6", "k_SP5": "C8"}
PANELS = ("angle [deg]", "torque [mNm]", "contact", "phase", "valve $u_V$")
OPEN_STOP_MARGIN_RAD = math.radians(0.5)  # within this of the starting (open) angle a joint is on its stop


PLOT_FORMATS = ("png", "svg", "pdf")  # raster for screens, vector for papers
DEFAULT_DPI = 120
FEEDBACK_COLOR = "#b2182b"
LABEL_PT = 7.0  # marker label font size; a stagger level is this plus a gap


def _pyplot() -> Any:
    try:
        import matplotlib
    except ImportError:
        from petrigrasp.errors import InputError

        raise InputError("plots need matplotlib (pip install 'petrigrasp[plot]')") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _layout(
    joints: Sequence[str], fingers: dict[str, tuple[str, ...]]
) -> list[tuple[str | None, list[str | None]]]:
    """Joint blocks with their finger's name: one unnamed row of columns when every finger has one
    joint, else one row per finger."""
    groups = [(f, list(js)) for f, js in fingers.items() if set(js) <= set(joints)] if fingers else []
    if not groups or sum(len(g) for _, g in groups) != len(joints) or all(len(g) == 1 for _, g in groups):
        return [(None, list(joints))]
    width = max(len(g) for _, g in groups)
    return [(f, [*g, *([None] * (width - len(g)))]) for f, g in groups]


def _marker_times(tr: Any, joint: str, t: np.ndarray) -> dict[str, float]:
    """The markers of ``joint`` that the run defined, as times (sample k is read at t[k - 1])."""
    out = {}
    for name in MARKERS:
        if name not in tr.markers:
            continue
        v = tr.markers[name]
        if isinstance(v, tuple):
            if joint not in tr.participating:
                continue
            v = tr.marker(name, joint)
        if v is not None and 1 <= v <= t.size:
            out[name] = float(t[v - 1])
    return out


def phase_names(trace: Any) -> dict[int, str]:
    """Phase number -> the phase place families the run's records show for it ("1 approach"; a number
    two families share, as a variant's 'abandon = 1', names both), in number order."""
    seen: dict[int, list[str]] = {}
    for rec in trace.records:
        for number, place in zip(rec.phases, rec.phase_places, strict=False):
            names = seen.setdefault(int(number), [])
            if place not in names:
                names.append(place)
    return {n: " / ".join(seen[n]) for n in sorted(seen)}


def shown_path(path: str | Path) -> str:
    """A file as a title shows it: relative to the working directory when inside it (the form it is
    usually given in), else as it is."""
    p = Path(path)
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve())) if p.is_absolute() else str(p)
    except ValueError:
        return str(p)


def _feedback(trace: Any) -> list[Any]:
    """The run's "phase 3 not reached" events (the paper's feedback to the superior level)."""
    return [e for e in trace.events if e.kind == PHASE3_NOT_REACHED]


def plot_run(result: Any, path: str | Path, dpi: int = DEFAULT_DPI) -> Path:
    """Fig. 3 of the paper for every joint of ``result`` (a ``RunResult``), written to ``path`` (PNG, SVG
    or PDF by its extension)."""
    return _save(figure_run(result), path, dpi)


def _save(fig: Any, path: str | Path, dpi: int) -> Path:
    """Write ``fig`` whole or not at all (``io.output.write_files``), in the format of the extension."""
    from petrigrasp.io.output import write_files

    write_files([(path, rendered(fig, path, dpi))])
    return Path(path)


def rendered(fig: Any, path: str | Path, dpi: int = DEFAULT_DPI) -> bytes:
    """``fig`` as the bytes of the file ``path`` names by its extension, and the figure closed. Rendering
    into memory first lets the file be written by a plain write, whose every failure (a full disk
    included) is an error, and lets a command write all its outputs or none."""
    import io

    import matplotlib.pyplot as plt

    fmt = check_plot_path(path)
    buf = io.BytesIO()
    try:
        fig.savefig(buf, dpi=dpi, format=fmt)
    finally:
        plt.close(fig)
    return buf.getvalue()


def check_plot_path(path: str | Path) -> str:
    """The format a plot's file name names by its extension (``PLOT_FORMATS``); ``InputError`` for any
    other (checked before a run, not after)."""
    from petrigrasp.errors import InputError

    _pyplot()
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in PLOT_FORMATS:
        known = ", ".join(f".{f}" for f in PLOT_FORMATS)
        got = f"extension '.{fmt}'" if fmt else "no extension"
        raise InputError(
            f"{path}: a plot's file name has {got}; its extension names the format, one of {known}"
        )
    return fmt


def figure_run(result: Any) -> Any:
    """The figure of ``plot_run`` (a matplotlib Figure; the caller closes it).

    The phase axis is the run's own: its numbers and the phase place families the records name, so a
    variant's extra phases are drawn. A "phase 3 not reached" report is a vertical line in every panel,
    its sample and reason in the pump row's legend. Joints of a multi-link finger form one block of rows
    headed by the finger's name."""
    plt = _pyplot()
    tr = result.trace
    s = series(tr, result.coordination)
    joints = list(tr.joints)
    part = list(tr.participating)
    blocks = _layout(joints, dict(getattr(result, "fingers", {}) or {}))
    named = blocks[0][0] is not None
    ncols = len(blocks[0][1])
    names = phase_names(tr)
    lo, hi = min([1, *names]), max([5, *names])
    phase_ticks = list(range(lo, hi + 1))
    phase_h = max(1.0, 0.19 * len(phase_ticks))
    panel_h = [1.6, 1.6, 0.8, phase_h, 0.7]
    header_h = 0.3 if named else 0.0
    # one grid for all blocks keeps the columns (and the pump) aligned; a finger's name heads its block
    heights = ([header_h] if named else []) + panel_h
    heights = heights * len(blocks) + [1.0]
    per_block = len(PANELS) + named
    fig = plt.figure(figsize=(4.6 * ncols + 2.4, sum(heights) * 1.05 + 1.2), layout="constrained")
    grid = fig.add_gridspec(len(heights), ncols, height_ratios=heights)
    t = s.t_s
    span = float(t[-1] - t[0])
    events = _feedback(tr)
    first = None
    axes_of: dict[str, list[Any]] = {}
    labelled: list[list[tuple[Any, list[tuple[float, str, str]]]]] = []
    for b, (finger, block) in enumerate(blocks):
        top_row = b * per_block + named
        if finger is not None:
            head = fig.add_subplot(grid[b * per_block, :])
            head.set_xticks([])
            head.set_yticks([])
            for side in ("top", "left", "right"):
                head.spines[side].set_visible(False)
            head.patch.set_visible(False)
            head.text(
                0.0,
                0.15,
                finger,
                transform=head.transAxes,
                fontsize=12,
                fontweight="bold",
                ha="left",
                va="bottom",
            )
        labelled.append([])
        for c, joint in enumerate(block):
            if joint is None:
                continue
            col = joints.index(joint)
            axs = [fig.add_subplot(grid[top_row + i, c], sharex=first) for i in range(len(PANELS))]
            first = first or axs[0]
            axes_of[joint] = axs
            a, m, d, ph, v = axs
            a.plot(t, np.degrees(s.phi_r[:, col]), "-.", color="0.45", label=r"$\varphi_r$ planned")
            a.plot(t, np.degrees(s.phi_s[:, col]), "-", color="C0", label=r"$\varphi_s$ modified")
            a.plot(t, np.degrees(s.phi[:, col]), "-", color="C1", lw=1, label=r"$\varphi$ actual")
            a.set_title(joint, fontsize=10)
            m.plot(t, s.M_r[:, col] * 1e3, "-.", color="0.45", label="$M_r$ planned")
            m.plot(t, s.M_s[:, col] * 1e3, "-", color="C3", label="$M_s$ modified")
            m.plot(t, s.M[:, col] * 1e3, "-", color="C1", lw=1, label="$M$ true")
            on_stop = s.phi[:, col] <= s.phi[0, col] + OPEN_STOP_MARGIN_RAD
            m.plot(
                t,
                np.where(on_stop, np.nan, s.M_est[:, col] * 1e3),
                ":",
                color="C2",
                lw=1.2,
                label=r"$\hat M_z$ estimate (off the open stop)",
            )
            d.step(
                t,
                s.contact_true[:, col].astype(float),
                where="post",
                color="0.6",
                lw=2.5,
                label="contact (true)",
            )
            d.step(t, s.contact[:, col].astype(float), where="post", color="k", lw=1, label="$C$ detected")
            d.set_ylim(-0.15, 1.25)
            d.set_yticks([0, 1])
            if joint in part:
                ph.step(t, s.phases[:, part.index(joint)], where="post", color="C2", label="phase")
            ph.set_ylim(lo - 0.5, hi + 0.5)
            # the names in the first column, the numbers beside them: every column has the same phases
            ph.set_yticks(
                phase_ticks, [f"{n} {names[n]}" if c == 0 and n in names else str(n) for n in phase_ticks]
            )
            v.step(t, s.valve[:, col], where="post", color="C4", lw=1, label="$u_V$")
            v.set_ylim(-0.1, 1.1)
            for ax, label in zip(axs, PANELS, strict=True):
                ax.grid(alpha=0.3)
                if c == 0:
                    ax.set_ylabel(label, fontsize=9)
                ax.tick_params(labelbottom=False, labelsize=8)
            ph.tick_params(axis="y", labelsize=7)
            if b == len(blocks) - 1 and c > 0:  # the pump row holds the first column's time axis only
                v.tick_params(labelbottom=True)
                v.set_xlabel("t [s]")
            times = _marker_times(tr, joint, t)
            items = _draw_markers(axs, times, span)
            for e in events:
                x = float(t[min(e.k, t.size) - 1])
                for ax in axs:
                    ax.axvline(x, color=FEEDBACK_COLOR, lw=1.4, gid="event:phase3_not_reached")
                items.append((x, f"phase 3 not reached (k={e.k})", FEEDBACK_COLOR))
            labelled[-1].append((a, items))
    pump = fig.add_subplot(grid[-1, 0], sharex=first)
    pump.step(t, s.pump, where="post", color="C5", lw=1, label="$u_P$ (one pump for all joints)")
    pump.axhline(0.0, color="0.5", lw=0.6)
    for e in events:
        pump.axvline(
            float(t[min(e.k, t.size) - 1]),
            color=FEEDBACK_COLOR,
            lw=1.4,
            gid="event:phase3_not_reached",
            label=f"'phase 3 not reached' at k = {e.k}: {e.message}",
        )
    pump.set_ylim(-1.1, 1.1)
    pump.set_ylabel("pump $u_P$", fontsize=9)
    pump.set_xlabel("t [s]")
    pump.grid(alpha=0.3)
    pump.tick_params(labelsize=8)
    # one legend per row, right of the last column (outside every data area), of the curves any joint
    # of the row draws: a joint the net does not coordinate has no phase curve
    for _, block in blocks:
        present = [j for j in block if j is not None]
        for i, ax in enumerate(axes_of[present[-1]]):
            seen: dict[str, Any] = {}
            for j in present:
                for h, lab in zip(*_row_handles(axes_of[j][i]), strict=True):
                    seen.setdefault(lab, h)
            ax.legend(
                list(seen.values()),
                list(seen),
                loc="upper left",
                bbox_to_anchor=(1.02, 1.0),
                fontsize=7,
                borderaxespad=0.0,
                frameon=False,
            )
    if ncols > 1:  # the pump's legend in the empty cells beside it
        spare = fig.add_subplot(grid[-1, 1:])
        spare.axis("off")
        spare.legend(*pump.get_legend_handles_labels(), loc="upper left", fontsize=7, frameon=False)
    else:
        pump.legend(
            loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, borderaxespad=0.0, frameon=False
        )
    m_ = result.metrics
    row = result.to_dict()
    variant = getattr(result, "variant_name", "on" if result.coordination else "off")
    net_file = shown_path(getattr(result, "net_file", "") or result.net)
    fig.suptitle(
        f"{result.scenario.stem}: variant {variant} (net {net_file}, rules {result.rules})\n"
        f"phases {phases_text(m_.phases)}, Q_e {m_.Q_e:.2f}, n_uP {m_.n_uP}, n_uV {m_.n_uV:g}, "
        f"dx/dy {m_.dx_cm:.3f}/{m_.dy_cm:.3f} cm; {verdict_text(row)}",
        fontsize=11,
    )
    _stagger_labels(fig, labelled)
    return fig


def _draw_markers(axs: Sequence[Any], times: dict[str, float], span: float) -> list[tuple[float, str, str]]:
    """Vertical lines in every panel of a joint, and their labels for ``_stagger_labels``: markers at
    the same sample share a label ('k_RC = k_SP3') so that one label names one line."""
    for name, x in times.items():
        for i, ax in enumerate(axs):
            ax.axvline(
                x,
                color=MARKER_COLORS[name],
                lw=0.9,
                ls="--",
                alpha=0.8,
                gid=f"marker:{name}",
                label=_tex(name) if i == 0 else None,
            )
    items: list[tuple[float, str, str]] = []
    for name, x in sorted(times.items(), key=lambda kv: kv[1]):
        if items and abs(items[-1][0] - x) < 1e-9 * max(span, 1.0):
            prev = items[-1]
            items[-1] = (prev[0], f"{prev[1]} = {_tex(name)}", prev[2])
        else:
            items.append((x, _tex(name), MARKER_COLORS[name]))
    return items


def _stagger_labels(fig: Any, rows: Sequence[Sequence[tuple[Any, Sequence[tuple[float, str, str]]]]]) -> None:
    """Each label above its line, on the lowest level where it clears the labels left of it; the titles
    of a row of joints move up together over the levels the row uses. The widths are measured after a
    layout pass, since they are in pixels and the time axis' scale is known only then."""
    if not any(items for row in rows for _, items in row):
        return
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    step_pt = LABEL_PT + 3.0
    gap_px = 3.0
    for row in rows:
        levels = 0
        for ax, items in row:
            ends: list[float] = []  # right edge (px) of the last label on each level
            for x, text, color in sorted(items):
                ann = ax.annotate(
                    text,
                    xy=(x, 1.0),
                    xycoords=("data", "axes fraction"),
                    xytext=(0, 2),
                    textcoords="offset points",
                    ha="center",
                    va="bottom",
                    fontsize=LABEL_PT,
                    color=color,
                    annotation_clip=False,
                    gid="marker-label",
                )
                ann.set_in_layout(False)  # the title's pad makes room for the labels
                box = ann.get_window_extent(renderer)
                level = next((i for i, end in enumerate(ends) if box.x0 > end + gap_px), len(ends))
                if level == len(ends):
                    ends.append(box.x1)
                else:
                    ends[level] = box.x1
                ann.xyann = (0, 2 + level * step_pt)
            levels = max(levels, len(ends))
        for ax, _ in row:
            ax.set_title(ax.get_title(), fontsize=10, pad=4 + levels * step_pt)


def _tex(name: str) -> str:
    """k_PC -> $k_{PC}$"""
    head, _, sub = name.partition("_")
    return f"${head}_{{{sub}}}$" if sub else name


def _row_handles(ax: Any) -> tuple[list[Any], list[str]]:
    """The panel's own curves, without the marker lines (they are labelled above the first panel)."""
    handles, labels = ax.get_legend_handles_labels()
    keep = [
        (h, lab)
        for h, lab in zip(handles, labels, strict=True)
        if not str(getattr(h, "get_gid", lambda: "")() or "").startswith("marker:")
    ]
    return [h for h, _ in keep], [lab for _, lab in keep]


# -- the sweep's robustness map ---------------------------------------------------------------------
CATEGORIES = (
    "aim reached, grasped",
    "aim reached, not grasped",
    "aim not reached, grasped",
    "aim not reached, not grasped",
    "run failed",
)
CATEGORY_COLORS = ("#1a9850", "#a6d96a", "#fdae61", "#d73027", "#bdbdbd")


def category(row: dict[str, Any]) -> int:
    """The map's cell class of one run (an index into ``CATEGORIES``; larger is worse)."""
    if row.get("error"):
        return 4
    return (0 if row["complete"] else 2) + (0 if row["grasped"] else 1)


DIFF_COLORS = ("#2166ac", "#92c5de", "#de77ae", "#4d4d4d", "#bdbdbd")  # apart from the map's colours
MAX_FACETS = 48  # beyond this a facet's map is too small to read; sweep fewer values of the third key
RATES: tuple[tuple[str, str, dict[str, Any]], ...] = (  # (row key, label, style): the one-key shares
    ("complete", "minimal aim reached", dict(ls="-", lw=4.0, alpha=0.45, marker="o", ms=7)),
    ("grasped", "physically grasped", dict(ls="--", lw=2.0, marker="s", ms=4)),
    ("false_alarm", "false alarm", dict(ls=":", lw=1.6, marker="x", ms=6, mew=1.5)),
)


def variant_of(row: dict[str, Any]) -> str:
    """The row's variant; a row written before variants existed is named by its mode."""
    v = row.get("variant")
    if v:
        return str(v)
    return f"coordination {'on' if row.get('coordination') else 'off'}"


def diff_categories(a: str, b: str) -> tuple[str, ...]:
    """The diff panel's cell classes (index order of ``diff_category``)."""
    return ("aim by both", f"only {a}", f"only {b}", "neither", "run failed")


def diff_category(ra: dict[str, Any], rb: dict[str, Any]) -> int:
    """Which of A and B reached the minimal aim at one point (4: either run failed)."""
    if ra.get("error") or rb.get("error"):
        return 4
    return {(True, True): 0, (True, False): 1, (False, True): 2, (False, False): 3}[
        (bool(ra["complete"]), bool(rb["complete"]))
    ]


def plot_robustness(
    rows: Iterable[dict[str, Any]], keys: Sequence[str], path: str | Path, dpi: int = DEFAULT_DPI
) -> Path:
    """The sweep's map (``figure_robustness``) written to ``path``."""
    return _save(figure_robustness(rows, keys), path, dpi)


def figure_robustness(rows: Iterable[dict[str, Any]], keys: Sequence[str]) -> Any:
    """``figure_sweep`` under the map's own title."""
    return figure_sweep(rows, keys, title="minimal aim [1 3 5] and physical verdict")


def plot_sweep(
    rows: Iterable[dict[str, Any]],
    keys: Sequence[str],
    path: str | Path,
    *,
    title: str,
    diff: tuple[str, str] | None = None,
    dpi: int = DEFAULT_DPI,
) -> Path:
    """The sweep's figure (``figure_sweep``) written to ``path`` (PNG, SVG or PDF by its extension)."""
    return _save(figure_sweep(rows, keys, title=title, diff=diff), path, dpi)


def figure_sweep(
    rows: Iterable[dict[str, Any]], keys: Sequence[str], *, title: str, diff: tuple[str, str] | None = None
) -> Any:
    """A sweep's runs, one panel per variant in the order the rows first name it, titled with its
    name and net file; ``diff=(A, B)`` adds a panel comparing A and B point by point.

    Two varied keys: the categorical map over them, colour the minimal aim [1 3 5] reached or not
    crossed with the physical verdict (a failed run its own class); marks: x a false alarm ("phase 3
    not reached" reported by a run whose object was grasped), a dot a run through phase 4.
    One key: the shares of runs reaching the minimal aim, grasped and false alarms over the key's
    values, a line style per share, a panel per variant on a shared axis: three shares of several
    variants in one panel would need colour and style at once, while panels side by side compare
    the variants at each value. Three or more keys: a row of panels (a facet) per combination of the
    further keys' values, each a two-key map; more than ``MAX_FACETS`` facets are refused.
    The diff panel's classes: the minimal aim reached by both, only by A, only by B, by neither (a
    failed run of either: run failed); a triangle where A moved the object less than B."""
    from petrigrasp.errors import InputError

    plt = _pyplot()
    rows = list(rows)
    keys = list(keys)
    if not keys:
        raise InputError("a sweep's figure needs at least one varied key")
    if not rows:
        raise InputError("a sweep's figure needs at least one run")
    for r in rows:
        missing = [k for k in keys if k not in r.get("vary", {})]
        if missing:
            raise InputError(
                f"a sweep row has no value for the varied key '{missing[0]}' "
                f"(its keys: {', '.join(sorted(r.get('vary', {}))) or 'none'})"
            )
    variants: list[str] = []
    for r in rows:
        if variant_of(r) not in variants:
            variants.append(variant_of(r))
    if diff is not None:
        unknown = [v for v in diff if v not in variants]
        what = f"unknown variant {unknown[0]!r}" if unknown else "expected two variants"
        if unknown or len(diff) != 2:
            raise InputError(f"diff: {what}; the sweep's variants are {', '.join(variants)}")
    kx = keys[0]
    ky = keys[1] if len(keys) > 1 else None
    further = keys[2:]
    facets = sorted({tuple(float(r["vary"][k]) for k in further) for r in rows})
    if len(facets) > MAX_FACETS:
        raise InputError(
            f"the sweep has {len(facets)} combinations of {', '.join(further)} (one facet "
            f"each), more than {MAX_FACETS}; vary fewer values of these keys, or name them "
            "first or second"
        )
    xs = sorted({float(r["vary"][kx]) for r in rows})
    ys = sorted({float(r["vary"][ky]) for r in rows}) if ky else [0.0]
    ncols = len(variants) + (diff is not None)
    if ky is None:
        w, h = max(3.2, 0.35 * len(xs) + 1.6), 2.6
    else:
        w, h = max(2.4, 0.42 * len(xs) + 1.3), 0.42 * len(ys) + 1.3
    fig, axes = plt.subplots(
        len(facets),
        ncols,
        figsize=(w * ncols + 0.5, h * len(facets) + 1.6),
        squeeze=False,
        layout="constrained",
    )
    for f in range(len(facets)):  # the variants share their y axis; the diff strip of one key has its own
        for c in range(1, ncols):
            if ky is not None or c < len(variants):
                axes[f][c].sharey(axes[f][0])
                axes[f][c].tick_params(labelleft=False)
    nets = {v: next((str(r.get("net_file") or "") for r in rows if variant_of(r) == v), "") for v in variants}
    for f, facet in enumerate(facets):
        sel = [r for r in rows if tuple(float(r["vary"][k]) for k in further) == facet]
        facet_text = ", ".join(f"{k} = {v:g}" for k, v in zip(further, facet, strict=True))
        for c, v in enumerate(variants):
            ax = axes[f][c]
            mine = [r for r in sel if variant_of(r) == v]
            if ky is None:
                _draw_rates(ax, mine, kx, xs)
            else:
                _draw_map(ax, mine, kx, ky, xs, ys)
            head = f"{v}\n{shown_path(nets[v])}" if nets[v] else v
            ax.set_title(head if f == 0 else "", fontsize=9)
        if diff is not None:
            ax = axes[f][-1]
            _draw_diff(ax, sel, diff, keys[:2], xs, ys)
            ax.set_title(f"{diff[0]} vs {diff[1]}" if f == 0 else "", fontsize=9)
        if facet_text:
            lead = axes[f][0]
            lead.set_ylabel(f"{facet_text}\n{ky}", fontsize=9)
        elif ky is None:
            axes[f][0].set_ylabel("share of runs")
        else:
            axes[f][0].set_ylabel(ky)
    handles = _sweep_handles(ky is None, any(r.get("error") for r in rows))
    # the diff's legend apart from the map's, titled, so that its classes are not read as the map's
    fig.legend(
        handles=handles,
        loc="outside lower left" if diff else "outside lower center",
        ncol=4,
        fontsize=8,
        frameon=False,
    )
    if diff is not None:
        fig.legend(
            handles=_diff_handles(diff),
            loc="outside lower right",
            ncol=2,
            fontsize=8,
            frameon=False,
            title=f"{diff[0]} vs {diff[1]}",
            title_fontsize=8,
        )
    fig.suptitle(title, fontsize=11)
    return fig


def _draw_map(
    ax: Any, rows: Sequence[dict[str, Any]], kx: str, ky: str, xs: list[float], ys: list[float]
) -> None:
    """One variant's categorical map; a cell that several runs share shows the worst class."""
    cls = np.full((len(ys), len(xs)), -1)
    alarm = np.zeros((len(ys), len(xs)), dtype=bool)
    phase4 = np.zeros_like(alarm)
    for r in rows:
        i, j = ys.index(float(r["vary"][ky])), xs.index(float(r["vary"][kx]))
        cls[i, j] = max(cls[i, j], category(r))
        if not r.get("error"):
            alarm[i, j] |= bool(r["false_alarm"])
            phase4[i, j] |= 4 in r["phases"]
    _mesh(ax, cls, CATEGORY_COLORS, xs, ys, kx, True)
    gy, gx = np.nonzero(phase4)
    ax.plot(np.array(xs)[gx], np.array(ys)[gy], "o", ms=3, color="k", ls="none")
    gy, gx = np.nonzero(alarm)
    ax.plot(np.array(xs)[gx], np.array(ys)[gy], "x", ms=7, mew=1.6, color="k", ls="none")


def _mesh(
    ax: Any, cls: np.ndarray, colors: Sequence[str], xs: list[float], ys: list[float], kx: str, y_ticks: bool
) -> None:
    from matplotlib.colors import BoundaryNorm, ListedColormap

    cmap = ListedColormap(list(colors))
    norm = BoundaryNorm(np.arange(len(colors) + 1) - 0.5, cmap.N)
    ax.pcolormesh(
        _edges(xs),
        _edges(ys),
        np.ma.masked_less(cls, 0),
        cmap=cmap,
        norm=norm,
        edgecolors="white",
        linewidth=0.5,
    )
    ax.set_xticks(xs, [f"{x:g}" for x in xs], rotation=90 if len(xs) > 8 else 0, fontsize=8)
    if y_ticks:
        ax.set_yticks(ys, [f"{y:g}" for y in ys], fontsize=8)
    else:  # a strip over one key has no y axis
        ax.set_yticks([])
    ax.set_xlabel(kx)
    ax.set_aspect("auto")


def _draw_rates(ax: Any, rows: Sequence[dict[str, Any]], kx: str, xs: list[float]) -> None:
    """Shares of a variant's runs over one key; a failed run counts in the denominator, and as its own
    share when there is one."""
    at = {x: [r for r in rows if float(r["vary"][kx]) == x] for x in xs}
    shown = [x for x in xs if at[x]]
    for key, label, style in RATES:
        share = [sum(1 for r in at[x] if not r.get("error") and r[key]) / len(at[x]) for x in shown]
        ax.plot(shown, share, color="k", label=label, gid=f"rate:{key}", **style)
    failed = [sum(1 for r in at[x] if r.get("error")) / len(at[x]) for x in shown]
    if any(failed):
        ax.plot(
            shown,
            failed,
            ls="none",
            marker="s",
            ms=6,
            color=CATEGORY_COLORS[4],
            label="run failed",
            gid="rate:error",
        )
    ax.set_ylim(-0.06, 1.06)
    ax.set_xticks(xs, [f"{x:g}" for x in xs], rotation=90 if len(xs) > 8 else 0, fontsize=8)
    ax.tick_params(labelsize=8)
    ax.set_xlabel(kx)
    ax.grid(alpha=0.3)


def _draw_diff(
    ax: Any,
    rows: Sequence[dict[str, Any]],
    diff: tuple[str, str],
    keys: Sequence[str],
    xs: list[float],
    ys: list[float],
) -> None:
    """A and B point by point over the first two keys (a strip with one key); a point either lacks is
    blank."""
    kx = keys[0]
    ky = keys[1] if len(keys) > 1 else None

    def point(r: dict[str, Any]) -> tuple[int, int]:
        return (ys.index(float(r["vary"][ky])) if ky else 0, xs.index(float(r["vary"][kx])))

    of = {v: {point(r): r for r in rows if variant_of(r) == v} for v in diff}
    cls = np.full((len(ys), len(xs)), -1)
    less = np.zeros((len(ys), len(xs)), dtype=bool)
    for p in of[diff[0]].keys() & of[diff[1]].keys():
        ra, rb = of[diff[0]][p], of[diff[1]][p]
        cls[p] = diff_category(ra, rb)
        less[p] = cls[p] != 4 and float(ra["moved_cm"]) < float(rb["moved_cm"])
    _mesh(ax, cls, DIFF_COLORS, xs, ys, kx, ky is not None)
    gy, gx = np.nonzero(less)
    ax.plot(
        np.array(xs)[gx], np.array(ys)[gy], "v", ms=6, mfc="white", mec="k", ls="none", gid="diff:less-moved"
    )  # white with a black edge: visible on the dark classes too


def _sweep_handles(rates: bool, failed: bool) -> list[Any]:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Any]
    if rates:
        handles = [Line2D([], [], color="k", label=label, **style) for _, label, style in RATES]
        if failed:
            handles.append(
                Line2D([], [], ls="none", marker="s", ms=6, color=CATEGORY_COLORS[4], label="run failed")
            )
    else:
        handles = [Patch(color=c, label=lab) for c, lab in zip(CATEGORY_COLORS, CATEGORIES, strict=True)]
        handles += [
            Line2D([], [], marker="x", color="k", ls="none", mew=1.6, label="false alarm"),
            Line2D([], [], marker="o", color="k", ls="none", ms=3, label="through phase 4"),
        ]
    return handles


def _diff_handles(diff: tuple[str, str]) -> list[Any]:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Any] = [
        Patch(color=c, label=lab) for c, lab in zip(DIFF_COLORS, diff_categories(*diff), strict=True)
    ]
    handles.append(
        Line2D(
            [],
            [],
            marker="v",
            mfc="white",
            mec="k",
            ls="none",
            ms=6,
            label=f"{diff[0]} moved the object less than {diff[1]}",
        )
    )
    return handles


def _edges(values: Sequence[float]) -> np.ndarray:
    """Cell edges around grid values (half-way between neighbours; +-0.5 for a single value)."""
    v = np.asarray(values, dtype=float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


# -- the paper's Fig. 5: hand and object ------------------------------------------------------------
def scene_instants(result: Any) -> tuple[int, int, str]:
    """The two samples (indices into the trace) of Fig. 5 and why the second: the first sample, and the
    sample of the largest summed contact force, or the middle of the planned hold (between the last
    planned contact k_PC and the first k_PDE) when nothing ever pressed on the object."""
    s = series(result.trace, result.coordination)
    total = s.force.sum(axis=1)
    if total.size and float(total.max()) > 0.0:
        k = int(np.argmax(total))
        return 0, k, f"largest summed contact force, {float(total[k]):.2f} N"
    plan = result.plan
    mid = (int(np.max(plan.k_PC)) + int(np.min(plan.k_PDE))) // 2 - 1
    return 0, int(np.clip(mid, 0, len(result.trace) - 1)), "middle of the planned hold, no contact"


def plot_scene(result: Any, path: str | Path, dpi: int = DEFAULT_DPI) -> Path:
    """The paper's Fig. 5 (``figure_scene``) written to ``path`` (PNG, SVG or PDF by its extension)."""
    return _save(figure_scene(result), path, dpi)


def figure_scene(result: Any) -> Any:
    """The hand and the object at the start and at the grasp (``scene_instants``), side by side: the
    fingers as links from the palm, the object where it is (filled), where it started (dotted) and
    where the plan expected it (dashed); each panel names its time and the joints in contact."""
    from petrigrasp.grasp.scene import finger_polylines

    plt = _pyplot()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch

    s = series(result.trace, result.coordination)
    sc = result.scenario
    start, grasp, why = scene_instants(result)
    r_cm = sc.object.radius_cm
    planned = sc.planned_object
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 5.4), layout="constrained", sharex=True, sharey=True)
    pts: list[np.ndarray] = []
    fingers = dict(getattr(result, "fingers", {}) or {}) or {j: (j,) for j in result.trace.joints}
    colors = [f"C{i}" for i in (0, 2, 4, 6, 8, 9, 5, 7)]
    for ax, k, head in zip(axes, (start, grasp), ("start", f"grasp ({why})"), strict=True):
        polys = finger_polylines(sc, s.phi[k])
        for i, poly in enumerate(polys):
            p = poly * 100
            pts.append(p)
            color = colors[i % len(colors)]
            ax.plot(
                p[:, 0], p[:, 1], "-", color=color, lw=7, alpha=0.45, solid_capstyle="round", gid="finger"
            )
            ax.plot(p[:, 0], p[:, 1], "o-", color=color, lw=1, ms=3)
        cx, cy = s.object_xy_m[k] * 100
        x0, y0 = s.object_xy_m[0] * 100
        ax.add_patch(Circle((cx, cy), r_cm, color="C1", alpha=0.55, gid="object"))
        ax.add_patch(Circle((x0, y0), r_cm, fill=False, ls=":", color="0.3", gid="object-start"))
        ax.add_patch(
            Circle(
                (planned.x_cm, planned.y_cm),
                planned.radius_cm,
                fill=False,
                ls="--",
                color="0.55",
                gid="object-planned",
            )
        )
        pts.append(
            np.array(
                [
                    [cx - r_cm, cy - r_cm],
                    [cx + r_cm, cy + r_cm],
                    [planned.x_cm - planned.radius_cm, planned.y_cm + planned.radius_cm],
                ]
            )
        )
        ax.axhline(0.0, color="k", lw=2)
        touched = {j for j, c in zip(result.trace.joints, s.contact_true[k], strict=True) if c}
        touching = [f for f, js in fingers.items() if touched & set(js)]
        ax.set_title(
            f"{head}\nt = {s.t_s[k]:.2f} s (k = {k + 1}); fingers in contact: "
            f"{', '.join(touching) if touching else 'none'}",
            fontsize=9,
        )
        ax.set_xlabel("x [cm]")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0) - 0.8, allp.max(axis=0) + 0.8
    axes[0].set_xlim(lo[0], hi[0])
    axes[0].set_ylim(min(lo[1], -0.5), hi[1])
    axes[0].set_ylabel("y [cm] (palm at 0)")
    names = list(fingers) if len(fingers) == len(polys) else [f"finger {i + 1}" for i in range(len(polys))]
    handles: list[Any] = [
        Line2D([], [], color=colors[i % len(colors)], lw=5, alpha=0.6, label=name)
        for i, name in enumerate(names)
    ]
    handles += [
        Patch(color="C1", alpha=0.55, label=f"object (r = {r_cm:g} cm)"),
        Line2D([], [], ls=":", color="0.3", label="object at the start"),
        Line2D([], [], ls="--", color="0.55", label="object the plan expected"),
        Line2D([], [], color="k", lw=2, label="palm"),
    ]
    fig.legend(
        handles=handles, loc="outside lower center", ncol=min(len(handles), 5), fontsize=8, frameon=False
    )
    variant = getattr(result, "variant_name", "on" if result.coordination else "off")
    net_file = shown_path(getattr(result, "net_file", "") or result.net)
    fig.suptitle(f"{sc.stem}: variant {variant} (net {net_file}); hand and object", fontsize=11)
    return fig
