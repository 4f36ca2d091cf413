"""The figures, rendered with matplotlib's Agg backend and checked for structure, not pixels: Fig. 3 per
joint with the markers as labelled lines, the phase on its own axis, the pump once, legends outside the
data; the sweep's categorical map with its marks, titles that do not overlap, no blank margin."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from petrigrasp.grasp.runner import run
from petrigrasp.grasp.scenario import load_scenario
from petrigrasp.report.plots import CATEGORIES, figure_robustness, figure_run, plot_robustness

SCEN = Path(__file__).resolve().parents[2] / "scenarios"


def _extent(artist, fig):
    return artist.get_window_extent(fig.canvas.get_renderer())


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 - 0.5 and b.x0 < a.x1 - 0.5 and a.y0 < b.y1 - 0.5 and b.y0 < a.y1 - 0.5


def _labels(ax):
    return [t for t in ax.texts if t.get_gid() == "marker-label"]


def _labels_apart(fig) -> None:
    """No two marker labels of a panel overlap, nor a label the panel's title."""
    fig.canvas.draw()
    seen = 0
    for ax in fig.axes:
        boxes = [_extent(t, fig) for t in _labels(ax)]
        seen += len(boxes)
        for i, a in enumerate(boxes):
            assert not _overlap(a, _extent(ax.title, fig)), ax.get_title()
            for b in boxes[i + 1 :]:
                assert not _overlap(a, b), ax.get_title()
    assert seen


def _data_axes(fig):
    return [ax for ax in fig.axes if ax.axison and ax.lines + ax.collections]


def _legends_outside(fig) -> None:
    fig.canvas.draw()
    legends = [lg for ax in fig.axes if (lg := ax.get_legend()) is not None] + list(fig.legends)
    assert legends
    for lg in legends:
        box = _extent(lg, fig)
        for ax in _data_axes(fig):
            assert not _overlap(box, ax.get_window_extent()), (lg.get_texts()[0].get_text(), ax.get_ylabel())


@pytest.fixture(scope="module")
def run_6():
    return run(load_scenario(SCEN / "scenario-6.yaml"), True)


def test_fig3_of_a_coordinated_run(run_6) -> None:
    fig = figure_run(run_6)
    try:
        data = [ax for ax in fig.axes if ax.lines]
        assert len(data) == 2 * 5 + 1  # five panels per joint and the pump
        assert [ax.get_ylabel() for ax in data[:5]] == [
            "angle [deg]",
            "torque [mNm]",
            "contact",
            "phase",
            "valve $u_V$",
        ]
        titles = {ax.get_title() for ax in fig.axes if ax.get_title()}
        assert {"thumb", "forefinger"} <= titles
        per_joint: dict[int, set[str]] = {}
        for ax in fig.axes:
            for line in ax.lines:
                gid = line.get_gid() or ""
                if gid.startswith("marker:"):
                    per_joint.setdefault(id(ax), set()).add(gid[7:])
        tr = run_6.trace
        defined = {"k_PC", "k_RC", "k_SP3", "k_PDE", "k_EQ", "k_SP5"}
        assert all(tr.markers[m] is not None for m in defined - {"k_PC", "k_PDE", "k_RC", "k_EQ"})
        # every panel of both joints (5 each) carries every marker the run defined
        assert sorted(len(v) for v in per_joint.values()) == [6] * 10
        # the marker lines sit at the samples the trace records: k_RC of the forefinger (it touched first)
        k_rc = tr.marker("k_RC", "forefinger")
        fore = next(ax for ax in fig.axes if ax.get_title() == "forefinger")
        xs = [line.get_xdata()[0] for line in fore.lines if line.get_gid() == "marker:k_RC"]
        assert xs == [pytest.approx(tr.t_s[k_rc - 1])]
        # the marker names label their lines above the angle panel, no two boxes overlapping
        top_labels = " ".join(t.get_text() for t in _labels(fore))
        assert "$k_{RC}$" in top_labels
        assert "$k_{PDE}$" in top_labels
        _labels_apart(fig)
        # the phase has its own axis, 1..5, and shows the run's phases
        phase_axes = [ax for ax in fig.axes if ax.get_ylabel() == "phase"]
        assert len(phase_axes) == 1  # labelled in the first column only
        phase_lines = [ln for ax in fig.axes for ln in ax.lines if ln.get_label() == "phase"]
        assert len(phase_lines) == 2
        assert set(np.unique(phase_lines[0].get_ydata())) <= {1, 2, 3, 4, 5}
        assert list(phase_axes[0].get_yticks()) == [1, 2, 3, 4, 5]
        # the pump is drawn once
        assert sum(1 for ax in fig.axes for ln in ax.lines if ln.get_label().startswith("$u_P$")) == 1
        # no negative contact torque at the open stop: the estimate is blank while the joint rests there
        est = [ln for ax in fig.axes for ln in ax.lines if ln.get_label().startswith(r"$\hat M_z$")]
        assert len(est) == 2
        for ln in est:
            y = np.asarray(ln.get_ydata(), dtype=float)
            assert np.isnan(y[:5]).all()
            assert np.nanmin(y) > -5.0
        _legends_outside(fig)
    finally:
        plt.close(fig)


