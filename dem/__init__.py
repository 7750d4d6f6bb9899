"""dem: 2D bonded-disc DEM (to come, see issue 4)."""
