# Script of a ParaView "Python View" that draws the TissueMesh quality spider chart.
#
# In the GUI: apply TissueQualityMetrics, split the view, choose "Python View", paste this file
# into the view's Script property, and make the filter's Criteria output visible in that view.
# In pvpython: view = CreateView('PythonView'); view.Script = open(path_of_this_file).read();
# Show(OutputPort(q, 0), view). Each visible Criteria table becomes one polygon (for example the
# initial and the optimised mesh); the green band runs from the target to 1. The tissuemesh
# Python package must be importable (PYTHONPATH, or TISSUEMESH_PYTHONPATH naming the folder that
# holds it). Debian's ParaView 5.11 has the Python View and matplotlib works in it (Agg).
#
# Series names: the view knows only the data, not the pipeline names; list names here to
# replace "mesh 1", "mesh 2", ...
SERIES_NAMES = []


def _spider():
    try:
        from tissuemesh import spider
    except ImportError:
        import os
        import sys
        for folder in os.environ.get("TISSUEMESH_PYTHONPATH", "").split(os.pathsep):
            if folder and folder not in sys.path:
                sys.path.append(folder)
        from tissuemesh import spider
    return spider


def setup_data(view):
    # Only the criteria columns are needed on the client.
    from vtkmodules.vtkCommonDataModel import vtkDataObject
    for i in range(view.GetNumberOfVisibleDataObjects()):
        for column in ("Criterion", "Value", "Target", "Computed", "ImageReference"):
            view.SetAttributeArrayStatus(i, vtkDataObject.ROW, column, 1)


def chart_figure(view, width, height):
    """The matplotlib Figure the view shows: one series per visible Criteria table, and the
    dashed polygon of what the image itself reaches (its ImageReference column)."""
    spider = _spider()
    series, reference = [], {}
    for i in range(view.GetNumberOfVisibleDataObjects()):
        table = view.GetVisibleDataObjectForRendering(i)
        if table is None or not hasattr(table, "GetColumnByName") or \
                table.GetColumnByName("Criterion") is None:
            continue
        name = SERIES_NAMES[i] if i < len(SERIES_NAMES) else "mesh %d" % (i + 1)
        series.append(spider.series_from_table(table, name))
        reference = spider.reference_from_table(table) or reference
    figure = spider.new_figure(max(width, 200), max(height, 200), dpi=100)
    if series:
        spider.draw_spider(figure, series, title="Tissue mesh quality", reference=reference)
        figure.subplots_adjust(left=0.02, right=0.98, top=0.93, bottom=0.02)
    else:
        figure.text(0.5, 0.5, "Show the Criteria output of TissueQualityMetrics in this view",
                    ha="center", va="center")
    return figure


def render(view, width, height):
    return _spider().figure_to_vtk_image(chart_figure(view, width, height))
