"""table_7_position and its figures (skyline.experiments.report.locate, skyline.experiments.locate)
on constructed results."""

import numpy as np
import pandas as pd

from skyline.experiments.locate import position_table, prior_centre
from skyline.experiments.report.locate import ANCHORS, figure_errors, position_tables

AREAS = {
    "prior_10km": {"radius_km": 10.0, "offset_km": 5.0},
    "region": {"radius_km": None, "offset_km": 0.0},
}


def results():
    rows = []
    for area, errs in (("region", [100, 900, 3000, np.nan]), ("prior_10km", [50, 200, 800, 20000])):
        for i, e in enumerate(errs):
            rows.append(
                dict(
                    dataset="ch1",
                    area=area,
                    skyline="truth",
                    image_id=f"p{i}",
                    error_m=e,
                    top10_error_m=min(e, 600.0) if np.isfinite(e) else np.nan,
                    verdict="unsure" if i == 2 else "located",
                    seconds=2.0 + i,
                    lat=np.nan,
                    lon=np.nan,
                )
            )
    return pd.DataFrame(rows)


def test_position_table_counts_a_photo_without_answer_as_a_miss():
    r = results()
    row = position_table(r[r.area == "region"], "region")
    assert row["photos"] == 4 and row["within_250m"] == 0.25 and row["within_1km"] == 0.5
    assert row["within_5km"] == 0.75 and row["top10_within_1km"] == 0.75
    # errors 100, 900, 3000, none: the median lies between 900 and 3000
    assert row["median_error_m"] == 1950.0
    # located but beyond 1 km: the photo without an answer is not located (it is NaN -> inf,
    # 'located' in this constructed frame), so 1 of 4; the 3 km one is unsure
    assert row["wrong_but_located"] == 0.25 and row["unsure"] == 0.25
    assert row["seconds_per_photo"] == 3.5


def test_position_tables_order_areas_and_add_the_anchors():
    table, speed = position_tables(results(), AREAS)
    assert table.area.tolist()[:2] == ["prior_10km", "region"]
    assert table.source.tolist()[2:] == [a["source"] for a in ANCHORS]
    assert np.isnan(table.radius_km.iloc[1]) and table.radius_km.iloc[0] == 10.0
    assert table.within_1km.iloc[0] == 0.75 and table.within_1km.iloc[2] == 0.88
    assert table.photos.isna().tolist() == [False, False, True, True]
    assert "seconds_per_photo" not in table and speed.seconds_per_photo.tolist() == [3.5, 3.5]
    fig = figure_errors(results())
    assert len(fig.axes[0].lines) >= 4


def test_prior_centres_are_seeded_and_within_the_offset():
    from skyline.geoloc.dem import latlon_to_local

    a = prior_centre(46.5, 8.0, 5.0, 0, "IMG_1")
    assert a == prior_centre(46.5, 8.0, 5.0, 0, "IMG_1") != prior_centre(46.5, 8.0, 5.0, 1, "IMG_1")
    e, n = latlon_to_local(a[0], a[1], 46.5, 8.0)
    assert np.hypot(e, n) <= 5000.0 + 1.0
