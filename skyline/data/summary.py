"""Per-data-set summary: image counts, split and ground-truth coverage."""

import numpy as np
import pandas as pd


def summarize(manifests, bad=None, missing=None):
    """One row per data set: images, train/test counts, horizon share, GT coverage.

    ``manifests``: ``{name: manifest DataFrame}``; ``bad``: ``{name: DataFrame of skipped
    inputs}``; ``missing``: ``{name: reason}`` for configured sets that are absent.

    Parameters
    ----------
    manifests : dict of str to pandas.DataFrame
    bad : dict of str to pandas.DataFrame, optional
    missing : dict of str to str, optional

    Returns
    -------
    pandas.DataFrame
        ``dataset``, ``status``, ``images``, ``train``, ``test``, ``with_horizon``,
        ``gt_coverage`` (mean share of columns with truth), ``gt_interpolated_columns``,
        ``skipped`` and ``size`` (the image sizes); an absent set has the status
        ``missing: <reason>``.
    """
    bad = bad or {}
    records = []
    for name, m in manifests.items():
        coverage = [
            float(np.isfinite(np.asarray(r, dtype=np.float64)).mean()) for r in m["gt_rows"]
        ]
        skipped = bad.get(name)
        records.append(
            dict(
                dataset=name,
                status="ok",
                images=int(len(m)),
                train=int((m["split"] == "train").sum()),
                test=int((m["split"] == "test").sum()),
                with_horizon=int(m["has_horizon"].sum()),
                gt_coverage=float(np.mean(coverage)) if coverage else float("nan"),
                gt_interpolated_columns=int(m["gt_gaps"].sum()) if "gt_gaps" in m else 0,
                skipped=int(0 if skipped is None else len(skipped)),
                size=", ".join(sorted({f"{w}x{h}" for h, w in zip(m["height"], m["width"])})),
            )
        )
    for name, reason in (missing or {}).items():
        records.append(
            dict(
                dataset=name,
                status=f"missing: {reason}",
                images=0,
                train=0,
                test=0,
                with_horizon=0,
                gt_coverage=float("nan"),
                gt_interpolated_columns=0,
                skipped=0,
                size="",
            )
        )
    return pd.DataFrame.from_records(records)
