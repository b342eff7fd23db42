"""The check of a figure's layout (scripts/common/figure_file.py places the axes by margins in
inches instead of the constrained layout engine): drawn at the resolution of the PNG files,

- every text of every axes (tick labels, axis labels, titles, offset texts, those of secondary
  axes), every figure text (suptitle) and every figure legend lies on the canvas;
- no text of one axes overlaps another axes' frame or texts (colorbars are axes);
- a figure legend or figure text overlaps no axes frame, no axes text and no other of them;
- within one axes, no two of its texts overlap (tick labels with each other, with an axis
  label or the title).

It returns the problems as lines naming the texts, empty when the figure is laid out."""

from matplotlib.backends.backend_agg import FigureCanvasAgg

from scripts.common.figure_file import DPI

TOL_PX = 0.5


def _texts(ax) -> list:
    out = []
    for a in [ax, *ax.child_axes]:
        for axis in (a.xaxis, a.yaxis):
            for tick in axis._update_ticks():  # the ticks drawn (inside the view limits)
                out += [tick.label1, tick.label2]
            out += [axis.label, axis.get_offset_text()]
        out += [a.title, a._left_title, a._right_title]
    return [t for t in out if t.get_visible() and t.get_text().strip()]


def _overlap(a, b) -> bool:
    return min(a.x1, b.x1) - max(a.x0, b.x0) > TOL_PX and min(a.y1, b.y1) - max(a.y0, b.y0) > TOL_PX


def _name(t) -> str:
    return repr(t.get_text()[:40])


def layout_problems(fig) -> list[str]:
    canvas = FigureCanvasAgg(fig)
    fig.set_dpi(DPI)
    canvas.draw()
    r = canvas.get_renderer()
    W, H = fig.bbox.width, fig.bbox.height
    problems = []
    axes = [ax for ax in fig.axes if ax.get_visible() and ax.axison]
    texts = {id(ax): [(t, t.get_window_extent(r)) for t in _texts(ax)] for ax in axes}
    frames = {id(ax): ax.get_window_extent(r) for ax in axes}
    loose = [(t, t.get_window_extent(r)) for t in fig.texts if t.get_visible() and t.get_text()]
    loose += [(leg, leg.get_window_extent(r)) for leg in fig.legends]
    everything = [tb for ax in axes for tb in texts[id(ax)]] + loose
    for t, b in everything:
        if b.x0 < -TOL_PX or b.y0 < -TOL_PX or b.x1 > W + TOL_PX or b.y1 > H + TOL_PX:
            problems.append(f"{_name(t)} leaves the canvas: {b.bounds} of {W:.0f} x {H:.0f} px")
    for i, a in enumerate(axes):
        own = texts[id(a)]
        for j in range(len(own)):
            for k in range(j + 1, len(own)):
                if _overlap(own[j][1], own[k][1]):
                    problems.append(f"{_name(own[j][0])} overlaps {_name(own[k][0])} (same axes)")
        for b_ax in axes[i + 1 :]:
            if _overlap(frames[id(a)], frames[id(b_ax)]):
                problems.append(f"axes {a.get_label()!r} overlaps axes {b_ax.get_label()!r}")
        for b_ax in axes:
            if b_ax is a:
                continue
            for t, bb in own:
                if _overlap(bb, frames[id(b_ax)]):
                    problems.append(f"{_name(t)} overlaps another axes' frame")
                for u, ub in texts[id(b_ax)]:
                    if id(a) < id(b_ax) and _overlap(bb, ub):
                        problems.append(f"{_name(t)} overlaps {_name(u)} of another axes")
    for i, (t, b) in enumerate(loose):
        for ax in axes:
            if _overlap(b, frames[id(ax)]):
                problems.append(f"figure text/legend {_name_loose(t)} overlaps an axes frame")
            for u, ub in texts[id(ax)]:
                if _overlap(b, ub):
                    problems.append(f"figure text/legend {_name_loose(t)} overlaps {_name(u)}")
        for u, ub in loose[i + 1 :]:
            if _overlap(b, ub):
                problems.append(f"{_name_loose(t)} overlaps {_name_loose(u)}")
    return problems


def _name_loose(t) -> str:
    return _name(t) if hasattr(t, "get_text") else "legend"


def assert_laid_out(fig) -> None:
    problems = layout_problems(fig)
    assert not problems, "figure layout:\n" + "\n".join(problems)
