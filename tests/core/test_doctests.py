"""The examples in the core's docstrings run and print what they say.

Every module under ``resect.core`` is found by walking the package (so modules added later are
picked up without a list here), imported, and its doctests run.  GDAL and pyexiv2 are needed by
the image-metadata code only, and the headless-core venv (``RESECT_CORE_ONLY=1``) has neither:
there a module whose import or examples stop for want of them is skipped; anywhere else a
missing GDAL fails like any other error.
"""

import doctest
import importlib
import os
import pkgutil
import sys
from pathlib import Path

import pytest
import resect.core

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
OPTIONAL = ("osgeo", "pyexiv2")  # the metadata module's optional bindings


def _core_only():
    return os.environ.get("RESECT_CORE_ONLY") == "1" or Path(sys.prefix).name == ".venv-core"


def _missing_binding(exc):
    """True when ``exc`` says GDAL (osgeo) or pyexiv2 is not installed."""
    if isinstance(exc, ImportError) and (exc.name or "").split(".")[0] in OPTIONAL:
        return True
    return isinstance(exc, resect.core.ResectError) and "osgeo" in str(exc)


def _module_names():
    """Every module of the resect.core package tree (``__main__`` modules are not imported)."""
    names = [resect.core.__name__]
    for info in pkgutil.walk_packages(resect.core.__path__, resect.core.__name__ + "."):
        if info.name.rsplit(".", 1)[-1] != "__main__":
            names.append(info.name)
    return sorted(names)


MODULES = _module_names()


class _Runner(doctest.DocTestRunner):
    """A runner that also keeps the unexpected exceptions, to tell a missing binding apart."""

    def __init__(self):
        super().__init__(optionflags=FLAGS)
        self.exceptions = []

    def report_unexpected_exception(self, out, test, example, exc_info):
        self.exceptions.append(exc_info[1])
        super().report_unexpected_exception(out, test, example, exc_info)


def _skip_if_binding_missing(exc):
    if _missing_binding(exc) and _core_only():
        pytest.skip(f"needs GDAL/pyexiv2, not part of the headless-core venv ({exc})")


@pytest.mark.parametrize("name", MODULES)
def test_module_examples(name):
    try:
        module = importlib.import_module(name)
    except ImportError as exc:
        _skip_if_binding_missing(exc)
        raise
    runner = _Runner()
    out = []
    for test in doctest.DocTestFinder(exclude_empty=True).find(module, name):
        runner.run(test, out=out.append)
    results = runner.summarize(verbose=False)
    if results.failed and runner.exceptions and all(map(_missing_binding, runner.exceptions)) \
            and len(runner.exceptions) == results.failed:
        _skip_if_binding_missing(runner.exceptions[0])
    assert results.failed == 0, f"{results.failed} of {results.attempted} examples failed:\n{''.join(out)}"


def test_walk_finds_the_core_modules():
    """The walk reaches nested packages, so examples in new modules are run too."""
    assert {"resect.core", "resect.core.solver", "resect.core.camera", "resect.core.control",
            "resect.core.metadata", "resect.core.metadata.xmp"} <= set(MODULES)
    assert all(m == "resect.core" or m.startswith("resect.core.") for m in MODULES)


def test_a_failing_example_is_reported():
    """The runner fails on a wrong example (the module test above can fail)."""
    test = doctest.DocTestParser().get_doctest(">>> 1 + 1\n3\n", {}, "wrong", "wrong.py", 0)
    runner = _Runner()
    out = []
    runner.run(test, out=out.append)
    assert runner.summarize(verbose=False).failed == 1
    assert "Expected:\n    3\nGot:\n    2" in "".join(out)


# the public functions whose docstrings are numpydoc with a runnable example
DOCUMENTED = {
    "resect.core.solver": ["solve"],
    "resect.core.control": ["ControlPoints", "read_csv", "parse_csv"],
    "resect.core.camera": ["Camera", "Camera.from_json", "Camera.from_dict"],
    "resect.core.report": ["to_dict", "to_json", "to_text"],
    "resect.core.priors": ["Prior"],
    "resect.core.rotation": ["matrix_from_angles", "angles_from_matrix"],
    "resect.core.minimal": ["p3p", "p3p_batch", "dlt"],
}


def _has_section(doc, section):
    lines = [ln.strip() for ln in doc.splitlines()]
    return any(a == section and b.startswith("---") for a, b in zip(lines, lines[1:]))


@pytest.mark.parametrize("module,name", [(m, n) for m, names in DOCUMENTED.items() for n in names])
def test_public_docstrings_are_numpydoc_with_an_example(module, name):
    obj = importlib.import_module(module)
    for part in name.split("."):
        obj = getattr(obj, part)
    doc = obj.__doc__ or ""
    sections = ("Parameters", "Examples") if isinstance(obj, type) else ("Parameters", "Returns", "Examples")
    for section in sections:
        assert _has_section(doc, section), f"{module}.{name}: no numpydoc {section!r} section"
    examples = doctest.DocTestParser().get_examples(doc)
    assert examples, f"{module}.{name}: no runnable example"
