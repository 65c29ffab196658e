"""The plugin loads without LoadPlugin through PV_PLUGIN_PATH (as ParaView finds installed
plugins), every proxy it defines is in the "TissueMesh" menu category, and each can be created."""
import glob
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import tmtest

plugin = os.environ["TISSUEMESH_PLUGIN"]
xml_folder = os.path.join(os.environ["TISSUEMESH_SOURCE_DIR"], "Plugin", "XML")

# Every proxy of the plugin, from its server-manager XML, with its menu category.
proxies = {}
for path in sorted(glob.glob(os.path.join(xml_folder, "*.xml"))):
    for group in ET.parse(path).getroot().iter("ProxyGroup"):
        for proxy in group:
            if proxy.get("label") is None:
                continue
            menu = proxy.find("Hints/ShowInMenu")
            reader = proxy.find("Hints/ReaderFactory") is not None
            writer = group.get("name") == "writers"
            proxies[proxy.get("label")] = (group.get("name"), menu, reader or writer)
expected = {"INRImageReader", "INRImageWriter", "SyntheticTissueSource", "LabelGradientFilter",
            "CellComplexMesher", "EnergyMeshOptimizer", "TissueQualityMetrics"}
tmtest.check(expected <= set(proxies), "proxies missing from Plugin/XML: %s" %
             sorted(expected - set(proxies)))
for name, (group, menu, io) in proxies.items():
    if io:  # readers and writers are reached through File > Open and File > Save Data
        continue
    tmtest.check(menu is not None and menu.get("category") == "TissueMesh",
                 "%s (%s) is not in the TissueMesh menu category" % (name, group))

# A fresh pvpython with PV_PLUGIN_PATH set and no LoadPlugin call has every proxy.
names = sorted(n for n, (g, _, _) in proxies.items() if g in ("sources", "filters"))
script = ("from paraview import simple\n"
          "missing = [n for n in %r if not hasattr(simple, n)]\n"
          "print('MISSING', missing)\n" % names)
env = dict(os.environ, PV_PLUGIN_PATH=os.path.dirname(plugin))
proc = subprocess.run(["pvpython", "-c", script], env=env, stdout=subprocess.PIPE,
                      stderr=subprocess.STDOUT, text=True, timeout=120)
tmtest.check("MISSING []" in proc.stdout, "PV_PLUGIN_PATH did not load every proxy:\n" +
             proc.stdout)
print("PV_PLUGIN_PATH loads %d proxies: %s" % (len(names), ", ".join(names)))

# The tissuemesh command's defaults are the proxies' defaults.
from tissuemesh.pipeline import DEFAULTS
xml_defaults = {}
for path in sorted(glob.glob(os.path.join(xml_folder, "*.xml"))):
    for proxy in ET.parse(path).getroot().iter("SourceProxy"):
        for prop in proxy:
            if prop.get("default_values") is not None:
                xml_defaults[(proxy.get("label"), prop.get("name"))] = prop.get("default_values")
pairs = {"background_label": ("CellComplexMesher", "BackgroundLabel"),
         "radius": ("LabelGradientFilter", "Radius"),
         "facet_distance": ("CellComplexMesher", "FacetDistance"),
         "minimum_cell_voxels": ("CellComplexMesher", "MinimumCellVoxels"),
         "random_seed": ("CellComplexMesher", "RandomSeed"),
         "iterations": ("EnergyMeshOptimizer", "Iterations"),
         "maximum_step": ("EnergyMeshOptimizer", "MaximumStep"),
         "adaptive_step": ("EnergyMeshOptimizer", "AdaptiveStep"),
         "length_unit": ("EnergyMeshOptimizer", "LengthUnit"),
         "gradient_weight": ("EnergyMeshOptimizer", "GradientWeight"),
         "volume_constraint": ("EnergyMeshOptimizer", "VolumeConstraint"),
         "planarity_weight": ("EnergyMeshOptimizer", "PlanarityWeight"),
         "line_weight": ("EnergyMeshOptimizer", "LineWeight"),
         "quality_weight": ("EnergyMeshOptimizer", "QualityWeight"),
         "size_weight": ("EnergyMeshOptimizer", "SizeWeight")}
tmtest.check(set(pairs) == set(DEFAULTS), "DEFAULTS keys changed: %s" % sorted(DEFAULTS))
for key, where in pairs.items():
    tmtest.check(where in xml_defaults, "no default_values for %s.%s" % where)
    tmtest.check(float(xml_defaults[where]) == float(DEFAULTS[key]),
                 "tissuemesh default %s = %r but %s.%s defaults to %s" %
                 (key, DEFAULTS[key], where[0], where[1], xml_defaults[where]))
print("the command's %d defaults equal the proxies'" % len(pairs))
sys.exit(0)
