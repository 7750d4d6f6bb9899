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
