"""Defaults of chapter 7 that the ``skyline`` command's parsers show: plain numbers in a
module without imports, so that ``skyline localize --help`` needs no numpy, DEM or
projection code. Each is re-exported by the module it belongs to
(:data:`skyline.geoloc.camera.EYE_HEIGHT_M`, :data:`skyline.geoloc.localize.RADIUS_M`,
:data:`skyline.geoloc.localize.MIN_DISTANCE_M`, :data:`skyline.geoloc.fitness.CAP_PX`)."""

__all__ = ["EYE_HEIGHT_M", "RADIUS_M", "MIN_DISTANCE_M", "CAP_PX"]

#: Default camera height above the ground (m): a standing person's eyes.
EYE_HEIGHT_M = 1.7
#: DEM reach around the camera (m): CH1 skylines lie up to ~80 km away.
RADIUS_M = 80_000.0
#: Terrain nearer than this is ignored (m): a coarse DEM cell next to a camera on a
#: slope stands too high and hides the view (found when checking real CH1 photos).
MIN_DISTANCE_M = 300.0
#: The cap of the capped skyline distance (pixels) the searches use by default
#: (:func:`skyline.geoloc.fitness.trimmed_distance`). Chosen on ch1-dev by grouped
#: cross-validation among none (the trimmed distance) / 10 / 15 / 25 px: every fold picked 25;
#: out of fold the no-prior search then lies a median 4.76 px from the truth skyline (trimmed:
#: 4.97 px).
CAP_PX = 25.0
