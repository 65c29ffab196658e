"""Every proxy property of Plugin/XML/*.xml agrees with its C++ class: its default_values are
what a freshly constructed object of the class holds, and where the setter clamps
(vtkSetClampMacro), the XML range domain has the same bounds (no max where the C++ clamp is the
type's largest value). Where RequestData refuses values above a limit that no clamp states, the
class says the limit with Get<Name>Limit(), and the XML domain's max must be it; an XML max
that neither a clamp nor a limit backs is an error too.

The C++ values are read from new objects of each class through ParaView's own server-side
calls: for each proxy the test defines a probe proxy of the same class whose only properties
are information properties calling Get<Name>(), Get<Name>MinValue() and Get<Name>MaxValue().
Nothing is pushed to the probe's object, so what it reports is the constructor's value.
"""
import glob
import os
import re
import sys
import xml.etree.ElementTree as ET

import tmtest
from paraview import servermanager

source_dir = os.environ["TISSUEMESH_SOURCE_DIR"]
xml_folder = os.path.join(source_dir, "Plugin", "XML")
tmtest.load_plugin(globals())

# Largest values a clamp may name as "no upper bound" (VTK_DOUBLE_MAX is 1e299).
UNBOUNDED = {1.0e299, 1.7976931348623157e308, 2 ** 31 - 1, 2 ** 63 - 1}
VECTOR_PROPERTIES = ("IntVectorProperty", "DoubleVectorProperty", "IdTypeVectorProperty")


def class_header(name):
    """The C++ header of a class of the module (Filters/<stage>/<name>.h)."""
    found = glob.glob(os.path.join(source_dir, "Filters", "*", name + ".h"))
    tmtest.check(len(found) == 1, "no single header for class %s: %s" % (name, found))
    return open(found[0]).read()


def has_getter(header, name):
    return re.search(r"vtkGet\w*Macro\(\s*%s\s*[,)]|\bGet%s\s*\(" % (name, name), header) is not None


def is_clamped(header, name):
    return re.search(r"vtkSetClampMacro\(\s*%s\s*," % name, header) is not None


def has_limit(header, name):
    return re.search(r"\bGet%sLimit\s*\(" % name, header) is not None


def range_domain(prop):
    for domain in prop:
        if domain.tag in ("IntRangeDomain", "DoubleRangeDomain"):
            return domain
    return None


def number(text, tag):
    return float(text) if tag == "DoubleVectorProperty" else int(text)


# The checked properties of each proxy: (XML element, class, [(property, C++ name, clamped)]).
checked = []
for path in sorted(glob.glob(os.path.join(xml_folder, "*.xml"))):
    for group in ET.parse(path).getroot().iter("ProxyGroup"):
        for proxy in group:
            cls = proxy.get("class")
            if cls is None:
                continue
            header = class_header(cls)
            props = []
            for prop in proxy:
                command = prop.get("command") or ""
                if (prop.tag not in VECTOR_PROPERTIES or prop.get("information_only") == "1" or
                        prop.get("default_values") is None or not command.startswith("Set")):
                    continue
                name = command[3:]
                tmtest.check(has_getter(header, name), "%s.%s: %s has no Get%s(), so its C++ "
                             "default cannot be checked" % (proxy.get("name"), prop.get("name"),
                                                            cls, name))
                props.append((prop, name, is_clamped(header, name), has_limit(header, name)))
            if props:
                checked.append((os.path.basename(path), proxy, cls, props))


