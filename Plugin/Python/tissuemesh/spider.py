"""Spider (radar) chart of the TissueMesh quality criteria, as in Figures 4 and 10 of Cerutti &
Godin, "Meshing Meristems" (2015): seven axes, one closed polygon per mesh, and the green
acceptable band between each criterion's target and 1.

Pure matplotlib (Agg canvas, no pyplot, no display) and numpy; importable without ParaView.

    from tissuemesh.spider import spider_chart, series_from_table
    spider_chart([("initial", initial_values), ("optimised", optimised_values)], "quality.png")

where each values item is a dict {criterion name: value in [0, 1]}. The port-0 table of
TissueQualityMetrics (a vtkTable fetched with paraview.servermanager.Fetch, or the proxy itself,
or a dict) turns into such a series with series_from_table().
"""
import math
import textwrap

#: The paper's seven criteria, in the order of the TissueQualityMetrics table (and of the axes).
CRITERIA = (
    "Region consistency",
    "Interest point preservation",
    "Cell convexity",
    "Surface arrangement",
    "Triangle quality",
    "Size homogeneity",
    "Mesh lightness",
)

#: The acceptability threshold used when a series carries none (TissueQualityMetrics' default).
DEFAULT_TARGET = 0.8

# Series colours (matplotlib's tab10 without green, which is the acceptable band's).
_COLOURS = ("#1f77b4", "#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#7f7f7f")


def _number(x):
    try:
        x = float(x)
    except (TypeError, ValueError):
        return float("nan")
    return x


def series_from_table(table, name="mesh"):
    """Turns a quality table into a series (name, {criterion: value}, {criterion: target}).

    `table` may be:
    - a vtkTable with the columns Criterion, Value and optionally Target and Computed (the
      port-0 output of TissueQualityMetrics, e.g. from paraview.servermanager.Fetch(q));
    - a ParaView proxy of TissueQualityMetrics (or an OutputPort of it): it is fetched;
    - a dict {criterion: value} or {criterion: (value, target)}.
    Criteria marked Computed = 0 get the value NaN (drawn as not computed).
    """
    values, targets = {}, {}
    if isinstance(table, dict):
        for k, v in table.items():
            if isinstance(v, (tuple, list)):
                values[str(k)] = _number(v[0])
                if len(v) > 1:
                    targets[str(k)] = _number(v[1])
            else:
                values[str(k)] = _number(v)
        return (name, values, targets)

    if not hasattr(table, "GetColumnByName"):
        # A ParaView proxy or output port: fetch its data to the client.
        from paraview import servermanager
        # An OutputPort(q, i) is the proxy with its Port set.
        table = servermanager.Fetch(table, idx=int(getattr(table, "Port", 0) or 0))
        if hasattr(table, "GetBlock") and not hasattr(table, "GetColumnByName"):
            table = table.GetBlock(0)

    names = table.GetColumnByName("Criterion")
    vals = table.GetColumnByName("Value")
    if names is None or vals is None:
        raise ValueError("the table has no Criterion and Value columns: is it the first output "
                         "of TissueQualityMetrics?")
    tgts = table.GetColumnByName("Target")
    computed = table.GetColumnByName("Computed")
    for i in range(table.GetNumberOfRows()):
        key = str(names.GetValue(i))
        v = _number(vals.GetValue(i))
        if computed is not None and int(computed.GetValue(i)) == 0:
            v = float("nan")
        values[key] = v
        if tgts is not None:
            targets[key] = _number(tgts.GetValue(i))
    return (name, values, targets)


def reference_from_table(table):
    """The ImageReference column of a quality table as {criterion: value} (NaN where the image
    defines none); {} when the table has no such column or it was not computed."""
    if isinstance(table, dict):
        return {str(k): _number(v) for k, v in table.items()}
    names = table.GetColumnByName("Criterion")
    refs = table.GetColumnByName("ImageReference")
    if names is None or refs is None:
        return {}
    out = {str(names.GetValue(i)): _number(refs.GetValue(i))
           for i in range(table.GetNumberOfRows())}
    return out if any(not math.isnan(v) for v in out.values()) else {}


