"""fem_check: scikit-fem continuum references (to come, see issue 3)."""
