"""The result of a detection, :class:`Detection`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Detection"]


@dataclass(frozen=True)
class Detection:
    """A detected skyline.

    ``rows`` float32 (W,): skyline row per column, NaN outside ``[start_col, end_col]``
    (all NaN for the verdict ``no_horizon``); ``method``; ``cost_mean`` / ``cost_std``:
    nodal cost statistics along the path over the extent (eqs. 4.4 / 4.5, what the
    verifier judged); ``total_cost``; ``start_col`` / ``end_col``: inclusive visible
    extent (``-1`` for ``no_horizon``); ``confidence``: posterior probability in [0, 1]
    that the path is good (4.5.7), NaN when unverified; ``verdict``: ``"horizon"``,
    ``"no_horizon"`` or ``"unreliable"``; ``seconds``: wall time of the detection (from
    the loaded image to the verdict).
    """

    rows: np.ndarray
    method: str
    cost_mean: float
    cost_std: float
    total_cost: float
    start_col: int
    end_col: int
    seconds: float
    confidence: float = float("nan")
    verdict: str = "horizon"

    def as_record(self, image_id=""):
        """One row of the Paths contract (``skyline.data.io.write_paths``), plus
        ``confidence`` and ``verdict``.

        Parameters
        ----------
        image_id : str
            The row's ``image_id``.

        Returns
        -------
        dict
            ``image_id``, ``method``, ``rows`` float32 (W,), ``start_col``, ``end_col``,
            ``cost_mean``, ``cost_std``, ``seconds``, ``confidence``, ``verdict``.
        """
        return dict(
            image_id=str(image_id),
            method=self.method,
            rows=self.rows,
            start_col=self.start_col,
            end_col=self.end_col,
            cost_mean=self.cost_mean,
            cost_std=self.cost_std,
            seconds=self.seconds,
            confidence=self.confidence,
            verdict=self.verdict,
        )