def _normalise(series):
    """Each item as (name, values, targets) with dict values."""
    out = []
    for i, s in enumerate(series):
        if isinstance(s, dict):
            s = ("mesh %d" % (i + 1), s)
        s = tuple(s)
        if len(s) == 2:
            s = (s[0], s[1], {})
        name, values, targets = s
        if not isinstance(values, dict):
            values = series_from_table(values, name)[1]
        out.append((str(name), dict(values), dict(targets or {})))
    return out


def draw_spider(figure, series, title=None, targets=None, criteria=CRITERIA, reference=None):
    """Draws the spider chart into a matplotlib Figure (used by spider_chart and by the ParaView
    Python View script). Returns the polar Axes.

    series   list of (name, {criterion: value}) or (name, {criterion: value}, {criterion: target})
    reference {criterion: value} the image itself reaches: a dashed polygon, broken where a
             criterion has no reference (NaN or absent)
    targets  a number or {criterion: target}; overrides the series' own targets; default: the
             first series' targets, else DEFAULT_TARGET
    criteria the axes, in order (default: the seven criteria of the paper)
    """
    import numpy as np

    series = _normalise(series)
    criteria = list(criteria)
    n = len(criteria)
    if n < 3:
        raise ValueError("a spider chart needs at least 3 criteria")

    # Targets per axis.
    if targets is None:
        targets = next((t for _, _, t in series if t), {})
    if isinstance(targets, (int, float)):
        target = [float(targets)] * n
    else:
        target = [_number(targets.get(c, DEFAULT_TARGET)) for c in criteria]
        target = [DEFAULT_TARGET if math.isnan(t) else t for t in target]

    # Axes clockwise from the top, as in the paper's figures; drawn on plain axes so that the
    # polygons are straight (polar axes would bend them into spirals).
    angles = np.pi / 2 - 2 * np.pi * np.arange(n) / n
    cos, sin = np.cos(angles), np.sin(angles)

    def ring(r):
        r = np.broadcast_to(np.asarray(r, dtype=float), (n,))
        return np.column_stack([r * cos, r * sin])

    from matplotlib.patches import PathPatch, Polygon
    from matplotlib.path import Path

    ax = figure.add_subplot(111)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_xlim(-1.6, 1.6)
    ax.set_ylim(-1.3, 1.3)

    # Grid: rings every 0.2 and the spokes.
    for r in (0.2, 0.4, 0.6, 0.8, 1.0):
        ax.add_patch(Polygon(ring(r), closed=True, fill=False, edgecolor="#bbbbbb",
                             linewidth=0.8 if r == 1.0 else 0.5, zorder=1))
        ax.text(0.02, r + 0.01, "%g" % r, fontsize=7, color="#777777", ha="left", va="bottom",
                zorder=1)
    for c, s_ in zip(cos, sin):
        ax.plot([0, c], [0, s_], color="#bbbbbb", linewidth=0.5, zorder=1)

    # The acceptable band: between the target ring and 1 (a polygon with a hole).
    outer, inner = ring(1.0), ring(target)
    vertices = np.concatenate([outer, outer[:1], inner[::-1], inner[-1:]])
    codes = ([Path.MOVETO] + [Path.LINETO] * (n - 1) + [Path.CLOSEPOLY]) * 2
    ax.add_patch(PathPatch(Path(vertices, codes), facecolor="#2ca02c", alpha=0.25,
                           edgecolor="none", label="acceptable (target to 1)", zorder=2))
    ax.add_patch(Polygon(inner, closed=True, fill=False, edgecolor="#2ca02c", linestyle="--",
                         linewidth=1.2, zorder=2))

    for k, (name, values, _) in enumerate(series):
        v = np.array([_number(values.get(c, float("nan"))) for c in criteria])
        missing = np.isnan(v)
        shown = np.where(missing, 0.0, np.clip(v, 0.0, 1.0))
        colour = _COLOURS[k % len(_COLOURS)]
        label = name
        if missing.any():
            label += " (%d not computed)" % int(missing.sum())
        xy = ring(shown)
        ax.add_patch(Polygon(xy, closed=True, facecolor=colour, alpha=0.12, edgecolor="none",
                             zorder=3 + k))
        closed_xy = np.vstack([xy, xy[:1]])
        ax.plot(closed_xy[:, 0], closed_xy[:, 1], color=colour, linewidth=2.0, marker="o",
                markersize=4, label=label, zorder=3 + k)
        if missing.any():
            ax.plot(xy[missing, 0], xy[missing, 1], linestyle="none", marker="x", markersize=8,
                    color=colour, zorder=3 + k)

    if reference:
        r = np.array([_number(reference.get(c, float("nan"))) for c in criteria])
        if not np.isnan(r).all():
            xy = ring(np.clip(np.nan_to_num(r, nan=0.0), 0.0, 1.0))
            xy[np.isnan(r)] = np.nan  # matplotlib breaks the line there
            closed_xy = np.vstack([xy, xy[:1]])
            ax.plot(closed_xy[:, 0], closed_xy[:, 1], color="#333333", linestyle="--",
                    linewidth=1.4, marker="D", markersize=3,
                    label="the image itself (%d of %d axes)" % (int((~np.isnan(r)).sum()), n),
                    zorder=3 + len(series))

    for i, c in enumerate(criteria):
        vals = [values.get(c) for _, values, _ in series]
        # Long names on two lines, so that the side labels stay inside narrow views.
        name = "\n".join(textwrap.wrap(c, 16)) if abs(cos[i]) >= 0.2 else c
        if len(series) == 1 and vals[0] is not None and not math.isnan(_number(vals[0])):
            text = "%s\n%.2f" % (name, _number(vals[0]))
        elif all(v is None or math.isnan(_number(v)) for v in vals):
            text = "%s\n(not computed)" % name
        else:
            text = name
        ha = "center" if abs(cos[i]) < 0.2 else ("left" if cos[i] > 0 else "right")
        va = "center" if abs(sin[i]) < 0.2 else ("bottom" if sin[i] > 0 else "top")
        ax.text(1.08 * cos[i], 1.08 * sin[i], text, fontsize=8, ha=ha, va=va)
    if title:
        ax.set_title(title, fontsize=11)
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, 1.02), fontsize=7, frameon=False)
    return ax


