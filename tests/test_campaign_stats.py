"""A campaign summary's statistics (`snod_mujoco.campaign.stats`) and figures (`.plots`):
Wilson intervals that hold their own rate for every n, reproducible bootstrap intervals without
warnings on degenerate samples, error bars that are never negative, and figures whose legends,
labels and reference lines stay readable (checked on the laid-out Matplotlib figure)."""

from __future__ import annotations

import dataclasses
import io
import itertools
import json
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snod_mujoco.campaign import plots
from snod_mujoco.campaign.stats import bootstrap_median_ci, median, rate, wilson_interval
from snod_mujoco.control import ControllerParams, controller_class

# --- rates --------------------------------------------------------------------------------


def test_wilson_interval_matches_hand_values() -> None:
    # z = 1.95996: 0/10 -> [0, z^2/(n + z^2)]; 5/10 -> 0.5 -+ 0.2634; 10/10 mirrors 0/10.
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.277533), abs=1e-6)
    assert wilson_interval(5, 10) == pytest.approx((0.236593, 0.763407), abs=1e-6)
    assert wilson_interval(10, 10) == pytest.approx((0.722467, 1.0), abs=1e-6)
    assert wilson_interval(97, 100) == pytest.approx((0.915481, 0.989745), abs=1e-6)
    assert all(math.isnan(x) for x in wilson_interval(0, 0))


def test_wilson_interval_holds_its_rate_for_none_and_all_up_to_1000() -> None:
    """k = 0 and k = n: the interval reaches exactly 0 (1), for every n in 1..1000 (the formula
    rounded gave lo > 0 at k = 0 or hi < 1 at k = n for 472 of them: n = 10, 13, 15, ...)."""
    misses = []
    for n, k in itertools.product(range(1, 1001), (0, None)):
        k = n if k is None else k
        lo, hi = wilson_interval(k, n)
        if not (0.0 <= lo <= k / n <= hi <= 1.0 and (lo == 0.0 if k == 0 else hi == 1.0)):
            misses.append((k, n, lo, hi))
    assert misses == []


@settings(max_examples=300, deadline=None)
@given(data=st.data(), n=st.integers(1, 10**6), confidence=st.sampled_from([0.8, 0.95, 0.99]))
def test_wilson_interval_holds_its_rate_for_any_k(data, n: int, confidence: float) -> None:
    k = data.draw(st.integers(0, n))
    lo, hi = wilson_interval(k, n, confidence)
    assert 0.0 <= lo <= k / n <= hi <= 1.0 and lo < hi


def test_rate_counts_and_has_no_rate_without_episodes() -> None:
    r = rate([True, False, True, True])
    assert (r["k"], r["n"], r["rate"]) == (3, 4, 0.75) and r["lo"] < 0.75 < r["hi"]
    empty = rate([])
    assert (empty["k"], empty["n"]) == (0, 0)
    assert all(math.isnan(empty[key]) for key in ("rate", "lo", "hi"))


# --- medians ------------------------------------------------------------------------------


def test_bootstrap_interval_contains_the_median_and_is_reproducible() -> None:
    values = [3.1, 2.7, 5.0, 4.2, 3.3, 3.9, 2.2, 4.8, 3.6, 4.0, 3.0]
    middle, lo, hi = bootstrap_median_ci(values)
    assert middle == 3.6 and lo <= middle <= hi and lo < hi
    assert min(values) <= lo and hi <= max(values)
    assert bootstrap_median_ci(values) == (middle, lo, hi)  # fixed seed
    few = {bootstrap_median_ci(values, n_resamples=100, seed=seed) for seed in range(10)}
    assert len(few) > 1  # the seed is what fixes it


@pytest.mark.parametrize(
    ("values", "want"),
    [
        ([], (math.nan,) * 3),
        ([1.5], (1.5, 1.5, 1.5)),
        ([2.0] * 7, (2.0, 2.0, 2.0)),
        ([1.0, 2.0], (1.5, 1.0, 2.0)),
        # Ties at the median: BCa's jackknife acceleration is 0 / 0 here (nan and a warning).
        ([1.0, 1.0, 1.0, 2.0], (1.0, 1.0, 2.0)),
    ],
    ids=["none", "one", "all-equal", "two", "tied"],
)
def test_bootstrap_degenerate_samples_give_intervals_without_warnings(values, want) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = bootstrap_median_ci(values)
    np.testing.assert_array_equal(got, want)
    m = median(values)
    assert m["n"] == len(values)
    np.testing.assert_array_equal([m["median"], m["lo"], m["hi"]], want)


