"""Every parameter a nodelet reads or dynamic_reconfigure offers is documented in README.md.

The names come from the sources themselves: gen.add("name", ...) in cfg/*.cfg and
pnh.param("name", ...) / paramFloat(pnh, "name", ...) / readBounds(pnh, "name", ...) in
src/nodelets/*.cpp. A parameter counts as documented when README.md shows it in backticks.
"""
import glob
import os
import re

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")

PATTERNS = {
    "cfg": [r'gen\.add\("([a-z_0-9]+)"'],
    "src/nodelets": [r'pnh\.param(?:<[^>]*>)?\("([a-z_0-9]+)"', r'param[A-Za-z]*\(pnh, "([a-z_0-9]+)"',
                     r'readBounds\(pnh, "([a-z_0-9]+)"'],
}


def parameter_names():
    names = {}
    for folder, patterns in PATTERNS.items():
        ext = "*.cfg" if folder == "cfg" else "*.cpp"
        for path in glob.glob(os.path.join(ROOT, folder, ext)):
            text = open(path).read()
            for pattern in patterns:
                for name in re.findall(pattern, text):
                    names.setdefault(name, os.path.relpath(path, ROOT))
    return names


def test_sources_declare_parameters():
    # The patterns still match the code: the nodelets read dozens of parameters.
    assert len(parameter_names()) > 50


def test_every_parameter_is_in_the_readme():
    readme = open(os.path.join(ROOT, "README.md")).read()
    documented = set(re.findall(r"`([a-z_0-9]+)`", readme))
    missing = sorted("%s (%s)" % (n, where) for n, where in parameter_names().items() if n not in documented)
    assert not missing, "parameters missing from README.md: " + ", ".join(missing)