def _rows() -> list[dict]:
    """A 3 x 2 grid per mode covering every class and both marks."""
    rows = []
    cases = {  # (x, y): (complete, grasped, false_alarm, phases, error)
        (0.0, 1.0): (True, True, False, [1, 3, 5], None),
        (0.5, 1.0): (True, False, False, [1, 2, 3, 4, 5], None),
        (1.0, 1.0): (False, True, True, [1, 2, 3], None),
        (0.0, 2.0): (False, False, False, [1, 2], None),
        (0.5, 2.0): (False, False, False, [], "boom"),
        (1.0, 2.0): (True, True, True, [1, 2, 3, 4, 5], None),
    }
    for mode in (True, False):
        for (x, y), (complete, grasped, alarm, phases, error) in cases.items():
            rows.append(
                {
                    "vary": {"object.x_cm": x, "object.radius_cm": y},
                    "coordination": mode,
                    "complete": complete,
                    "grasped": grasped,
                    "false_alarm": alarm,
                    "phases": phases,
                    "error": error,
                }
            )
    return rows


def test_robustness_map_classes_and_marks(tmp_path: Path) -> None:
    keys = ["object.x_cm", "object.radius_cm"]
    fig = figure_robustness(_rows(), keys)
    try:
        axes = [ax for ax in fig.axes if ax.collections]
        assert [ax.get_title() for ax in axes] == ["coordination on", "coordination off"]
        expected = np.array([[0, 1, 2], [3, 4, 0]])  # rows: radius 1, 2; columns: x 0, 0.5, 1
        for ax in axes:
            mesh = ax.collections[0]
            assert np.array_equal(np.asarray(mesh.get_array()).reshape(2, 3), expected)
            assert ax.get_xlabel() == "object.x_cm"
            marks = {
                ln.get_marker(): sorted(zip(ln.get_xdata(), ln.get_ydata(), strict=True)) for ln in ax.lines
            }
            assert marks["x"] == [(1.0, 1.0), (1.0, 2.0)]  # false alarms
            assert marks["o"] == [(0.5, 1.0), (1.0, 2.0)]  # through phase 4
        assert axes[0].get_ylabel() == "object.radius_cm"
        labels = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
        assert labels[: len(CATEGORIES)] == list(CATEGORIES)
        assert "false alarm" in labels
        _legends_outside(fig)
        fig.canvas.draw()
        titles = [_extent(ax.title, fig) for ax in axes] + [_extent(fig._suptitle, fig)]
        for i, a in enumerate(titles):
            for b in titles[i + 1 :]:
                assert not _overlap(a, b)
    finally:
        plt.close(fig)
    # no blank margin: what is drawn spans the saved image
    path = plot_robustness(_rows(), keys, tmp_path / "map.png")
    img = plt.imread(path)
    ink = np.argwhere(img[:, :, :3].min(axis=2) < 0.95)
    h, w = img.shape[:2]
    (top, left), (bottom, right) = ink.min(axis=0), ink.max(axis=0)
    assert top < 0.05 * h
    assert bottom > 0.95 * h
    assert left < 0.05 * w
    assert right > 0.95 * w


