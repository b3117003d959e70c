"""Visual geo-localization: DEM tiles, camera, terrain horizon (panorama), projection,
PSO and localization of real photos (thesis chapter 7)."""
