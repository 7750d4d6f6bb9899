"""Test-suite settings.

Hypothesis draws its examples from a fixed seed (``derandomize``): the property tests
check the same examples on every run, so a CI run cannot fail on an example no earlier
run saw.  ``HYPOTHESIS_PROFILE=explore`` draws fresh random examples, to hunt for new
counterexamples on purpose.
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_collection_modifyitems(items):
    """Run the tutorials first.  Each runs a whole notebook in a subprocess (tens of
    CPU seconds, the suite's longest tests); started last, under pytest-xdist one worker
    would run the last of them alone while the others idle.  Longest first balances the
    workers (the order of the other tests is kept)."""
    items.sort(key=lambda item: item.path.name != "test_tutorials.py")