def _variant(name: str, variant: str):
    from dataclasses import replace

    from petrigrasp.grasp.scenario import NetRef

    s = load_scenario(SCEN / f"{name}.yaml")
    net = SCEN.parent / "nets" / "variants" / f"{variant}.pn"
    return run(replace(s, coordination=NetRef(net), variant=variant), True)


@pytest.fixture(scope="module")
def run_majority():
    return _variant("scenario-5", "majority_timeout")


def _phase_axes(fig):
    return [ax for ax in fig.axes if any(ln.get_label() == "phase" for ln in ax.lines)]


def test_fig3_phase_axis_names_the_variants_phase_places(run_majority) -> None:
    text = (SCEN.parent / "nets" / "variants" / "majority_timeout.pn").read_text()
    assert "place approach[j in J] = 1, wait_contact[j in J]" in text  # the net's own place names
    fig = figure_run(run_majority)
    try:
        first = _phase_axes(fig)[0]
        labels = [t.get_text() for t in first.get_yticklabels()]
        assert labels == ["1 approach", "2 wait_contact", "3 grasp", "4 wait_release", "5 disengage"]
        title = fig._suptitle.get_text()
        assert "scenario-5" in title
        assert "majority_timeout" in title
        assert "nets/variants/majority_timeout.pn" in title
        _labels_apart(fig)
    finally:
        plt.close(fig)


def test_fig3_draws_a_phase_beyond_five(run_majority) -> None:
    """A variant's phase 6 gets its own tick, named by its place family, and the curve reaches it."""
    from dataclasses import replace

    tr = run_majority.trace
    k_sp3 = tr.markers["k_SP3"]
    recs = [
        replace(r, phases=(6, *r.phases[1:]), phase_places=("squeeze", *r.phase_places[1:]))
        if k_sp3 <= r.k < k_sp3 + 20
        else r
        for r in tr.records
    ]
    result = replace(run_majority, trace=replace(tr, records=tuple(recs)))
    fig = figure_run(result)
    try:
        ax = _phase_axes(fig)[0]
        assert list(ax.get_yticks()) == [1, 2, 3, 4, 5, 6]
        assert ax.get_yticklabels()[-1].get_text() == "6 squeeze"
        assert ax.get_ylim()[1] > 6
        line = next(ln for ln in ax.lines if ln.get_label() == "phase")
        assert np.count_nonzero(np.asarray(line.get_ydata()) == 6) == 20
    finally:
        plt.close(fig)


def test_fig3_marks_the_feedback_with_its_sample_and_reason() -> None:
    r = run(load_scenario(SCEN / "scenario-2.yaml"), True)
    (event,) = r.trace.events  # scenario 2 reports "phase 3 not reached" (Table III)
    fig = figure_run(r)
    try:
        lines = [ln for ax in fig.axes for ln in ax.lines if ln.get_gid() == "event:phase3_not_reached"]
        assert len(lines) == 2 * 5 + 1  # every panel of both joints and the pump
        assert [float(ln.get_xdata()[0]) for ln in lines] == [pytest.approx(r.trace.t_s[event.k - 1])] * 11
        legend = " ".join(
            t.get_text() for lg in (ax.get_legend() for ax in fig.axes) if lg for t in lg.get_texts()
        )
        assert f"k = {event.k}" in legend
        assert event.message in legend
        _labels_apart(fig)
    finally:
        plt.close(fig)