def probe_definition(proxy, cls, props):
    """A proxy of class `cls` whose information properties read back each value and clamp."""
    lines = ['<SourceProxy name="Probe%s" class="%s">' % (proxy.get("name"), cls)]
    for prop, name, clamped, limited in props:
        n = prop.get("number_of_elements") or "1"
        zeros = " ".join(["0"] * int(n))
        calls = [(prop.get("name"), "Get" + name, n, zeros)]
        if clamped:
            calls += [(prop.get("name") + "__min", "Get%sMinValue" % name, "1", "0"),
                      (prop.get("name") + "__max", "Get%sMaxValue" % name, "1", "0")]
        if limited:
            calls.append((prop.get("name") + "__limit", "Get%sLimit" % name, "1", "0"))
        for pname, call, count, values in calls:
            lines.append('<%s name="%s" command="%s" information_only="1" number_of_elements="%s"'
                         ' default_values="%s"/>' % (prop.tag, pname, call, count, values))
    lines.append("</SourceProxy>")
    return "\n".join(lines)


definitions = "\n".join(probe_definition(p, c, props) for _, p, c, props in checked)
pxm = servermanager.ProxyManager().SMProxyManager
tmtest.check(pxm.GetProxyDefinitionManager().LoadConfigurationXMLFromString(
    "<ServerManagerConfiguration><ProxyGroup name=\"tissuemesh_probes\">%s</ProxyGroup>"
    "</ServerManagerConfiguration>" % definitions), "the probe proxies do not load")


def values(probe, name):
    prop = probe.GetProperty(name)
    return [prop.GetElement(i) for i in range(prop.GetNumberOfElements())]


problems = []
count = 0
for filename, proxy, cls, props in checked:
    probe = pxm.NewProxy("tissuemesh_probes", "Probe" + proxy.get("name"))
    tmtest.check(probe is not None, "no probe for %s" % proxy.get("name"))
    probe.UpdateVTKObjects()
    probe.UpdatePropertyInformation()
    for prop, name, clamped, limited in props:
        where = "%s: %s.%s" % (filename, proxy.get("name"), prop.get("name"))
        xml_default = [number(v, prop.tag) for v in prop.get("default_values").split()]
        cxx_default = values(probe, prop.get("name"))
        count += 1
        if xml_default != cxx_default:
            problems.append("%s: XML default %s, C++ default %s" % (where, xml_default,
                                                                   cxx_default))
        domain = range_domain(prop)
        limit = values(probe, prop.get("name") + "__limit")[0] if limited else None
        if not clamped:
            xml_high = domain.get("max") if domain is not None else None
            if limit is not None and (xml_high is None or float(xml_high) != limit):
                problems.append("%s: XML domain max %s, C++ limit %s" % (where, xml_high, limit))
            elif limit is None and xml_high is not None:
                problems.append("%s: XML domain max %s, but neither a C++ clamp nor a Get%sLimit()"
                                % (where, xml_high, name))
            continue
        low = values(probe, prop.get("name") + "__min")[0]
        high = values(probe, prop.get("name") + "__max")[0]
        if limit is not None:
            high = min(high, limit) if high not in UNBOUNDED else limit
        enumeration = prop.find("EnumerationDomain")
        if enumeration is not None:  # its entries must be the clamped range
            entries = sorted(int(e.get("value")) for e in enumeration.iter("Entry"))
            if entries != list(range(int(low), int(high) + 1)):
                problems.append("%s: XML enumeration %s, C++ clamp [%s, %s]" %
                                (where, entries, low, high))
            continue
        if domain is None:
            problems.append("%s: C++ clamps to [%s, %s] but the XML has no range domain" %
                            (where, low, high))
            continue
        xml_low = domain.get("min")
        xml_high = domain.get("max")
        if xml_low is None or float(xml_low) != low:
            problems.append("%s: XML domain min %s, C++ clamp min %s" % (where, xml_low, low))
        if (xml_high is None) != (high in UNBOUNDED) or (
                xml_high is not None and float(xml_high) != high):
            problems.append("%s: XML domain max %s, C++ clamp max %s" % (
                where, xml_high, "none" if high in UNBOUNDED else high))
tmtest.check(not problems, "XML and C++ disagree:\n  " + "\n  ".join(problems))
tmtest.check(count >= 45, "only %d properties checked" % count)
print("%d properties of %d proxies: XML defaults and domains equal the C++ ones" %
      (count, len(checked)))
sys.exit(0)
