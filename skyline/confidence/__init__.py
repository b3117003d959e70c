"""Confidence of a detected skyline: path verification, no-horizon and partial horizon
(thesis 4.5.7, chapter 5)."""