# --- figures ------------------------------------------------------------------------------

PERCENT = 100


def group(variant: str, controller: str, success: int, human: int, n: int = 10,
          family: str = "head_on", ku: float | None = None) -> dict:  # fmt: skip
    """A summary group as `results.summarise` makes it, from counts (times: 10 s + 0.1 s per
    successful episode)."""
    params = {"nod_Ku": ku} if ku is not None else {}
    return {
        "family": family, "variant": variant, "controller": controller,
        "controller_params": params, "n": n, "failed": 0,
        "success": rate([i < success for i in range(n)]),
        "collision_human": rate([i < human for i in range(n)]),
        "time_to_goal": median([10.0 + 0.1 * i for i in range(success)]),
    }  # fmt: skip


def _off_by_rounding(stats: dict) -> dict:
    """A rate whose interval misses its own rate by a rounding error (as the home-made Wilson
    gave for 0 of 10: lo = 2.8e-17 > 0)."""
    return {**stats, "lo": stats["rate"] + 1e-12, "hi": stats["rate"] - 1e-12}


def test_error_bars_are_never_negative() -> None:
    stats = [_off_by_rounding(rate([False] * 10)), _off_by_rounding(rate([True] * 10)),
             rate([]), {"rate": 0.5, "lo": math.nan, "hi": 0.7}]  # fmt: skip
    _, (low, high) = plots._errors(stats, "rate")
    assert min(low + high) >= 0.0 and low[3] == 0.0 and high[3] == pytest.approx(0.2)
    groups = [group("snod", "snod", 10, 0), group("nod_Ku0.6", "nod", 0, 0, ku=0.6)]
    for g in groups:
        g["success"] = _off_by_rounding(g["success"])
        g["collision_human"] = _off_by_rounding(g["collision_human"])
    for fig in plots.figures(groups, "t").values():  # matplotlib refuses negative yerr / xerr
        fig.savefig(io.BytesIO(), format="png")