def test_plot_formats_and_resolution(run_majority, tmp_path: Path) -> None:
    from petrigrasp.errors import InputError
    from petrigrasp.report.plots import check_plot_path, plot_run

    png = plot_run(run_majority, tmp_path / "f.png")
    fig = figure_run(run_majority)
    w_in, h_in = fig.get_size_inches()
    plt.close(fig)
    img = plt.imread(png)
    assert img.shape[1] >= 120 * w_in - 2
    assert img.shape[0] >= 120 * h_in - 2
    # the vector formats on a small figure (the format follows the extension, whatever the figure)
    from petrigrasp.report.plots import plot_sweep

    keys = ["object.x_cm", "object.radius_cm"]
    svg = plot_sweep(_rows(), keys, tmp_path / "f.svg", title="t").read_text()
    assert svg.lstrip().startswith("<?xml")
    assert "<svg" in svg[:1000]
    assert plot_sweep(_rows(), keys, tmp_path / "f.PDF", title="t").read_bytes()[:4] == b"%PDF"
    for bad in ("f.jpg", "f.eps", "f"):
        with pytest.raises(InputError, match=r"\.png, \.svg, \.pdf"):
            check_plot_path(tmp_path / bad)
        assert not (tmp_path / bad).exists()


# -- sweeps over variants (rows built by hand: plotting needs no simulation) ------------------------
NETS = {
    "grasp": "nets/grasp.pn",
    "baseline": "nets/uncoordinated.pn",
    "majority_timeout": "nets/variants/majority_timeout.pn",
}


def _row(
    variant: str,
    vary: dict,
    complete: bool,
    grasped: bool,
    moved: float,
    *,
    alarm: bool = False,
    phases=(1, 3, 5),
    error: str | None = None,
) -> dict:
    labels = {
        "scenario": "scenario-1",
        "variant": variant,
        "net": variant,
        "net_file": NETS[variant],
        "rules": "r",
        "coordination": variant != "baseline",
        "vary": dict(vary),
    }
    if error:
        return {**labels, "error": error, "complete": False}
    return {
        **labels,
        "phases": list(phases),
        "complete": complete,
        "phase3_not_reached": not complete,
        "false_alarm": alarm,
        "grasped": grasped,
        "held_s": 1.0,
        "released": True,
        "moved_cm": moved,
        "n_uP": 1,
        "n_uV": 1,
        "dx_cm": 0.0,
        "dy_cm": 0.0,
        "Q_e": 1.0,
        "error": None,
    }


def _grid_rows(zs=(None,)) -> list[dict]:
    """grasp first, then baseline, then majority_timeout at every point of a 3 x 2 (x z) grid; the
    outcomes follow small rules so that every diff class and a failed run occur."""
    rows = []
    for z in zs:
        for y in (1.0, 2.0):
            for x in (0.0, 0.5, 1.0):
                vary = {"object.x_cm": x, "object.radius_cm": y} | ({} if z is None else {"object.y_cm": z})
                i = int(2 * x) + 3 * int(y - 1)  # 0..5
                rows.append(
                    _row(
                        "grasp",
                        vary,
                        i not in (2, 3),
                        i % 2 == 0,
                        0.1 * i,
                        alarm=i == 2,
                        phases=(1, 2, 3, 4, 5) if i == 1 else (1, 3, 5),
                    )
                )
                rows.append(
                    _row("baseline", vary, i in (0, 2, 4), i < 4, 0.25, error="boom" if i == 5 else None)
                )
                rows.append(_row("majority_timeout", vary, True, True, 0.2))
    return rows


def _meshes(fig):
    return [ax for ax in fig.axes if ax.collections]


