"""The quality report of a pipeline run: the spider chart of the criteria, initial and optimised
overlaid (see spider.py for the drawing)."""


def chart_from_criteria(criteria, path, title=None):
    """Writes the spider chart of `criteria` ({"initial": rows, "optimised": rows}, rows as
    pipeline.criteria_rows returns them) to the PNG `path`."""
    from tissuemesh.spider import spider_chart
    series = []
    for name in ("initial", "optimised"):
        rows = criteria.get(name)
        if not rows:
            continue
        values = {r["criterion"]: (r["value"] if r["computed"] else float("nan")) for r in rows}
        targets = {r["criterion"]: r["target"] for r in rows}
        series.append(("%s mesh" % name, values, targets))
    reference = {}
    for row in criteria.get("optimised") or criteria.get("initial") or []:
        value = row.get("image_reference")
        reference[row["criterion"]] = float("nan") if value is None else value
    spider_chart(series, path, title=title, reference=reference)