def new_figure(width_px=720, height_px=600, dpi=100):
    """A matplotlib Figure on an Agg canvas (no pyplot, no display needed)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    figure = Figure(figsize=(width_px / float(dpi), height_px / float(dpi)), dpi=dpi)
    FigureCanvasAgg(figure)
    return figure


def spider_chart(series, path=None, title=None, targets=None, criteria=CRITERIA,
                 width_px=720, height_px=600, dpi=100, reference=None):
    """Draws the quality spider chart of one or several meshes and writes it as a PNG to `path`
    (when given). Returns the matplotlib Figure.

    series   list of (name, {criterion: value}) or (name, {criterion: value}, {criterion:
             target}); a TissueQualityMetrics table (vtkTable or proxy) in place of the dict is
             read with series_from_table(). Values outside [0, 1] are clipped; NaN (not
             computed) is drawn at 0 with a cross and said so in the legend.
    path     PNG file to write
    title    chart title
    targets  a number or {criterion: target} (default: the series' targets, else 0.8)
    criteria the axes in order (default: the paper's seven)
    reference {criterion: value} the image itself reaches, drawn dashed
    """
    figure = new_figure(width_px, height_px, dpi)
    draw_spider(figure, series, title=title, targets=targets, criteria=criteria,
                reference=reference)
    figure.subplots_adjust(left=0.02, right=0.98, top=0.93, bottom=0.02)
    if path:
        figure.savefig(path, format="png", dpi=dpi)
    return figure


def figure_to_vtk_image(figure):
    """The figure's pixels as a vtkImageData (RGBA, unsigned char), for a ParaView Python View."""
    import numpy as np
    from vtkmodules.util import numpy_support
    from vtkmodules.vtkCommonDataModel import vtkImageData
    figure.canvas.draw()
    w, h = figure.canvas.get_width_height()
    rgba = np.asarray(figure.canvas.buffer_rgba(), dtype=np.uint8).reshape(h, w, 4)
    rgba = np.ascontiguousarray(rgba[::-1])  # VTK images start at the bottom row
    image = vtkImageData()
    image.SetDimensions(w, h, 1)
    array = numpy_support.numpy_to_vtk(rgba.reshape(w * h, 4), deep=True)
    array.SetName("RGBA")
    image.GetPointData().SetScalars(array)
    return image