def test_sweep_two_keys_a_map_per_variant_and_a_diff(tmp_path: Path) -> None:
    from petrigrasp.report.plots import diff_categories, figure_sweep

    rows = _grid_rows()
    keys = ["object.x_cm", "object.radius_cm"]
    fig = figure_sweep(
        rows, keys, title="scenario-1: object.x_cm x object.radius_cm", diff=("grasp", "baseline")
    )
    try:
        axes = _meshes(fig)
        assert [ax.get_title() for ax in axes] == [
            "grasp\nnets/grasp.pn",
            "baseline\nnets/uncoordinated.pn",
            "majority_timeout\nnets/variants/majority_timeout.pn",
            "grasp vs baseline",
        ]
        assert fig._suptitle.get_text() == "scenario-1: object.x_cm x object.radius_cm"

        # the baseline's map, class by class from the rows: (complete, grasped) or failed
        def cls(r):
            return (
                4
                if r.get("error")
                else {(True, True): 0, (True, False): 1, (False, True): 2, (False, False): 3}[
                    (r["complete"], r["grasped"])
                ]
            )

        base = [r for r in rows if r["variant"] == "baseline"]
        expected = np.array([[cls(r) for r in base[:3]], [cls(r) for r in base[3:]]])
        assert np.array_equal(np.asarray(axes[1].collections[0].get_array()).reshape(2, 3), expected)
        assert 4 in expected  # the failed run is its own class
        # the diff: counted here from the rows, point by point
        by = {(r["variant"], r["vary"]["object.x_cm"], r["vary"]["object.radius_cm"]): r for r in rows}
        counts = dict.fromkeys(range(5), 0)
        less = set()
        for (v, x, y), a in by.items():
            if v != "grasp":
                continue
            b = by[("baseline", x, y)]
            if a.get("error") or b.get("error"):
                counts[4] += 1
                continue
            counts[
                {(True, True): 0, (True, False): 1, (False, True): 2, (False, False): 3}[
                    (a["complete"], b["complete"])
                ]
            ] += 1
            if a["moved_cm"] < b["moved_cm"]:
                less.add((x, y))
        got = np.asarray(axes[3].collections[0].get_array()).ravel()
        assert {c: int(np.count_nonzero(got == c)) for c in range(5)} == counts
        assert all(counts.values())  # every class occurs in these rows
        tri = next(ln for ln in axes[3].lines if ln.get_gid() == "diff:less-moved")
        assert set(zip(tri.get_xdata(), tri.get_ydata(), strict=True)) == less
        (diff_legend,) = [lg for lg in fig.legends if lg.get_title().get_text() == "grasp vs baseline"]
        diff_labels = [t.get_text() for t in diff_legend.get_texts()]
        assert diff_labels[:5] == list(diff_categories("grasp", "baseline"))
        assert diff_labels[:5] == ["aim by both", "only grasp", "only baseline", "neither", "run failed"]
        _legends_outside(fig)
    finally:
        plt.close(fig)


def test_sweep_diff_with_an_unknown_variant_names_the_known_ones() -> None:
    from petrigrasp.errors import InputError
    from petrigrasp.report.plots import figure_sweep

    with pytest.raises(InputError, match=r"unknown variant 'leader'.*grasp, baseline, majority_timeout"):
        figure_sweep(_grid_rows(), ["object.x_cm", "object.radius_cm"], title="t", diff=("leader", "grasp"))


def test_sweep_one_key_plots_the_shares_per_variant(tmp_path: Path) -> None:
    from petrigrasp.report.plots import figure_sweep, plot_sweep

    # two runs per value (the radius is not among the keys): shares of 0, 1/2 and 1
    rows = _grid_rows()
    fig = figure_sweep(rows, ["object.x_cm"], title="scenario-1: object.x_cm", diff=("grasp", "baseline"))
    try:
        panels = [ax for ax in fig.axes if any((ln.get_gid() or "").startswith("rate:") for ln in ax.lines)]
        assert [ax.get_title().split("\n")[0] for ax in panels] == ["grasp", "baseline", "majority_timeout"]
        for ax, variant in zip(panels, ("grasp", "baseline", "majority_timeout"), strict=True):
            mine = [r for r in rows if r["variant"] == variant]
            for key in ("complete", "grasped", "false_alarm"):
                line = next(ln for ln in ax.lines if ln.get_gid() == f"rate:{key}")
                at = [[r for r in mine if r["vary"]["object.x_cm"] == x] for x in (0.0, 0.5, 1.0)]
                want = [sum(1 for r in runs if not r.get("error") and r[key]) / len(runs) for runs in at]
                assert list(line.get_ydata()) == pytest.approx(want), (variant, key)
        assert list(next(ln for ln in panels[0].lines if ln.get_gid() == "rate:grasped").get_ydata()) == [
            pytest.approx(0.5),
            pytest.approx(0.5),
            pytest.approx(0.5),
        ]
        failed = [ln for ln in panels[1].lines if ln.get_gid() == "rate:error"]
        assert list(failed[0].get_ydata()) == [0.0, 0.0, 0.5]  # the baseline's failed run at x = 1
        # the diff strip: one cell per value, worst pair last
        strip = _meshes(fig)[-1]
        assert np.asarray(strip.collections[0].get_array()).size == 3
        _legends_outside(fig)
    finally:
        plt.close(fig)
    svg = plot_sweep(rows, ["object.x_cm"], tmp_path / "s.svg", title="t")
    assert svg.read_text()[:200].lstrip().startswith("<?xml")