def _laid_out(fig):
    """The figure drawn (constrained layout applied, warnings as errors) and its renderer."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # constrained_layout's "axes sizes collapsed" included
        fig.canvas.draw()
    return fig.canvas.get_renderer()


def _inside(box, outer) -> bool:
    """box within outer, to a pixel."""
    return (
        outer.x0 - 1 <= box.x0
        and box.x1 <= outer.x1 + 1
        and outer.y0 - 1 <= box.y0
        and (box.y1 <= outer.y1 + 1)
    )


def _texts_inside(fig, renderer) -> None:
    """Every visible label of the figure (titles, axis labels, tick labels) lies in it."""
    page = fig.bbox
    for ax in fig.axes:
        texts = [ax.title, ax.xaxis.label, ax.yaxis.label]
        for axis in (ax.xaxis, ax.yaxis):  # the ticks drawn: those within the axis limits
            lo, hi = sorted(axis.get_view_interval())
            texts += [t.label1 for t in axis.get_major_ticks() if lo <= t.get_loc() <= hi]
        for t in texts:
            if t.get_visible() and t.get_text():
                assert _inside(t.get_window_extent(renderer), page), t.get_text()
    for t in fig.texts:
        assert _inside(t.get_window_extent(renderer), page), t.get_text()


def test_success_collisions_keeps_its_legend_off_the_bars_even_with_a_long_name() -> None:
    long = "snod_" + "very_long_variant_name_" * 9
    groups = [group("snod", "snod", 10, 0), group(long, "snod", 3, 7, family="crowd"),
              *(group(f"v{i}", "goal", i, 10 - i) for i in range(12))]  # fmt: skip
    fig = plots.success_collisions(groups, "two families")
    renderer = _laid_out(fig)
    (ax,) = fig.axes
    legend = fig.legends[0].get_window_extent(renderer)
    bars = [p.get_window_extent(renderer) for p in ax.patches if p.get_width() > 0]
    assert len(bars) == sum((g["success"]["k"] > 0) + (g["collision_human"]["k"] > 0)
                            for g in groups)  # fmt: skip
    assert not any(legend.overlaps(b) for b in bars)
    assert not legend.overlaps(ax.get_window_extent(renderer))
    _texts_inside(fig, renderer)
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert labels[0] == "head_on/snod" and len(labels[1]) == plots.LABEL_CHARS
    assert labels[1].startswith("crowd/snod_very") and labels[1].endswith("variant_name_")


def test_ku_sweep_has_one_snod_reference_per_metric_and_readable_labels() -> None:
    snods = [group(f"snod_{i}", "snod", 9 - i % 3, i % 4) for i in range(8)]  # 8 S-NOD variants
    nods = [group(f"nod_Ku{k:g}", "nod", s, h, ku=k)
            for k, s, h in ((0.4, 10, 0), (0.6, 9, 1), (1.2, 0, 3), (2.3, 0, 6))]  # fmt: skip
    fig = plots.ku_sweep([*snods, *nods], "crowd")
    renderer = _laid_out(fig)
    top, bottom = fig.axes
    for ax, metrics in ((top, 2), (bottom, 1)):  # the first S-NOD variant only, per metric
        dashed = [ln for ln in ax.lines if ln.get_linestyle() == "--"]
        assert len(dashed) == metrics and len(ax.patches) == metrics  # line and 95 % band
    rates = sorted(ln.get_ydata()[0] for ln in top.lines if ln.get_linestyle() == "--")
    assert rates == pytest.approx(sorted([0.0, 100 * (1 - 9 / 10)]))  # snod_0: 0 hits, 9/10 ok
    (legend,) = fig.legends
    box = legend.get_window_extent(renderer)
    assert len(legend.get_texts()) == 4 and "S-NOD (snod_0)" in legend.get_texts()[3].get_text()
    assert not any(box.overlaps(ax.get_window_extent(renderer)) for ax in (top, bottom))
    _texts_inside(fig, renderer)
    ticks = [t for t in bottom.get_xticklabels() if t.get_text()]
    assert [t.get_text() for t in ticks] == ["0.4\nn=10", "0.6\nn=9", "1.2\nn=0", "2.3\nn=0"]
    extents = [t.get_window_extent(renderer) for t in ticks]
    assert not any(a.overlaps(b) for a, b in itertools.combinations(extents, 2))


def test_ku_sweep_reads_nod_s_ku_from_rows_of_either_layout() -> None:
    """Rows made since the components own their parameters hold every component's table and
    NOD's own Ku under `controllers.nod`; rows made before, the flat bag with `nod_Ku`."""
    before = [group(f"nod_Ku{k:g}", "nod", 5, 1, ku=k) for k in (1.2, 0.4)]
    since = [group(f"nod_Ku{k:g}", "nod", 5, 1) for k in (1.2, 0.4)]
    for g, k in zip(since, (1.2, 0.4), strict=True):
        params = ControllerParams().with_own(controller_class("nod"), Ku=k)
        g["controller_params"] = json.loads(json.dumps(dataclasses.asdict(params)))  # a row's
    ticks = []
    for groups in (before, since):
        fig = plots.ku_sweep(groups, "t")
        _laid_out(fig)
        ticks.append([t.get_text() for t in fig.axes[1].get_xticklabels() if t.get_text()])
    assert ticks[0] == ticks[1] == ["0.4\nn=5", "1.2\nn=5"]


def test_no_ku_sweep_without_nod_variants() -> None:
    drawn = plots.figures([group("snod", "snod", 10, 0)], "t")
    assert list(drawn) == [plots.SUCCESS_COLLISIONS]


def test_long_campaign_and_reference_names_stay_inside_both_figures() -> None:
    """A long campaign name (the titles) and a long first S-NOD variant (the Ku sweep's title
    and legend) are shortened or wrapped: every title, label and legend lies in the figure,
    and the layout gives no warning (issue 20: cut off at both edges before)."""
    long = "snod_" + "x" * 95
    groups = [group(long, "snod", 7, 1), *(group(f"nod_Ku{k:g}", "nod", 5, 2, ku=k)
                                          for k in (0.4, 0.6))]  # fmt: skip
    drawn = plots.figures(groups, "c" * 200)
    assert sorted(drawn) == sorted(plots.FIGURES)
    for fig in drawn.values():
        renderer = _laid_out(fig)
        _texts_inside(fig, renderer)
        for legend in fig.legends:
            assert _inside(legend.get_window_extent(renderer), fig.bbox)
            for text in legend.get_texts():
                assert _inside(text.get_window_extent(renderer), fig.bbox), text.get_text()
