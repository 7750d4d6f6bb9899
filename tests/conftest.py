"""Test-suite settings.

Hypothesis draws its examples from a fixed seed (``derandomize``): the property tests
check the same examples on every run, so a CI run cannot fail on an example no earlier
run saw.  ``HYPOTHESIS_PROFILE=explore`` draws fresh random examples, to hunt for new
counterexamples on purpose.

Under pytest-xdist (README's test command, ``-n auto --dist loadgroup``) the tests that
share a module-scoped fixture (a specimen built once, tens of CPU seconds) are put in
one ``xdist_group`` here, so that one worker builds it once; every other test, the rest
of the same file included, goes to whichever worker is free.
"""

import os

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def _shared_fixtures(item):
    """The module-scoped fixtures of the item's own test file that the item uses."""
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return set()
    module = item.nodeid.split("::")[0]
    return {name for name, defs in info.name2fixturedefs.items()
            if defs and defs[-1].scope == "module" and defs[-1].baseid == module}


def _group_by_shared_fixture(items):
    """One xdist group per set of tests joined by module-scoped fixtures: two tests that
    use one such fixture are in one group, and so (through them) are all tests joined by
    a chain of fixtures (``planar``, ``planar + rough``, ``rough``: one group)."""
    parent = {}

    def root(key):
        while parent.setdefault(key, key) != key:
            key = parent[key]
        return key

    uses = [(item, sorted(_shared_fixtures(item))) for item in items]
    for item, names in uses:
        keys = [f"{item.nodeid.split('::')[0]}::{name}" for name in names]
        for key in keys[1:]:
            parent[root(key)] = root(keys[0])
    for item, names in uses:
        if names:
            group = root(f"{item.nodeid.split('::')[0]}::{names[0]}")
            item.add_marker(pytest.mark.xdist_group(group))


def _start_order(item):
    """Longest work first, so that no worker runs a long unit alone at the end while the
    others idle: the tutorials (each a whole notebook in a subprocess, the suite's
    longest tests), then the groups that share a specimen (its build and all its tests
    go to one worker as one unit), then the rest."""
    if item.path.name == "test_tutorials.py":
        return 0
    if item.get_closest_marker("xdist_group") is not None:
        return 1
    return 2


def pytest_configure(config):
    """Keep the order below under ``--dist loadgroup``: pytest-xdist would otherwise
    hand out its work units by their number of tests (``--loadscope-reorder``, its
    default), which starts the groups with the most tests first and the tutorials, the
    longest single tests, after them."""
    if hasattr(config.option, "loadscopereorder"):
        config.option.loadscopereorder = False


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(items):
    """Group the tests that share a module-scoped fixture, then sort longest work first
    (a stable sort: within each class the order of the files and of their tests is
    kept, so a module's fixtures are built and torn down once per worker)."""
    _group_by_shared_fixture(items)
    items.sort(key=_start_order)