def test_sweep_three_keys_a_facet_per_third_value_and_a_limit() -> None:
    from petrigrasp.errors import InputError
    from petrigrasp.report.plots import MAX_FACETS, figure_sweep

    zs = (4.5, 4.75, 5.0)
    keys = ["object.x_cm", "object.radius_cm", "object.y_cm"]
    fig = figure_sweep(_grid_rows(zs), keys, title="t", diff=("majority_timeout", "grasp"))
    try:
        axes = _meshes(fig)
        assert len(axes) == len(zs) * 4  # three variants and the diff per facet
        leads = [ax.get_ylabel() for ax in axes if ax.get_ylabel()]
        assert leads == [f"object.y_cm = {z:g}\nobject.radius_cm" for z in zs]
        for ax in axes:
            assert np.asarray(ax.collections[0].get_array()).size == 6  # a 2 x 3 map each
    finally:
        plt.close(fig)
    assert MAX_FACETS == 48
    many = [
        r | {"vary": r["vary"] | {"object.mass_kg": m}}
        for m in range(7)
        for r in _grid_rows(tuple(4.0 + 0.1 * i for i in range(7)))
    ]
    with pytest.raises(InputError, match=r"49 combinations of object\.y_cm, object\.mass_kg"):
        figure_sweep(many, [*keys, "object.mass_kg"], title="t")


# -- the paper's Fig. 5 ------------------------------------------------------------------------------
def test_scene_draws_the_hand_at_the_start_and_at_the_largest_force(run_majority) -> None:
    from matplotlib.patches import Circle

    from petrigrasp.report.plots import figure_scene

    recs = run_majority.trace.records
    force = [float(np.sum(r.plant.contact_force_N)) for r in recs]
    k = int(np.argmax(force))  # the sample of the largest summed contact force, counted here
    assert force[k] > 0
    fig = figure_scene(run_majority)
    try:
        start, grasp = [ax for ax in fig.axes if ax.patches]
        for ax, i in ((start, 0), (grasp, k)):
            fingers = [ln for ln in ax.lines if ln.get_gid() == "finger"]
            assert len(fingers) == 2  # thumb and forefinger
            (obj,) = [p for p in ax.patches if isinstance(p, Circle) and p.get_gid() == "object"]
            xy = np.asarray(recs[i].plant.object_xy_m) * 100
            assert obj.center == pytest.approx(tuple(xy))
            assert obj.radius == pytest.approx(run_majority.scenario.object.radius_cm)
            assert f"k = {i + 1})" in ax.get_title()
        assert "thumb, forefinger" in grasp.get_title()
        assert "none" in start.get_title()
        title = fig._suptitle.get_text()
        assert "scenario-5" in title
        assert "majority_timeout" in title
        _legends_outside(fig)
    finally:
        plt.close(fig)


def test_simulate_plot_scene_checks_the_path_before_the_run(tmp_path: Path, capsys) -> None:
    from petrigrasp import cli

    bad = tmp_path / "scene.jpg"
    assert cli.main(["simulate", str(SCEN / "scenario-5.yaml"), "--plot-scene", str(bad)]) == 2
    out, err = capsys.readouterr()
    assert "phases" not in out
    assert ".png, .svg, .pdf" in err
    assert not bad.exists()
    good = tmp_path / "scene.svg"
    assert cli.main(["simulate", str(SCEN / "scenario-5.yaml"), "--plot-scene", str(good)]) == 0
    assert good.read_text()[:200].lstrip().startswith("<?xml")
