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

# The tissuemesh command's defaults are the proxies' defaults, and its options spell the
# properties' names.
from tissuemesh import cli, pipeline
xml_defaults = {}
for path in sorted(glob.glob(os.path.join(xml_folder, "*.xml"))):
    for proxy in ET.parse(path).getroot().iter("SourceProxy"):
        for prop in proxy:
            if prop.get("default_values") is not None:
                xml_defaults[(proxy.get("label"), prop.get("name"))] = prop.get("default_values")
args = cli.parse_args(["image.inr", "-o", "out"])
for stage, name in pipeline.PARAMETERS:
    key = pipeline.parameter_key(name)
    tmtest.check((stage, name) in xml_defaults, "no default_values for %s.%s" % (stage, name))
    tmtest.check(float(xml_defaults[(stage, name)]) == float(getattr(args, key)),
                 "tissuemesh default %s = %r but %s.%s defaults to %s" %
                 (key, getattr(args, key), stage, name, xml_defaults[(stage, name)]))
    option = pipeline.option_name(name)
    if name == "AdaptiveStep":
        given = [(["--no-adaptive-step"], 0), (["--adaptive-step"], 1)]
    else:
        value = 0.5 if name == "VolumeConstraint" else 3  # within every option's range
        given = [([option, str(value)], value)]
    for extra, value in given:
        tmtest.check(getattr(cli.parse_args(["image.inr", "-o", "out"] + extra), key) == value,
                     "%s does not set %s.%s" % (" ".join(extra), stage, name))
# The spellings of the earlier release still work.
for old, new, value in (("--max-step", "--maximum-step", "3"), ("--seed", "--random-seed", "3"),
                        ("--min-cell-voxels", "--minimum-cell-voxels", "3"),
                        ("--fixed-step", "--no-adaptive-step", None)):
    extra = [old] if value is None else [old, value]
    again = [new] if value is None else [new, value]
    a = vars(cli.parse_args(["image.inr", "-o", "out"] + extra))
    b = vars(cli.parse_args(["image.inr", "-o", "out"] + again))
    tmtest.check(a == b, "%s is not the same as %s: %r against %r" % (old, new, a, b))
print("the command's %d defaults equal the proxies'" % len(pipeline.PARAMETERS))
sys.exit(0)
