"""Table and figures of *where was it taken?* (ours; chapter 7 extended to the camera
position): ``table_7_position`` (:func:`position_tables`) beside the published anchors
(:data:`ANCHORS`), the error distribution (:func:`figure_errors`) and the retrieval score
landscape around one photo (:func:`figure_landscape`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from skyline.experiments.locate import position_table

__all__ = ["ANCHORS", "position_tables", "figure_errors", "landscape", "figure_landscape"]

#: Published figures the table stands beside: the share of photos located within 1 km.
#: Baatz et al. (ECCV 2012): CH1 over Switzerland (40,000 km2), a 2 m-class DEM, about half
#: of the sky masks corrected by hand; CrossLocate (Tomesek et al., WACV 2022): learned
#: descriptors over the Alps, recall@1. Ours: automatic skylines, SRTM3 (90 m).
ANCHORS = (
    dict(
        source="Baatz et al. 2012",
        area="Switzerland, 40,000 km2 (2 m-class DEM, half the masks corrected)",
        within_1km=0.88,
    ),
    dict(source="CrossLocate 2022", area="Alps (learned, recall@1)", within_1km=0.387),
)


def position_tables(results, areas):
    """``table_7_position`` and its seconds per photo, one row per data set, search area
    and skyline source, then the anchors.

    Parameters
    ----------
    results : pandas.DataFrame
        The rows of rule ``locate_real`` (``dataset``, ``area``, ``skyline``,
        :data:`skyline.experiments.locate.RESULT_COLUMNS`), with ``seconds``.
    areas : dict
        The config's ``locate.areas`` (name -> ``radius_km``, ``offset_km``), in order.

    Returns
    -------
    table : pandas.DataFrame
        ``source``, ``dataset``, ``area``, ``radius_km``, ``offset_km``, ``skyline``, then
        :func:`skyline.experiments.locate.position_table`'s shares (NaN where an anchor
        gives none).
    speed : pandas.DataFrame
        ``dataset``, ``area``, ``skyline``, ``seconds_per_photo``.
    """
    rows, speed = [], []
    order = {a: i for i, a in enumerate(areas)}
    keys = results[["dataset", "area", "skyline"]].drop_duplicates()
    keys = keys.sort_values(
        ["dataset", "area", "skyline"],
        key=lambda c: c.map(order) if c.name == "area" else c,
    )
    for k in keys.itertuples(index=False):
        part = results[
            (results.dataset == k.dataset)
            & (results.area == k.area)
            & (results.skyline == k.skyline)
        ]
        row = position_table(part, k.area)
        seconds = row.pop("seconds_per_photo")
        a = areas.get(k.area, {})
        rows.append(
            dict(
                source="skyline (ours)",
                dataset=k.dataset,
                area=k.area,
                radius_km=np.nan if a.get("radius_km") is None else float(a["radius_km"]),
                offset_km=float(a.get("offset_km", np.nan)),
                skyline=k.skyline,
                **{c: v for c, v in row.items() if c != "area"},
            )
        )
        speed.append(
            dict(dataset=k.dataset, area=k.area, skyline=k.skyline, seconds_per_photo=seconds)
        )
    table = pd.DataFrame(rows)
    for anchor in ANCHORS:
        extra = {c: np.nan for c in table.columns}
        extra.update(
            source=anchor["source"],
            dataset="CH1",
            area=anchor["area"],
            skyline="",
            within_1km=anchor["within_1km"],
        )
        table.loc[len(table)] = extra
    table["photos"] = table["photos"].astype("Int64")  # the anchors: not stated here
    return table, pd.DataFrame(speed)


def figure_errors(results):
    """The distribution of the position errors: the share of photos within each distance,
    one curve per search area and skyline source, the anchors at 1 km.

    Parameters
    ----------
    results : pandas.DataFrame
        As :func:`position_tables`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    d = np.logspace(1.5, 5.3, 200)
    styles = {"truth": "-", "detected": "--"}
    areas = list(dict.fromkeys(results["area"]))
    colors = plt.cm.viridis(np.linspace(0.0, 0.85, max(len(areas), 1)))
    for (area, skyline), part in results.groupby(["area", "skyline"], sort=False):
        err = part["error_m"].to_numpy(np.float64)
        err = np.where(np.isfinite(err), err, np.inf)
        share = (err[None, :] <= d[:, None]).mean(axis=1)
        ax.plot(
            d,
            share,
            styles.get(skyline, ":"),
            color=colors[areas.index(area)],
            label=f"{area}, {skyline} skylines",
        )
    for anchor, marker in zip(ANCHORS, ("o", "s")):
        ax.plot(1000.0, anchor["within_1km"], marker, color="k", label=anchor["source"])
    for x in (250.0, 1000.0, 5000.0):
        ax.axvline(x, color="0.8", lw=0.8, zorder=0)
    ax.set_xscale("log")
    ax.set_xlim(d[0], d[-1])
    ax.set_ylim(0, 1)
    ax.set_xlabel("position error (m)")
    ax.set_ylabel("share of photos within")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("Where was it taken? CH1 photos located from the skyline alone", fontsize=9)
    return fig


def landscape(index, rows, height, width, fov_deg, lat, lon, radius_m=15_000.0):
    """The retrieval score of every indexed position within ``radius_m`` of a photo's true
    position: the RMS residual (degrees) of :func:`skyline.geoloc.locate.profile_scores` at
    the best yaw.

    Parameters
    ----------
    index : skyline.geoloc.index.HorizonIndex
    rows : (W,) array_like
        The photo's skyline (first ground rows).
    height, width : int
    fov_deg : float
    lat, lon : float
        The photo's true position.
    radius_m : float

    Returns
    -------
    east_m, north_m, score_deg : ndarray
        The positions relative to the truth and their scores.
    """
    from skyline.geoloc.dem import degree_lengths
    from skyline.geoloc.locate import photo_profile, profile_scores
    from skyline.geoloc.orient import boundary_rows

    m_lat, m_lon = degree_lengths(lat)
    east = (index.lon - lon) * m_lon
    north = (index.lat - lat) * m_lat
    keep = np.hypot(east, north) <= radius_m
    offsets, elev = photo_profile(
        boundary_rows(rows), height, width, fov_deg, int(index.parameters["n_azimuths"])
    )
    scores = profile_scores(index.elevation_deg(np.flatnonzero(keep)), offsets, elev).min(axis=1)
    return east[keep], north[keep], scores


def figure_landscape(east_m, north_m, score_deg, answer_m=None, title=""):
    """The score landscape of :func:`landscape` as a map, the truth at the centre.

    Parameters
    ----------
    east_m, north_m, score_deg : ndarray
    answer_m : (east, north), optional
        The located answer relative to the truth.
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.6, 4.8))
    sc = ax.scatter(
        east_m / 1000.0,
        north_m / 1000.0,
        c=score_deg,
        s=4,
        cmap="magma_r",
        vmax=float(np.percentile(score_deg, 95)),
        linewidths=0,
    )
    fig.colorbar(sc, ax=ax, label="retrieval residual (deg RMS, best yaw)")
    ax.plot(0, 0, "+", color="cyan", ms=14, mew=2, label="GPS position")
    if answer_m is not None:
        ax.plot(
            answer_m[0] / 1000.0,
            answer_m[1] / 1000.0,
            "x",
            color="lime",
            ms=10,
            mew=2,
            label="located",
        )
    ax.set_aspect("equal")
    ax.set_xlabel("east (km)")
    ax.set_ylabel("north (km)")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(title, fontsize=9)
    return fig
