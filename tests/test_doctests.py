"""The Examples sections of glinterp's docstrings run as doctests.

Every module of the package (found with pkgutil, so a new module is covered
without editing this file) is one test; ``glinterp.viewer`` and
``glinterp.shaders`` are left out by name, not skipped: they need the
``viewer`` extra, and their own tests cover them. numpy's print options are
pinned (numpy's defaults, set explicitly), so outputs do not depend on what an
earlier test changed.
"""

import doctest
import importlib
import inspect
import pkgutil
import re

import numpy as np
import pytest

import glinterp

# Subpackages that import the optional viewer extra (moderngl, glfw, ...).
VIEWER_EXTRA = {"glinterp.viewer", "glinterp.shaders"}

PRINT_OPTIONS = dict(precision=8, threshold=1000, edgeitems=3, linewidth=75, suppress=False,
                     nanstr="nan", infstr="inf", sign="-", floatmode="maxprec", legacy=False)
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE

# A numpydoc Examples section: the heading, its underline, then at least one prompt.
EXAMPLES_SECTION = re.compile(r"^\s*Examples\s*\n\s*-{8,}\s*\n(?:.*\n)*?\s*>>> ", re.MULTILINE)


def package_modules(package=glinterp):
    """Names of ``package`` and every module below it, except VIEWER_EXTRA."""
    names = [package.__name__]
    for info in pkgutil.iter_modules(package.__path__, package.__name__ + "."):
        if info.name in VIEWER_EXTRA:
            continue
        if info.ispkg:
            names += package_modules(importlib.import_module(info.name))
        else:
            names.append(info.name)
    return names


MODULES = package_modules()


def test_every_library_module_is_collected():
    # Guards the discovery itself: the core modules are there, the viewer is not.
    for name in ("glinterp", "glinterp.lie", "glinterp.glmatrix", "glinterp.interpolator",
                 "glinterp.errors", "glinterp._checks"):
        assert name in MODULES
    assert not [name for name in MODULES if name.split(".")[:2] in (["glinterp", "viewer"],
                                                                     ["glinterp", "shaders"])]


@pytest.mark.parametrize("name", MODULES)
def test_module_doctests_pass(name):
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    report = []
    with np.printoptions(**PRINT_OPTIONS):
        for test in finder.find(module, name, globs={"np": np, **vars(module)}):
            runner.run(test, out=report.append)
    assert runner.failures == 0, \
        f"{runner.failures} of {runner.tries} examples in {name} failed:\n" + "".join(report)


def public_callables():
    names = []
    for name in glinterp.__all__:
        obj = getattr(glinterp, name)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            names.append(name)
    return names


@pytest.mark.parametrize("name", public_callables())
def test_public_api_has_examples(name):
    obj = getattr(glinterp, name)
    doc = inspect.getdoc(obj) or ""
    assert EXAMPLES_SECTION.search(doc + "\n"), \
        f"glinterp.{name} has no numpydoc Examples section with a >>> example"


def public_methods():
    """(class name, method name) of every public method (and ``__call__``) that a
    class in glinterp.__all__ defines itself."""
    pairs = []
    for name in public_callables():
        cls = getattr(glinterp, name)
        if not inspect.isclass(cls):
            continue
        for attr, value in vars(cls).items():
            if (not attr.startswith("_") or attr == "__call__") and inspect.isfunction(value):
                pairs.append((name, attr))
    return pairs


@pytest.mark.parametrize("cls, method", public_methods())
def test_public_methods_have_examples(cls, method):
    doc = inspect.getdoc(getattr(getattr(glinterp, cls), method)) or ""
    assert EXAMPLES_SECTION.search(doc + "\n"), \
        f"glinterp.{cls}.{method} has no numpydoc Examples section with a >>> example"


def test_the_examples_check_sees_a_missing_section():
    def documented():
        """Do it.

        Examples
        --------
        >>> 1 + 1
        2
        """

    def undocumented():
        """Do it.

        Returns
        -------
        None
        """
    assert EXAMPLES_SECTION.search(inspect.getdoc(documented) + "\n")
    assert not EXAMPLES_SECTION.search(inspect.getdoc(undocumented) + "\n")


def test_a_failing_example_fails_the_module_check():
    # The runner really compares outputs: a wrong expected value is a failure.
    test = doctest.DocTestParser().get_doctest(">>> np.eye(2)[0]\narray([1., 1.])\n",
                                               {"np": np}, "wrong", None, 0)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    runner.run(test, out=lambda text: None)
    assert (runner.failures, runner.tries) == (1, 1)
